#include "rc/mismatch_redistributor.hpp"

#include "kernels/rng.hpp"
#include "rc/cram14.hpp"
#include "rc/rc_redistributor.hpp"  // plane_hash

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace sehdr::rc {

using cplx = std::complex<double>;

cv::Mat_<double> make_c_a_plane(int w, int h, double c_a_f, double sigma_rel, std::uint64_t seed)
{
    if (w < 1 || h < 1 || !(c_a_f > 0.0) || !(sigma_rel >= 0.0))
        throw std::invalid_argument("make_c_a_plane: bad size, C_a or sigma");
    const auto g = rng::CounterRng::keyed(seed, rng::Stream::c_a);
    cv::Mat_<double> c(h, w);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const double n = g.normal(static_cast<std::uint64_t>(y) * w + x);
            c(y, x) = c_a_f * std::max(1.0 + sigma_rel * n, 0.1);
        }
    return c;
}

SwitchConductances make_conductances(int w, int h, double r_on_ohm, double sigma_rel, std::uint64_t seed)
{
    if (w < 1 || h < 1 || !(r_on_ohm > 0.0) || !(sigma_rel >= 0.0))
        throw std::invalid_argument("make_conductances: bad size, R_on or sigma");
    SwitchConductances g;
    g.right_s.create(h, std::max(w - 1, 0));
    g.down_s.create(std::max(h - 1, 0), w);
    const auto right = rng::CounterRng::keyed(seed, rng::Stream::r_on_right);
    const auto down = rng::CounterRng::keyed(seed, rng::Stream::r_on_down);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x + 1 < w; ++x) {
            const double n = right.normal(static_cast<std::uint64_t>(y) * (w - 1) + x);
            g.right_s(y, x) = 1.0 / (r_on_ohm * std::max(1.0 + sigma_rel * n, 0.1));
        }
    for (int y = 0; y + 1 < h; ++y)
        for (int x = 0; x < w; ++x) {
            const double n = down.normal(static_cast<std::uint64_t>(y) * w + x);
            g.down_s(y, x) = 1.0 / (r_on_ohm * std::max(1.0 + sigma_rel * n, 0.1));
        }
    return g;
}

namespace {

// Work planes are allocated continuous, so flat loops are valid.
inline double* flat(cv::Mat_<double>& m) { return m.ptr<double>(); }
inline const double* flat(const cv::Mat_<double>& m) { return m.ptr<double>(); }

}  // namespace

MismatchedRcRedistributor::MismatchedRcRedistributor(cv::Mat_<double> c, const SwitchConductances& g,
                                                     double tolerance_v, int max_iterations)
    : basis_(c.cols, c.rows),
      c_(c.clone()),
      g_{g.right_s.clone(), g.down_s.clone()},
      tol_v_(tolerance_v),
      max_iter_(max_iterations)
{
    const int w = c.cols, h = c.rows;
    if (g_.right_s.rows != h || g_.right_s.cols != std::max(w - 1, 0) || g_.down_s.rows != std::max(h - 1, 0) ||
        g_.down_s.cols != w)
        throw std::invalid_argument("MismatchedRcRedistributor: conductance planes must be "
                                    "H x (W-1) and (H-1) x W");
    if (!(tolerance_v > 0.0) || max_iterations < 1)
        throw std::invalid_argument("MismatchedRcRedistributor: tolerance and iterations > 0");
    double cmn, cmx;
    cv::minMaxLoc(c_, &cmn, &cmx);
    if (!(cmn > 0.0) || !std::isfinite(cmx))
        throw std::invalid_argument("MismatchedRcRedistributor: every C_a must be > 0 F");
    c_min_ = cmn;
    c_max_ = cmx;
    c_sum_ = cv::sum(c_)[0];
    c_mean_ = c_sum_ / (static_cast<double>(w) * h);
    inv_sqrt_c_.create(h, w);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) inv_sqrt_c_(y, x) = 1.0 / std::sqrt(c_(y, x));
    double gsum = 0.0, gmin = std::numeric_limits<double>::infinity();
    std::size_t ng = 0;
    for (const auto* m : {&g_.right_s, &g_.down_s}) {
        for (int y = 0; y < m->rows; ++y)
            for (int x = 0; x < m->cols; ++x) {
                const double v = (*m)(y, x);
                if (!(v > 0.0) || !std::isfinite(v))
                    throw std::invalid_argument("MismatchedRcRedistributor: conductances > 0 S");
                gsum += v;
                gmin = std::min(gmin, v);
                ++ng;
            }
    }
    g_mean_ = ng ? gsum / ng : 1.0;
    g_min_ = ng ? gmin : 1.0;
    tau_bound_s_ =
        basis_.lambda_min() > 0.0 ? c_max_ / (g_min_ * basis_.lambda_min()) : std::numeric_limits<double>::infinity();
    for (auto* m : {&w0_, &acc_, &tmp_, &x_.re, &x_.im, &r_.re, &r_.im, &z_.re, &z_.im, &p_.re, &p_.im, &q_.re, &q_.im})
        m->create(h, w);
}

void MismatchedRcRedistributor::apply_k(const cv::Mat_<double>& v, cv::Mat_<double>& out) const
{
    const int w = v.cols, h = v.rows;
    out.create(h, w);
    out.setTo(0.0);
    for (int y = 0; y < h; ++y) {
        const double* vr = v[y];
        double* o = out[y];
        const double* gr = w > 1 ? g_.right_s[y] : nullptr;
        for (int x = 0; x + 1 < w; ++x) {
            const double d = gr[x] * (vr[x] - vr[x + 1]);
            o[x] += d;
            o[x + 1] -= d;
        }
        if (y + 1 < h) {
            const double* vd = v[y + 1];
            double* od = out[y + 1];
            const double* gd = g_.down_s[y];
            for (int x = 0; x < w; ++x) {
                const double d = gd[x] * (vr[x] - vd[x]);
                o[x] += d;
                od[x] -= d;
            }
        }
    }
}

void MismatchedRcRedistributor::solve_pattern(const cv::Mat_<double>& slew)
{
    // K·U = −(C·a − C·ā_C): preconditioned CG on the consistent singular
    // system, iterates kept mean-free by the pseudo-inverse preconditioner.
    const int n = c_.rows * c_.cols;
    double cas = 0.0;
    for (int i = 0; i < n; ++i) cas += flat(c_)[i] * flat(slew)[i];
    slew_cmean_ = cas / c_sum_;
    cv::Mat_<double>& b = r_.re;  // residual starts as b
    double bmean = 0.0;
    for (int i = 0; i < n; ++i) {
        b.ptr<double>()[i] = -(flat(c_)[i] * (flat(slew)[i] - slew_cmean_));
        bmean += b.ptr<double>()[i];
    }
    bmean /= n;
    for (int i = 0; i < n; ++i) b.ptr<double>()[i] -= bmean;  // exact consistency (Σb = 0)
    pattern_.create(c_.rows, c_.cols);
    pattern_.setTo(0.0);
    const double lam_min = basis_.lambda_min();
    const double denom = g_min_ * lam_min;
    const double target = 0.125 * tol_v_;  // ‖δU‖∞ ≤ 2‖r‖/denom ≤ tol/4
    auto precond = [&](const cv::Mat_<double>& r, cv::Mat_<double>& z) {
        basis_.forward(r, spec_a_);
        const double gm = g_mean_;
        basis_.for_each_slot(spec_a_, [gm](double& v, double lam) { v = lam > 0.0 ? v / (gm * lam) : 0.0; });
        basis_.inverse(spec_a_, z);
    };
    auto norm2 = [n](const cv::Mat_<double>& m) {
        double s = 0.0;
        for (int i = 0; i < n; ++i) s += flat(m)[i] * flat(m)[i];
        return std::sqrt(s);
    };
    cv::Mat_<double>& r = r_.re;
    cv::Mat_<double>& z = z_.re;
    cv::Mat_<double>& p = p_.re;
    cv::Mat_<double>& q = q_.re;
    double rn = norm2(r);
    pattern_res_bound_ = denom > 0.0 ? 2.0 * rn / denom : 0.0;
    if (!(denom > 0.0) || rn / denom <= target) return;
    precond(r, z);
    z.copyTo(p);
    double rho = r.dot(z);
    int it = 0;
    for (; it < max_iter_; ++it) {
        apply_k(p, q);
        const double alpha = rho / p.dot(q);
        for (int i = 0; i < n; ++i) {
            flat(pattern_)[i] += alpha * flat(p)[i];
            r.ptr<double>()[i] -= alpha * flat(q)[i];
        }
        rn = norm2(r);
        if (rn / denom <= target) break;
        precond(r, z);
        const double rho_new = r.dot(z);
        const double beta = rho_new / rho;
        rho = rho_new;
        for (int i = 0; i < n; ++i) p.ptr<double>()[i] = flat(z)[i] + beta * flat(p)[i];
    }
    report_.iterations += it + 1;
    report_.max_solve_iterations = std::max(report_.max_solve_iterations, it + 1);
    if (rn / denom > target) report_.converged = false;
    pattern_res_bound_ = 2.0 * rn / denom;
    // ΣC·U = 0: the charge of the quasi-static pattern belongs to the mean.
    const double cu = pattern_.dot(c_) / c_sum_;
    pattern_ -= cu;
}

void MismatchedRcRedistributor::precondition_shifted(double t, cplx theta, const CPlane& r, CPlane& z)
{
    basis_.forward(r.re, spec_a_);
    basis_.forward(r.im, spec_b_);
    const double tg = t * g_mean_, cm = c_mean_;
    basis_.for_each_slot_pair(spec_a_, spec_b_, [tg, cm, theta](double& a, double& b, double lam) {
        const cplx d = 1.0 / (tg * lam - theta * cm);
        const cplx v = cplx(a, b) * d;
        a = v.real();
        b = v.imag();
    });
    basis_.inverse(spec_a_, z.re);
    basis_.inverse(spec_b_, z.im);
}

void MismatchedRcRedistributor::apply_shifted(double t, cplx theta, const CPlane& x, CPlane& out)
{
    // (t·K − θ·C)·x, real and imaginary parts.
    apply_k(x.re, out.re);
    apply_k(x.im, out.im);
    const int n = c_.rows * c_.cols;
    const double tr = theta.real(), ti = theta.imag();
    const double* c = flat(c_);
    const double* xr = flat(x.re);
    const double* xi = flat(x.im);
    double* orr = flat(out.re);
    double* oi = flat(out.im);
    for (int i = 0; i < n; ++i) {
        const double kr = orr[i], ki = oi[i];
        orr[i] = t * kr - c[i] * (tr * xr[i] - ti * xi[i]);
        oi[i] = t * ki - c[i] * (tr * xi[i] + ti * xr[i]);
    }
}

int MismatchedRcRedistributor::solve_shifted(double t_s, cplx theta, const cv::Mat_<double>& rhs_re,
                                             const cv::Mat_<double>& rhs_im, double target_v, double& bound_v)
{
    // Preconditioned COCG (van der Vorst & Melissen 1990) for the complex
    // symmetric system (t·K − θ·C)·x = b; bilinear (unconjugated) products.
    const int n = c_.rows * c_.cols;
    const double scale = 1.0 / (std::abs(theta.imag()) * std::sqrt(c_min_));
    auto bound = [&]() {
        double s = 0.0;
        const double* rr = flat(r_.re);
        const double* ri = flat(r_.im);
        const double* ic = flat(inv_sqrt_c_);
        for (int i = 0; i < n; ++i) {
            const double a = rr[i] * ic[i], b = ri[i] * ic[i];
            s += a * a + b * b;
        }
        return std::sqrt(s) * scale;
    };
    auto bdot = [n](const CPlane& a, const CPlane& b) {
        double re = 0.0, im = 0.0;
        const double *ar = flat(a.re), *ai = flat(a.im), *br = flat(b.re), *bi = flat(b.im);
        for (int i = 0; i < n; ++i) {
            re += ar[i] * br[i] - ai[i] * bi[i];
            im += ar[i] * bi[i] + ai[i] * br[i];
        }
        return cplx(re, im);
    };
    x_.re.setTo(0.0);
    x_.im.setTo(0.0);
    rhs_re.copyTo(r_.re);
    rhs_im.copyTo(r_.im);
    bound_v = bound();
    if (bound_v <= target_v) return 0;
    precondition_shifted(t_s, theta, r_, z_);
    z_.re.copyTo(p_.re);
    z_.im.copyTo(p_.im);
    cplx rho = bdot(r_, z_);
    int it = 0;
    while (it < max_iter_) {
        ++it;
        apply_shifted(t_s, theta, p_, q_);
        const cplx alpha = rho / bdot(p_, q_);
        const double ar = alpha.real(), ai = alpha.imag();
        {
            double *xr = flat(x_.re), *xi = flat(x_.im), *rr = flat(r_.re), *ri = flat(r_.im);
            const double *pr = flat(p_.re), *pi = flat(p_.im), *qr = flat(q_.re), *qi = flat(q_.im);
            for (int i = 0; i < n; ++i) {
                xr[i] += ar * pr[i] - ai * pi[i];
                xi[i] += ar * pi[i] + ai * pr[i];
                rr[i] -= ar * qr[i] - ai * qi[i];
                ri[i] -= ar * qi[i] + ai * qr[i];
            }
        }
        bound_v = bound();
        if (bound_v <= target_v) break;
        precondition_shifted(t_s, theta, r_, z_);
        const cplx rho_new = bdot(r_, z_);
        const cplx beta = rho_new / rho;
        rho = rho_new;
        const double br = beta.real(), bi = beta.imag();
        double *pr = flat(p_.re), *pi = flat(p_.im);
        const double *zr = flat(z_.re), *zi = flat(z_.im);
        for (int i = 0; i < n; ++i) {
            const double a = pr[i], b = pi[i];
            pr[i] = zr[i] + br * a - bi * b;
            pi[i] = zi[i] + br * b + bi * a;
        }
    }
    return it;
}

bool MismatchedRcRedistributor::update_slew(const cv::Mat_<double>& slew, double gain)
{
    if (slew.empty() || gain == 0.0) return false;
    cv::Mat_<double> s = slew.isContinuous() ? slew : slew.clone();
    const std::uint64_t hsh = plane_hash(s);
    if (!slew_valid_ || hsh != slew_hash_) {
        double mn, mx;
        cv::minMaxLoc(s, &mn, &mx);
        slew_zero_ = (mn == 0.0 && mx == 0.0);
        if (!slew_zero_) solve_pattern(s);
        slew_hash_ = hsh;
        slew_valid_ = true;
    }
    return !slew_zero_;
}

double MismatchedRcRedistributor::settle_time_s(const cv::Mat_<double>& va, const cv::Mat_<double>& slew, double gain)
{
    const int w = basis_.width(), h = basis_.height();
    const int n = w * h;
    if (va.rows != h || va.cols != w || (!slew.empty() && (slew.rows != h || slew.cols != w)))
        throw std::invalid_argument("MismatchedRcRedistributor::settle_time_s: plane size differs");
    if (!std::isfinite(gain)) throw std::invalid_argument("MismatchedRcRedistributor::settle_time_s: gain not finite");
    if (!(basis_.lambda_min() > 0.0)) return 0.0;
    const bool have_slew = update_slew(slew, gain);
    cv::Mat_<double> v = va.isContinuous() ? va : va.clone();
    const double m0 = v.dot(c_) / c_sum_;
    const double* vv = flat(v);
    const double* u = have_slew ? flat(pattern_) : nullptr;
    const double* c = flat(c_);
    // ‖C^½·W0‖₂ with W0 = V0 − m0 − g·U made C-mean-free, as in apply().
    double s0 = 0.0;
    for (int i = 0; i < n; ++i) s0 += c[i] * (vv[i] - m0 - (u ? gain * u[i] : 0.0));
    const double wc = s0 / c_sum_;
    double normc = 0.0;
    for (int i = 0; i < n; ++i) {
        const double d = vv[i] - m0 - (u ? gain * u[i] : 0.0) - wc;
        normc += c[i] * d * d;
    }
    const double x = std::sqrt(normc) / std::sqrt(c_min_);
    if (x < kCheapResidualV) return 0.0;
    const double rate = g_min_ * basis_.lambda_min() / c_max_;
    return (std::log(x / kCheapResidualV) + 1e-6) / rate;
}

void MismatchedRcRedistributor::apply(cv::Mat_<double>& va_v, const cv::Mat_<double>& slew_v_per_s, double gain,
                                      double duration_s)
{
    const int w = basis_.width(), h = basis_.height();
    const int n = w * h;
    if (va_v.rows != h || va_v.cols != w)
        throw std::invalid_argument("MismatchedRcRedistributor::apply: va plane is " + std::to_string(va_v.cols) + "x" +
                                    std::to_string(va_v.rows) + ", expected " + std::to_string(w) + "x" +
                                    std::to_string(h));
    if (!slew_v_per_s.empty() && (slew_v_per_s.rows != h || slew_v_per_s.cols != w))
        throw std::invalid_argument("MismatchedRcRedistributor::apply: slew size differs from va");
    if (!(duration_s >= 0.0) || !std::isfinite(duration_s) || !std::isfinite(gain))
        throw std::invalid_argument("MismatchedRcRedistributor::apply: bad duration or gain");
    report_ = MismatchSolveReport{};
    if (duration_s == 0.0) return;

    const bool have_slew = update_slew(slew_v_per_s, gain);

    cv::Mat_<double> v = va_v.isContinuous() ? va_v : va_v.clone();
    double v0_min = 0.0;
    cv::minMaxLoc(v, &v0_min, nullptr);
    const double m0 = v.dot(c_) / c_sum_;
    const double m_t = m0 - (have_slew ? gain * slew_cmean_ * duration_s : 0.0);
    // W0 = V0 − m0 − g·U, then ΣC·W0 = 0 exactly (up to rounding).
    double* w0 = flat(w0_);
    const double* vv = flat(v);
    const double* u = have_slew ? flat(pattern_) : nullptr;
    for (int i = 0; i < n; ++i) w0[i] = vv[i] - m0 - (u ? gain * u[i] : 0.0);
    const double wc = w0_.dot(c_) / c_sum_;
    double normc = 0.0;
    for (int i = 0; i < n; ++i) {
        w0[i] -= wc;
        normc += flat(c_)[i] * w0[i] * w0[i];
    }
    normc = std::sqrt(normc);  // ‖C^½·W0‖₂ (C^½ V)
    const double to_inf = 1.0 / std::sqrt(c_min_);
    if (have_slew) report_.pattern_bound_v = std::abs(gain) * pattern_res_bound_;

    const double decay =
        basis_.lambda_min() > 0.0 ? std::exp(-duration_s * g_min_ * basis_.lambda_min() / c_max_) : 1.0;
    double* out = flat(v);
    if (decay * normc * to_inf < kCheapResidualV) {
        report_.cheap_path = true;
        report_.transient_bound_v = decay * normc * to_inf;
        for (int i = 0; i < n; ++i) out[i] = m_t + (u ? gain * u[i] : 0.0);
    } else {
        // W(t) ≈ α0·W0 + Re Σ v_i,  (t·K − θ_i·C)·v_i = α_i·C·W0.
        double* acc = flat(acc_);
        for (int i = 0; i < n; ++i) acc[i] = cram14::kAlpha0 * w0[i];
        cv::Mat_<double>& cw = tmp_;
        cv::multiply(c_, w0_, cw);
        cv::Mat_<double> b_re(h, w), b_im(h, w);
        const double per_solve = tol_v_ / cram14::kPoles;
        for (int k = 0; k < cram14::kPoles; ++k) {
            const cplx a = cram14::alpha()[k];
            cv::multiply(cw, cv::Scalar(a.real()), b_re);
            cv::multiply(cw, cv::Scalar(a.imag()), b_im);
            double bound_v = 0.0;
            const int it = solve_shifted(duration_s, cram14::theta()[k], b_re, b_im, per_solve, bound_v);
            report_.iterations += it;
            report_.max_solve_iterations = std::max(report_.max_solve_iterations, it);
            if (bound_v > per_solve) report_.converged = false;
            report_.cg_bound_v += bound_v;
            const double* xr = flat(x_.re);
            for (int i = 0; i < n; ++i) acc[i] += xr[i];
        }
        // Charge conservation: the exact propagator keeps ΣC·W = 0.
        const double ac = acc_.dot(c_) / c_sum_;
        report_.rational_bound_v = cram14::kError * normc * to_inf;
        for (int i = 0; i < n; ++i) out[i] = m_t + (u ? gain * u[i] : 0.0) + acc[i] - ac;
    }
    if (floor_v_ > -std::numeric_limits<double>::infinity()) {
        // Same one-sided bound as RcRedistributor (see its header).
        double a_max = 0.0;
        if (have_slew) {
            double mn, mx;
            cv::minMaxLoc(slew_v_per_s, &mn, &mx);
            a_max = std::max(std::abs(mn), std::abs(mx));
        }
        if (v0_min - std::abs(gain) * duration_s * a_max <= floor_v_)
            report_.clip_bound_v = std::abs(gain) * duration_s * a_max;
        cv::max(v, floor_v_, v);
    }
    if (v.data != va_v.data) v.copyTo(va_v);
}

}  // namespace sehdr::rc
