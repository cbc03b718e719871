#include "kernels/closed_form.hpp"

#include <algorithm>
#include <cstddef>
#include <limits>
#include <memory>
#include <stdexcept>

namespace sehdr::kernels {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Gain pieces covering [t0, t1): (duration, gain).
std::vector<std::pair<double, double>> pieces(const std::vector<std::pair<double, double>>& gain, double t0, double t1)
{
    std::vector<std::pair<double, double>> out;
    for (std::size_t j = 0; j < gain.size(); ++j) {
        const double s = gain[j].first;
        const double e = j + 1 < gain.size() ? gain[j + 1].first : kInf;
        const double a = std::max(s, t0), b = std::min(e, t1);
        if (b > a) out.emplace_back(b - a, gain[j].second);
    }
    return out;
}

struct Ramp {
    double on_s = 0, q_s = 0, v_end = 0;
};

// A node starting at v0 discharging at slew*g over the pieces, clipped at
// floor; the buffer (on at the start iff v0 > vth) counts until v < vth.
Ramp ramp(double v0, double slew, const std::vector<std::pair<double, double>>& ps, double vth, double floor)
{
    Ramp r;
    double v = v0;
    bool on = v0 > vth || (vth <= floor);
    for (const auto& [dt, g] : ps) {
        const double s = slew * g;
        if (on) {
            double t_on = dt;
            if (vth > floor && s > 0) t_on = std::min(dt, std::max(v - vth, 0.0) / s);
            r.on_s += t_on;
            r.q_s += g * t_on;
            if (t_on < dt) on = false;
        }
        v = std::max(v - s * dt, floor);
    }
    r.v_end = v;
    return r;
}

// The separate phase of one interval for uniform thresholds and one gain
// piece (the default probes' case): `ramp` of one piece written out per row so
// that the compiler vectorises it.  The same operations in the same order, so
// the same bits; the division is guarded instead of branched around.  Returns
// the sum of the new Va in raster order.
double one_piece_uniform(const ClosedFormInput& in, double k, double vsep, std::pair<double, double> piece,
                         const Ramp& common, ClosedFormResult& r)
{
    const auto& e = in.e;
    const auto [dt, g] = piece;
    const double th = e.v_mid_v, floor = e.va_floor_v;
    const bool on = vsep > th || (th <= floor);  // the same for every pixel
    const bool limited = th > floor;
    const double headroom = std::max(vsep - th, 0.0);
    const int W = in.i_px_a.cols;
    double sum = 0;
    for (int y = 0; y < in.i_px_a.rows; ++y) {
        const double* i_px = in.i_px_a[y];
        double* tint = r.tint_s[y];
        double* q = r.q_s[y];
        double* va = r.va_v[y];
        if (on) {
            for (int x = 0; x < W; ++x) {
                const double s = (i_px[x] * k) * g;
                const double t_limited = std::min(dt, headroom / (s > 0 ? s : 1.0));
                const double t_on = limited && s > 0 ? t_limited : dt;
                tint[x] += common.on_s + (0.0 + t_on);
                q[x] += common.q_s + (0.0 + g * t_on);
                va[x] = std::max(vsep - s * dt, floor);
            }
        } else {
            for (int x = 0; x < W; ++x) {
                const double s = (i_px[x] * k) * g;
                tint[x] += common.on_s + 0.0;
                q[x] += common.q_s + 0.0;
                va[x] = std::max(vsep - s * dt, floor);
            }
        }
        for (int x = 0; x < W; ++x) sum += va[x];
    }
    return sum;
}

ClosedFormResult closed_form_nodes(const ClosedFormInput& in)
{
    const auto& e = in.e;
    if (e.hysteresis_v != 0 || e.buffer_delay_s != 0)
        throw std::invalid_argument("closed_form_frame: ideal buffers only");
    const int H = in.i_px_a.rows, W = in.i_px_a.cols;
    const double n = double(H) * W;
    const double k = 1.0 / (e.m * e.c_a_f);
    auto vth = [&](int y, int x) { return in.vth_v.empty() ? e.v_mid_v : in.vth_v(y, x); };

    ClosedFormResult r;
    r.tint_s = cv::Mat_<double>(H, W, 0.0);
    r.q_s = cv::Mat_<double>(H, W, 0.0);
    r.va_v = cv::Mat_<double>(H, W, e.v_reset_v);

    double mean_a = 0;
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) mean_a += in.i_px_a(y, x) * k;
    mean_a /= n;

    // Interval starts: t_0 = 0 and the pulses; T_adj = 0 is one pulse lasting the frame.
    std::vector<double> starts{0.0};
    double width = 0;
    if (in.t_adj_s == 0) {
        width = in.t_max_s;
    } else {
        width = in.pulse_width_s;
        for (long kk = 1; double(kk) * in.t_adj_s < in.t_max_s; ++kk) starts.push_back(double(kk) * in.t_adj_s);
    }

    double vbar = e.v_reset_v;
    for (std::size_t kk = 0; kk < starts.size(); ++kk) {
        const double tk = starts[kk];
        const double tend = kk + 1 < starts.size() ? starts[kk + 1] : in.t_max_s;
        const bool pulse = kk > 0 || in.t_adj_s == 0;
        if (kk > 0) {
            r.pulse_times_s.push_back(tk);
            r.pulse_means_v.push_back(vbar);
        }
        const double tsep = pulse ? std::min(tk + width, tend) : tk;
        // Common phase: every buffer sees the shared node.
        const auto pc = pieces(in.gain, tk, tsep);
        const Ramp common_end = ramp(vbar, mean_a, pc, -kInf, e.va_floor_v);
        const double vsep = common_end.v_end;
        const auto ps = pieces(in.gain, tsep, tend);
        // With uniform thresholds every buffer sees the same common phase: one
        // ramp for all (the same arithmetic, so the same bits, as per pixel).
        const bool uniform = in.vth_v.empty();
        const Ramp c_uniform = uniform ? ramp(vbar, mean_a, pc, e.v_mid_v, e.va_floor_v) : Ramp{};
        double sum = 0;
        if (uniform && ps.size() == 1) {
            sum = one_piece_uniform(in, k, vsep, ps.front(), c_uniform, r);
        } else {
            for (int y = 0; y < H; ++y)
                for (int x = 0; x < W; ++x) {
                    const double th = vth(y, x);
                    const Ramp c = uniform ? c_uniform : ramp(vbar, mean_a, pc, th, e.va_floor_v);
                    const Ramp s = ramp(vsep, in.i_px_a(y, x) * k, ps, th, e.va_floor_v);
                    r.tint_s(y, x) += c.on_s + s.on_s;
                    r.q_s(y, x) += c.q_s + s.q_s;
                    r.va_v(y, x) = s.v_end;
                    sum += s.v_end;
                }
        }
        vbar = sum / n;
    }
    r.vpx_v = cv::Mat_<double>(H, W);
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x)
            r.vpx_v(y, x) = std::max(e.v_reset_v - in.i_px_a(y, x) * r.q_s(y, x) / e.c_px_f, e.vpx_floor_v);
    return r;
}

}  // namespace

ClosedFormResult closed_form_frame(const ClosedFormInput& in)
{
    const int k = in.va_share;
    if (k < 1) throw std::invalid_argument("closed_form_frame: va_share must be >= 1");
    if (k == 1) return closed_form_nodes(in);
    // Node currents: the mean of each block, written out here block by block
    // (independently of models/pixel).
    const int H = in.i_px_a.rows, W = in.i_px_a.cols;
    const int nh = (H + k - 1) / k, nw = (W + k - 1) / k;
    ClosedFormInput nodes = in;
    nodes.i_px_a = cv::Mat_<double>(nh, nw, 0.0);
    for (int by = 0; by < nh; ++by)
        for (int bx = 0; bx < nw; ++bx) {
            double s = 0;
            int cnt = 0;
            for (int y = by * k; y < std::min(H, (by + 1) * k); ++y)
                for (int x = bx * k; x < std::min(W, (bx + 1) * k); ++x, ++cnt) s += in.i_px_a(y, x);
            nodes.i_px_a(by, bx) = s / cnt;
        }
    if (!in.vth_v.empty() && (in.vth_v.rows != nh || in.vth_v.cols != nw))
        throw std::invalid_argument("closed_form_frame: with va_share > 1, vth_v is per node");
    const ClosedFormResult n = closed_form_nodes(nodes);
    ClosedFormResult r;
    r.pulse_times_s = n.pulse_times_s;
    r.pulse_means_v = n.pulse_means_v;
    r.tint_s.create(H, W);
    r.q_s.create(H, W);
    r.va_v.create(H, W);
    r.vpx_v.create(H, W);
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            const int by = y / k, bx = x / k;
            r.tint_s(y, x) = n.tint_s(by, bx);
            r.q_s(y, x) = n.q_s(by, bx);
            r.va_v(y, x) = n.va_v(by, bx);
            r.vpx_v(y, x) = std::max(in.e.v_reset_v - in.i_px_a(y, x) * n.q_s(by, bx) / in.e.c_px_f, in.e.vpx_floor_v);
        }
    return r;
}

double tone_curve_swing_v(double b, double a_over_b, const std::vector<double>& delta_s,
                          const std::vector<double>& headroom_v)
{
    const double a = a_over_b * b;
    double f = 0;
    for (std::size_t kk = 0; kk < delta_s.size(); ++kk)
        f += std::min(b * delta_s[kk], std::max(headroom_v[kk], 0.0) * b / a);
    return f;
}

}  // namespace sehdr::kernels
