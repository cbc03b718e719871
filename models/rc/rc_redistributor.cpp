#include "rc/rc_redistributor.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

namespace sehdr::rc {

std::uint64_t plane_hash(const cv::Mat_<double>& m)
{
    // Four independent multiply-xor lanes (FNV-like, with a 64-bit odd
    // multiplier and a rotation) so the loop is not one long dependency chain;
    // finished with the SplitMix64 mixer.  Not cryptographic: two different
    // planes collide with probability ~2^-64.
    constexpr std::uint64_t kMul = 0x9E3779B97F4A7C15ull;
    std::uint64_t h[4] = {0x243F6A8885A308D3ull, 0x13198A2E03707344ull, 0xA4093822299F31D0ull, 0x082EFA98EC4E6C89ull};
    auto step = [&](std::uint64_t& s, double v) {
        std::uint64_t b;
        std::memcpy(&b, &v, sizeof b);
        s = (s ^ b) * kMul;
        s ^= s >> 29;
    };
    for (int r = 0; r < m.rows; ++r) {
        const double* p = m[r];
        int c = 0;
        for (; c + 4 <= m.cols; c += 4) {
            step(h[0], p[c]);
            step(h[1], p[c + 1]);
            step(h[2], p[c + 2]);
            step(h[3], p[c + 3]);
        }
        for (; c < m.cols; ++c) step(h[c & 3], p[c]);
    }
    std::uint64_t z = static_cast<std::uint64_t>(m.rows) * 0x100000001B3ull ^ static_cast<std::uint64_t>(m.cols);
    for (auto v : h) {
        z ^= v + 0x9E3779B97F4A7C15ull + (z << 6) + (z >> 2);
        z += 0x9E3779B97F4A7C15ull;
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        z ^= z >> 31;
    }
    return z;
}

RcRedistributor::RcRedistributor(int width, int height, double r_on_ohm, double c_a_f)
    : basis_(width, height), rc_s_(r_on_ohm * c_a_f)
{
    if (!(r_on_ohm > 0.0) || !std::isfinite(r_on_ohm))
        throw std::invalid_argument("RcRedistributor: r_on must be > 0 Ohm");
    if (!(c_a_f > 0.0) || !std::isfinite(c_a_f)) throw std::invalid_argument("RcRedistributor: c_a must be > 0 F");
    tau_slow_s_ = basis_.lambda_min() > 0.0 ? rc_s_ / basis_.lambda_min() : std::numeric_limits<double>::infinity();
}

void RcRedistributor::set_duration(double t_s)
{
    if (t_s == duration_s_) return;
    duration_s_ = t_s;
    const double k = t_s / rc_s_;
    auto fill = [k](const std::vector<double>& l, std::vector<double>& e, std::vector<double>& m) {
        e.resize(l.size());
        m.resize(l.size());
        for (std::size_t i = 0; i < l.size(); ++i) {
            m[i] = std::expm1(-l[i] * k);
            e[i] = std::exp(-l[i] * k);
        }
    };
    fill(basis_.lambda_x(), ex_, mx_);
    fill(basis_.lambda_y(), ey_, my_);
    e_min_ = std::exp(-basis_.lambda_min() * k);
}

void RcRedistributor::update_slew(const cv::Mat_<double>& slew)
{
    const std::uint64_t h = plane_hash(slew);
    if (slew_valid_ && h == slew_hash_ && slew.rows == slew_rows_ && slew.cols == slew_cols_) return;
    slew_hash_ = h;
    slew_rows_ = slew.rows;
    slew_cols_ = slew.cols;
    slew_valid_ = true;
    pattern_valid_ = false;
    double mn = std::numeric_limits<double>::infinity(), mx = -mn, sum = 0.0;
    for (int r = 0; r < slew.rows; ++r) {
        const double* p = slew[r];
        for (int c = 0; c < slew.cols; ++c) {
            mn = std::min(mn, p[c]);
            mx = std::max(mx, p[c]);
            sum += p[c];
        }
    }
    if (!std::isfinite(sum)) throw std::invalid_argument("RcRedistributor::apply: slew plane has non-finite values");
    slew_mean_ = sum / (static_cast<double>(slew.rows) * slew.cols);
    slew_max_ = std::max(std::abs(mn), std::abs(mx));
    slew_zero_ = (mn == 0.0 && mx == 0.0);
    if (slew_zero_) {
        slew_mode0_ = 0.0;
        return;
    }
    basis_.forward(slew, slew_over_lambda_);
    slew_mode0_ = slew_over_lambda_(0, 0);
    basis_.for_each_slot(slew_over_lambda_, [](double& v, double lambda) { v = lambda > 0.0 ? v / lambda : 0.0; });
}

void RcRedistributor::ensure_pattern()
{
    if (pattern_valid_) return;
    basis_.inverse(slew_over_lambda_, pattern_);
    pattern_valid_ = true;
}

void RcRedistributor::clip(cv::Mat_<double>& va, double v0_min, double gain, double t_s, double a_max)
{
    last_clip_bound_v_ = 0.0;
    if (!(floor_v_ > -std::numeric_limits<double>::infinity())) return;
    for (int r = 0; r < va.rows; ++r) {
        double* v = va[r];
        for (int c = 0; c < va.cols; ++c) v[c] = std::max(v[c], floor_v_);
    }
    // The linear trajectory never goes below min V0 − g·t·max a (averaging
    // plus the largest discharge); above the floor nothing can have clipped,
    // at any time in the pulse.  Otherwise the clamp current at a node at the
    // floor is at most its own g·a, so V* − clip(V) ≤ g·t·max a.
    const double g = std::abs(gain);
    if (v0_min - g * t_s * a_max <= floor_v_) last_clip_bound_v_ = g * t_s * a_max;
}

void RcRedistributor::check_args(const cv::Mat_<double>& va, const cv::Mat_<double>& slew, double gain) const
{
    const int w = basis_.width(), h = basis_.height();
    if (va.rows != h || va.cols != w)
        throw std::invalid_argument("RcRedistributor::apply: va plane is " + std::to_string(va.cols) + "x" +
                                    std::to_string(va.rows) + ", expected " + std::to_string(w) + "x" +
                                    std::to_string(h));
    if (!slew.empty() && (slew.rows != h || slew.cols != w))
        throw std::invalid_argument("RcRedistributor::apply: slew plane size differs from va");
    if (!std::isfinite(gain)) throw std::invalid_argument("RcRedistributor::apply: gain not finite");
}

double RcRedistributor::transient_norm2(const cv::Mat_<double>& va, double gain, bool have_slew, double& mean) const
{
    // ‖u‖₂ with u = va − mean + g·RC·pattern, from sums around a reference
    // value (va(0,0)) so a nearly flat field keeps its digits.
    const int w = basis_.width(), h = basis_.height();
    const double n = static_cast<double>(w) * h;
    const double c_slew = gain * rc_s_;
    const double ref = va(0, 0);
    double s1 = 0.0, s2 = 0.0;
    for (int r = 0; r < h; ++r) {
        const double* v = va[r];
        const double* p = have_slew ? pattern_[r] : nullptr;
        for (int c = 0; c < w; ++c) {
            const double d = v[c] - ref + (p ? c_slew * p[c] : 0.0);
            s1 += d;
            s2 += d * d;
        }
    }
    mean = ref + s1 / n;
    return std::sqrt(std::max(s2 - s1 * s1 / n, 0.0));
}

double RcRedistributor::settle_time_s(const cv::Mat_<double>& va, const cv::Mat_<double>& slew, double gain)
{
    check_args(va, slew, gain);
    if (!(basis_.lambda_min() > 0.0)) return 0.0;  // 1x1: no mode to decay
    bool have_slew = false;
    if (!slew.empty() && gain != 0.0) {
        update_slew(slew);
        have_slew = !slew_zero_;
    }
    if (have_slew) ensure_pattern();
    double mean = 0.0;
    const double norm2 = transient_norm2(va, gain, have_slew, mean);
    if (norm2 < kCheapResidualV) return 0.0;
    // A small margin on the exponent so that apply() over this duration
    // passes its strict test despite rounding.
    return tau_slow_s_ * (std::log(norm2 / kCheapResidualV) + 1e-6);
}

double RcRedistributor::quasi_static_amplitude_v(const cv::Mat_<double>& slew, double gain)
{
    if (slew.empty() || gain == 0.0) return 0.0;
    update_slew(slew);
    if (slew_zero_) return 0.0;
    ensure_pattern();
    double mn = 0.0, mx = 0.0;
    cv::minMaxLoc(pattern_, &mn, &mx);
    return std::abs(gain) * rc_s_ * std::max(std::abs(mn), std::abs(mx));
}

void RcRedistributor::apply(cv::Mat_<double>& va, const cv::Mat_<double>& slew, double gain, double duration_s)
{
    const int w = basis_.width(), h = basis_.height();
    check_args(va, slew, gain);
    if (!(duration_s >= 0.0) || !std::isfinite(duration_s))
        throw std::invalid_argument("RcRedistributor::apply: duration must be finite and >= 0 s");
    if (!std::isfinite(gain)) throw std::invalid_argument("RcRedistributor::apply: gain not finite");
    cheap_ = false;
    last_clip_bound_v_ = 0.0;
    if (duration_s == 0.0) return;
    const bool floored = floor_v_ > -std::numeric_limits<double>::infinity();
    double v0_min = 0.0;
    if (floored) cv::minMaxLoc(va, &v0_min, nullptr);

    bool have_slew = false;
    if (!slew.empty() && gain != 0.0) {
        update_slew(slew);
        have_slew = !slew_zero_;
    }
    set_duration(duration_s);
    const double c_slew = gain * rc_s_;  // scales ŝ (V/s) into V

    // ---- cheap path -------------------------------------------------------
    // Only worth testing once even the slowest mode is well decayed: above
    // 1e-3 the test could pass only for a field already flat to 1e-9 V.
    if (e_min_ <= 1e-3) {
        if (have_slew) ensure_pattern();
        double mean0 = 0.0;
        const double norm2 = transient_norm2(va, gain, have_slew, mean0);
        if (e_min_ * norm2 < kCheapResidualV) {
            const double mean_slew = have_slew ? slew_mean_ : 0.0;
            const double mean_after = mean0 - gain * mean_slew * duration_s;
            for (int r = 0; r < h; ++r) {
                double* v = va[r];
                if (have_slew) {
                    const double* p = pattern_[r];
                    for (int c = 0; c < w; ++c) v[c] = mean_after - c_slew * p[c];
                } else {
                    for (int c = 0; c < w; ++c) v[c] = mean_after;
                }
            }
            cheap_ = true;
            if (floored) clip(va, v0_min, gain, duration_s, have_slew ? slew_max_ : 0.0);
            return;
        }
    }

    // ---- exact modal solution ---------------------------------------------
    cv::Mat_<double>& spec = basis_.mirrored() ? spec_ : va;
    basis_.forward(va, spec);
    // 1 − E = −(mx + my + mx·my) = −(mx·ey + my), with m = expm1(−λt/RC):
    // both terms ≤ 0, so slow modes keep full relative precision.  The DCT
    // layout maps column j to mode j, so its loop has no indirection and
    // vectorises; the CCS layout (odd sizes, small grids) goes through maps.
    const auto& colm = basis_.col_mode();
    const auto& rreg = basis_.row_mode_regular();
    const auto& rpk = basis_.row_mode_packed();
    const int jb = basis_.regular_col_begin(), je = basis_.regular_col_end();
    const double* __restrict ex = ex_.data();
    const double* __restrict mx = mx_.data();
    const bool direct = !basis_.mirrored();
    for (int i = 0; i < basis_.spec_rows(); ++i) {
        double* __restrict s = spec[i];
        const double eyq = ey_[rreg[i]], myq = my_[rreg[i]];
        if (have_slew) {
            const double* __restrict sl = slew_over_lambda_[i];
            const double ce = c_slew * eyq, cm = c_slew * myq;
            if (direct) {
                for (int j = 0; j < je; ++j) s[j] = ex[j] * eyq * s[j] + (mx[j] * ce + cm) * sl[j];
            } else {
                for (int j = jb; j < je; ++j) {
                    const int k = colm[j];
                    s[j] = ex[k] * eyq * s[j] + (mx[k] * ce + cm) * sl[j];
                }
            }
            for (int j : basis_.packed_cols()) {
                const int k = colm[j];
                const double eyp = ey_[rpk[i]], myp = my_[rpk[i]];
                s[j] = ex[k] * eyp * s[j] + c_slew * (mx[k] * eyp + myp) * sl[j];
            }
        } else {
            if (direct) {
                for (int j = 0; j < je; ++j) s[j] *= ex[j] * eyq;
            } else {
                for (int j = jb; j < je; ++j) s[j] *= ex[colm[j]] * eyq;
            }
            for (int j : basis_.packed_cols()) s[j] *= ex[colm[j]] * ey_[rpk[i]];
        }
    }
    // Mode 0: E = 1, the mean ramps at the mean slew.
    if (have_slew) spec(0, 0) -= gain * slew_mode0_ * duration_s;
    basis_.inverse(spec, va);
    if (floored) clip(va, v0_min, gain, duration_s, have_slew ? slew_max_ : 0.0);
}

}  // namespace sehdr::rc
