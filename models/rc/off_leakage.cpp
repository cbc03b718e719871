#include "rc/off_leakage.hpp"

#include "kernels/interval_update.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <type_traits>

// The row loops that vectorise are also compiled for AVX2 and chosen at run
// time (same IEEE operations, no contraction: the same values bit for bit).
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define SEHDR_WIDE __attribute__((target_clones("arch=x86-64-v4", "avx2", "default")))
#else
#define SEHDR_WIDE
#endif

namespace sehdr::rc {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Rows per parallel block.  The predictor's two halo rows are recomputed per
// block, but a block's rows of the ~12 planes must stay in L2 between the
// predictor and the corrector: 32-row blocks (QVGA: 1 MB) measured slower
// than 8-row ones.  Sums are kept per kernels::kRowsPerBlock group whatever
// the block length (for_blocks).
constexpr int kBlockRows = kernels::kRowsPerBlock;

// Time average over [0, h] of the clipped ramp v(t) = max(v0 − σ·t, floor)
// (σ ≤ 0: rising, never clipped).
inline double ramp_avg(double v0, double sigma, double h, double floor_v)
{
    if (!(sigma > 0.0)) return v0 - 0.5 * sigma * h;
    if (!(v0 > floor_v)) return floor_v;
    if (v0 - sigma * h >= floor_v) return v0 - 0.5 * sigma * h;  // not clipped within h (no division)
    const double t_hit = (v0 - floor_v) / sigma;
    return (0.5 * (v0 + floor_v) * t_hit + floor_v * (h - t_hit)) / h;
}

// ∫_0^h |v(t) − c| dt for the same clipped ramp.
inline double ramp_abs_dev_integral(double v0, double sigma, double h, double floor_v, double c)
{
    // |linear − c| from a to b over T.
    auto lin = [](double a, double b, double T) {
        if ((a >= 0) == (b >= 0)) return 0.5 * T * std::abs(a + b);
        return 0.5 * T * (a * a + b * b) / std::abs(a - b);
    };
    if (!(sigma > 0.0)) return lin(v0 - c, v0 - sigma * h - c, h);
    if (!(v0 > floor_v)) return h * std::abs(floor_v - c);
    if (v0 - sigma * h >= floor_v) return lin(v0 - c, v0 - sigma * h - c, h);  // not clipped within h
    const double t_hit = std::min((v0 - floor_v) / sigma, h);
    return lin(v0 - c, v0 - sigma * t_hit - c, t_hit) + (h - t_hit) * std::abs(floor_v - c);
}

// One buffer over a ramp of constant slew σ (falling for σ > 0, rising
// otherwise), clipped at the floor when falling.
inline kernels::SegmentStep step_ramp(bool on, double v0, double sigma, double h, double win,
                                      const kernels::Thresholds& th, double floor_v)
{
    if (sigma >= 0.0) {
        // Falling: step_segment, without its division where the ramp stays above the
        // fall point over the whole sub-step (the common case of an on buffer).
        const double lin = v0 - sigma * h;
        if (!on || !(lin < th.fall_v)) return {on ? std::max(win, 0.0) : 0.0, on, std::max(lin, floor_v)};
        return kernels::step_segment(on, v0, sigma, h, win, th, floor_v);
    }
    kernels::SegmentStep r{0.0, on, v0 - sigma * h};
    const double w = std::max(win, 0.0);
    if (on) {
        r.on_time_s = std::min(h, w);
    } else {
        // off -> on once the input rises strictly above rise_v.
        const double tr = v0 > th.rise_v ? 0.0 : (th.rise_v - v0) / (-sigma);
        if (tr < h) {
            r.on_after = true;
            r.on_time_s = std::max(std::min(h, w) - tr, 0.0);
        }
    }
    return r;
}

// The predictor's ramp_avg over a row, branch-free (every case evaluated,
// then selected: the same arithmetic as ramp_avg) so that it vectorises.
SEHDR_WIDE void predictor_row(int W, const double* __restrict vp, const double* __restrict ap,
                              const double* __restrict d, double* __restrict ws, double g, double h, double fl)
{
    for (int x = 0; x < W; ++x) {
        const double v0 = vp[x], sigma = g * ap[x] - d[x];
        const double lin = v0 - sigma * h;
        const double t_hit = (v0 - fl) / sigma;
        const double clipped = (0.5 * (v0 + fl) * t_hit + fl * (h - t_hit)) / h;
        const double linear = v0 - 0.5 * sigma * h;
        const bool falls = sigma > 0.0;
        ws[x] = !falls ? linear : !(v0 > fl) ? fl : lin >= fl ? linear : clipped;
    }
}

// |linear − c| integrated from a to b over T (ramp_abs_dev_integral's lin),
// branch-free: both cases evaluated, then selected.
inline double lin_abs_sel(double a, double b, double T)
{
    const double same_sign = 0.5 * T * std::abs(a + b);
    const double sign_change = 0.5 * T * (a * a + b * b) / std::abs(a - b);
    return ((a >= 0) == (b >= 0)) ? same_sign : sign_change;
}

// The corrector for the falling nodes (σ > 0) whose buffer does not switch,
// one row in one branch-free loop that the compiler vectorises: every case of
// a falling clipped ramp (above the rail all along, clipping within the
// sub-step, at the rail) is evaluated, then selected, with the same
// arithmetic as step_ramp, ramp_avg and ramp_abs_dev_integral.  fast[x] says
// which nodes it took; the others (rising or flat ramps, on → off
// crossings) keep q, tint and buffer state here (q + 0 = q for every q ≥ 0:
// an unconditional store) and are done in full by the caller.  (With the
// crossing in this loop too, GCC 12 no longer vectorises it.)  cl[x] is every node's charge lost at the
// rail (0 if none).
struct CommonRamp {
    double g, h, floor_v, win, w_on, fall_uniform_v, half_hyst;
};

template <bool kVth, bool kTint, bool kForced>
SEHDR_WIDE void common_ramp_row(int W, const double* __restrict v0p, const double* __restrict ws,
                                const double* __restrict ap, const double* __restrict d, const double* __restrict vthp,
                                const double* __restrict cp, const std::uint8_t* __restrict onp, double* __restrict qp,
                                double* __restrict tp, double* __restrict vp, double* __restrict sg,
                                double* __restrict wd, double* __restrict up, double* __restrict iup,
                                double* __restrict cl, std::uint8_t* __restrict fast, const CommonRamp k)
{
    const double g = k.g, h = k.h, fl = k.floor_v, w = k.w_on;
    for (int x = 0; x < W; ++x) {
        const double fall = kVth ? vthp[x] - k.half_hyst : k.fall_uniform_v;
        const double v0 = v0p[x], wsx = ws[x];
        const double sigma = g * ap[x] - d[x];
        const double lin = v0 - sigma * h;
        const double v1 = std::max(lin, fl);
        const bool on = onp[x] != 0;
        const bool above = v0 > fl, unclipped = lin >= fl;
        // Bitwise, not short-circuit: no branch in the loop.  A buffer that
        // switches (on, ending below its fall point) is left to the caller.
        const bool ok = (sigma > 0.0) & ((above & (!on | !(lin < fall))) | (!above & !on));
        const double ton_ramp = on ? w : 0.0;
        const double ton = kForced ? k.win : ton_ramp;
        // ramp_avg and ramp_abs_dev_integral: at the rail, above it all along, clipping.
        const double t_hit = (v0 - fl) / sigma;
        const double avg_clip = (0.5 * (v0 + fl) * t_hit + fl * (h - t_hit)) / h;
        const double avg = !above ? fl : unclipped ? v0 - 0.5 * sigma * h : avg_clip;
        const double t_c = std::min(t_hit, h);
        const double a0 = v0 - wsx;
        const double dev_rail = h * std::abs(fl - wsx);
        // The linear part once, on the operands of the case that applies
        // (above all along: to lin over h; clipping: to the rail over t_c).
        const double lin_part = lin_abs_sel(a0, unclipped ? lin - wsx : v0 - sigma * t_c - wsx, unclipped ? h : t_c);
        const double dev = !above ? dev_rail : unclipped ? lin_part : lin_part + (h - t_c) * std::abs(fl - wsx);
        qp[x] += ok ? g * ton : 0.0;
        if constexpr (kTint) tp[x] += ok ? ton : 0.0;
        vp[x] = v1;
        sg[x] = sigma;
        wd[x] = avg - wsx;
        up[x] = std::max(std::abs(a0), std::abs(v1 - wsx));
        iup[x] = dev;
        const double c = cp[x];
        cl[x] = lin < fl ? c * (fl - lin) : 0.0;
        fast[x] = ok ? 1 : 0;
    }
}

// Per-node error contributions of one row (sweep 4), branch-free so that it
// vectorises: every rail case evaluated, then selected.  Into cb the
// contribution to e(t1), into dl the on-time bound's δ_i, into en the node's
// new bound.  The start errors carried over the sub-step (the header's ê_i):
// lin = e + h·(κ·e + inf) with inf = Σ_j G_ij (e_j − e_i)/C_i, over the whole
// sub-step lin + tail, at its end e^{−κh}·lin + tail; a uniform start bound
// (kUniformE) is carried over unchanged, exp(−hA) having row sums 1.
struct BoundTerms {
    double h, floor_v, e_prov, third;
    double kappa, decay, tail, e_uniform;
};

template <bool kUniformE>
SEHDR_WIDE void bound_row(int W, const double* __restrict kp, const double* __restrict qns, const double* __restrict qq,
                          const double* __restrict v0p, const double* __restrict v1p, const double* __restrict sg,
                          const double* __restrict rs, const double* __restrict d, const double* __restrict e,
                          const double* __restrict inf, double* __restrict cb, double* __restrict dl,
                          double* __restrict en, const BoundTerms t)
{
    const double h = t.h, fl = t.floor_v, e_prov = t.e_prov, third = t.third;
    for (int x = 0; x < W; ++x) {
        double es = t.e_uniform, ee = t.e_uniform;
        if constexpr (!kUniformE) {
            const double lin = e[x] + h * (t.kappa * e[x] + inf[x]);
            es = lin + t.tail;
            ee = t.decay * lin + t.tail;
        }
        const double kap = kp[x];
        const double loc2 = 2.0 * kap * h * qns[x];
        const double v0 = v0p[x], v1 = v1p[x];
        // Rail.  A node the model holds at the rail at t1 whose exact fall
        // rate stays positive (σ_i − R_i − 2κ_i·e_prov > 0) is at the rail at
        // t1 too once its exact unclipped continuation, within
        // ê_i + Q_i + loc2 + third of the model's lin = v0 − σ_i·h, is below it:
        // |e_i(t1)| ≤ max(0, lin − VL_a + ê_i + Q_i + loc2 + third).  Other
        // nodes that may touch the rail: the projection is 1-Lipschitz, first
        // order in ∫|r_i|.  The rest: the signed Duhamel term.
        const double lin = v0 - sg[x] * h;
        const bool falls = sg[x] - rs[x] - 2.0 * kap * e_prov > 0.0;
        const double held = std::max(0.0, qq[x] + loc2 - (fl - lin));
        const bool near_rail = !(std::min(v0, v1) - (es + qq[x] + loc2 + third) > fl);
        const double duhamel = h * std::abs(d[x]) + loc2;
        // The model stays above the rail: either the exact node does too
        // (signed Duhamel term) or it reached the rail and stays there
        // (|e_i(t1)| = v1 − VL_a).
        const double may_reach = std::max(duhamel, v1 - fl - ee - third);
        const double may_leave = qq[x] + loc2;
        const bool at_rail = !(v1 > fl) & falls;
        cb[x] = at_rail ? held : near_rail ? (falls ? may_reach : may_leave) : duhamel;
        dl[x] = es + (qq[x] + loc2) + third;
        en[x] = (ee + cb[x]) + third;
    }
}

// How many nodes of a row fall (g·a_i > 0): grid_at_rail's scan of the slews.
SEHDR_WIDE int count_falling(int W, const double* __restrict ap, double gain)
{
    int n = 0;
    for (int x = 0; x < W; ++x) n += gain * ap[x] > 0.0 ? 1 : 0;
    return n;
}

// max(m0, v[0], ..., v[W−1]) as the chain m = std::max(m, v[x]) gives it, in
// eight lanes so that it vectorises: max is exact, and with m0 ≥ +0 and not
// NaN (as every caller's is) the lanes keep what the chain keeps (a NaN is
// passed over, −0 never replaces +0), so the value is the same bit for bit.
SEHDR_WIDE double row_max(int W, const double* __restrict v, double m0)
{
    constexpr int kLanes = 8;
    double m[kLanes];
    for (double& l : m) l = m0;
    int x = 0;
    for (; x + kLanes <= W; x += kLanes)
        for (int l = 0; l < kLanes; ++l) m[l] = std::max(m[l], v[x + l]);
    for (int l = 0; x < W; ++x, ++l) m[l] = std::max(m[l], v[x]);
    double r = m[0];
    for (int l = 1; l < kLanes; ++l) r = std::max(r, m[l]);
    return r;
}

// Σ_x c[x]·v[x] (c null: Σ_x v[x]) in eight lanes added in a fixed order, so
// that it vectorises and gives the same value on every instruction set.
SEHDR_WIDE double row_dot(int W, const double* __restrict c, const double* __restrict v)
{
    constexpr int kLanes = 8;
    double s[kLanes] = {};
    int x = 0;
    for (; x + kLanes <= W; x += kLanes)
        for (int l = 0; l < kLanes; ++l) s[l] += (c ? c[x + l] : 1.0) * v[x + l];
    for (int l = 0; x < W; ++x, ++l) s[l] += (c ? c[x] : 1.0) * v[x];
    double r = 0;
    for (const double l : s) r += l;
    return r;
}

// Sweep 3's sups and integrals of one row: rs += 2κ_i·u_i, qq += 2κ_i·U_i;
// returns max(m0, rs) (row_max).
SEHDR_WIDE double residual_row(int W, const double* __restrict kp, const double* __restrict up,
                               const double* __restrict iup, double* __restrict rs, double* __restrict qq, double m0)
{
    for (int x = 0; x < W; ++x) {
        rs[x] += 2.0 * kp[x] * up[x];
        qq[x] += 2.0 * kp[x] * iup[x];
    }
    return row_max(W, rs, m0);
}

// The buffer on-time bound of one row (sweep 4 and the rail pass),
// branch-free so that it vectorises.  Within the sub-step the exact node lies
// within δ_i (dl) of the model ramp from v0 to v1 at slew σ_i (sg): its
// comparator can differ only while the ramp is within δ_i of a switching
// point, at most min(window, 2δ_i/|σ_i|) (twice that with hysteresis), and
// the whole window while the state is ambiguous (the node stayed inside the
// hysteresis band widened by δ_i).  Both cases are evaluated, then selected,
// with the same arithmetic as the per-node form this replaced.
struct OnTimeTerms {
    double g, win, fall_uniform_v, rise_uniform_v, half_hyst;
};

template <bool kVth>
SEHDR_WIDE void ontime_bound_row(int W, const double* __restrict vthp, const double* __restrict v0p,
                                 const double* __restrict v1p, const double* __restrict sg, const double* __restrict dl,
                                 double* __restrict qe, std::uint8_t* __restrict amb, const OnTimeTerms k)
{
    const double g = k.g, win = k.win;
    for (int x = 0; x < W; ++x) {
        // make_thresholds: vth ∓ 0.5·hysteresis.
        const double fall = kVth ? vthp[x] - k.half_hyst : k.fall_uniform_v;
        const double rise = kVth ? vthp[x] + k.half_hyst : k.rise_uniform_v;
        const double v0 = v0p[x], v1 = v1p[x];
        const double delta = dl[x];
        const double lo = std::min(v0, v1) - delta, hi = std::max(v0, v1) + delta;
        const bool near = ((lo <= fall) & (fall <= hi)) | ((lo <= rise) & (rise <= hi));
        const double sgm = std::abs(sg[x]);
        const double add = g * (sgm > 0 ? std::min(win, 2.0 * delta / sgm * (fall == rise ? 1.0 : 2.0)) : win);
        const bool a = amb[x] != 0;
        const double q = qe[x];
        qe[x] = a ? q + g * win : near ? q + add : q;
        const bool in_band = (v1 >= fall - delta) & (v1 <= rise + delta);
        amb[x] = ((a | near) & in_band) ? 1 : 0;
    }
}

// Calls f(std::true_type{}) or f(std::false_type{}): a loop-invariant case
// compiled as its own loop instead of tested per node.
template <class F>
inline void with_flag(bool b, F&& f)
{
    if (b)
        f(std::true_type{});
    else
        f(std::false_type{});
}

}  // namespace

double r_off_at(double r_off_ref_ohm, double temperature_k, double reference_k, double doubling_k)
{
    if (std::isinf(r_off_ref_ohm)) return r_off_ref_ohm;
    return r_off_ref_ohm * std::exp2(-(temperature_k - reference_k) / doubling_k);
}

OffLeakageSolver::OffLeakageSolver(OffLeakageNetwork net, OffLeakageOptions opt) : net_(std::move(net)), opt_(opt)
{
    const int W = net_.width, H = net_.height;
    if (W < 1 || H < 1) throw std::invalid_argument("OffLeakageSolver: grid must be at least 1x1");
    if (!(net_.r_off_ohm > 0.0)) throw std::invalid_argument("OffLeakageSolver: r_off must be > 0 Ohm");
    if (!(net_.c_a_f > 0.0) || !std::isfinite(net_.c_a_f))
        throw std::invalid_argument("OffLeakageSolver: c_a must be > 0 F");
    if (!(opt_.max_step_rel > 0.0) || opt_.max_step_rel > 0.25)
        throw std::invalid_argument("OffLeakageSolver: max_step_rel must lie in (0, 0.25]");
    if (!net_.c_a_plane.empty() && (net_.c_a_plane.rows != H || net_.c_a_plane.cols != W))
        throw std::invalid_argument("OffLeakageSolver: C_a plane size differs from the grid");
    const bool gp = !net_.g_plane.right_s.empty() || !net_.g_plane.down_s.empty();
    if (gp && (net_.g_plane.right_s.rows != H || net_.g_plane.right_s.cols != W - 1 ||
               net_.g_plane.down_s.rows != H - 1 || net_.g_plane.down_s.cols != W))
        throw std::invalid_argument("OffLeakageSolver: conductance planes do not fit the grid");
    // Own the planes: they are read on every sub-step, and a caller's later
    // write to its cv::Mat (a shallow copy) must not reach the solver.
    net_.c_a_plane = net_.c_a_plane.clone();
    net_.g_plane = {net_.g_plane.right_s.clone(), net_.g_plane.down_s.clone()};
    for (const double c : net_.c_a_plane)
        if (!(c > 0.0) || !std::isfinite(c))
            throw std::invalid_argument("OffLeakageSolver: every C_a of the plane must be finite and > 0 F");
    for (const cv::Mat_<double>* m : {&net_.g_plane.right_s, &net_.g_plane.down_s})
        for (const double g : *m)
            if (!(g >= 0.0) || !std::isfinite(g))
                throw std::invalid_argument("OffLeakageSolver: every switch conductance must be finite and >= 0 S");
    g_uniform_ = std::isinf(net_.r_off_ohm) ? 0.0 : 1.0 / net_.r_off_ohm;
    uniform_ = !gp && net_.c_a_plane.empty();
    kappa_i_.create(H, W);
    kappa_ = 0;
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            double s = 0;
            if (x > 0) s += g_right(y, x - 1);
            if (x + 1 < W) s += g_right(y, x);
            if (y > 0) s += g_down(y - 1, x);
            if (y + 1 < H) s += g_down(y, x);
            kappa_i_(y, x) = s / c_at(y, x);
            kappa_ = std::max(kappa_, kappa_i_(y, x));
        }
    if (gp && std::isinf(net_.r_off_ohm)) kappa_ = 0;  // planes ignored for open switches
    h_max_s_ = kappa_ > 0 ? opt_.max_step_rel / kappa_ : kInf;
}

double OffLeakageSolver::g_right(int y, int x) const
{
    return net_.g_plane.right_s.empty() ? g_uniform_ : net_.g_plane.right_s(y, x);
}

double OffLeakageSolver::g_down(int y, int x) const
{
    return net_.g_plane.down_s.empty() ? g_uniform_ : net_.g_plane.down_s(y, x);
}

void OffLeakageSolver::uniform_bound(bool weighted_mean)
{
    if (e_uniform_) return;
    if (weighted_mean) {
        // Σ C_i e_i / Σ C_i, rows in order (the same value at any thread count).
        const bool uniform_c = net_.c_a_plane.empty();
        double ce = 0, c = 0;
        for (int y = 0; y < net_.height; ++y) {
            const double* cp = uniform_c ? nullptr : net_.c_a_plane[y];
            ce += row_dot(net_.width, cp, e_[y]);
            c += uniform_c ? double(net_.width) : row_dot(net_.width, nullptr, cp);
        }
        e_bound_v_ = ce / c;
    }
    e_uniform_ = true;  // else e_bound_v_ is the largest already
}

LeakageReport OffLeakageSolver::advance(const LeakagePlanes& P, const LeakageInputs& in,
                                        const std::vector<LeakageStretch>& stretches, BoundStart start)
{
    const int W = net_.width, H = net_.height;
    auto fits = [&](const cv::Mat& m) { return m.rows == H && m.cols == W; };
    if (!P.va_v || !P.on || !P.q_s || !in.slew_v_per_s)
        throw std::invalid_argument("OffLeakageSolver::advance: va, on, q and slew planes are required");
    if (!fits(*P.va_v) || !fits(*P.on) || !fits(*P.q_s) || !fits(*in.slew_v_per_s) || (P.tint_s && !fits(*P.tint_s)) ||
        (P.q_error_s && !fits(*P.q_error_s)) || (in.vth_v && !fits(*in.vth_v)))
        throw std::invalid_argument("OffLeakageSolver::advance: plane size differs from the grid");
    uniform_bound(start == BoundStart::weighted_mean);
    LeakageReport rep;
    for (auto& w : watched_steps_) w.clear();
    for (const LeakageStretch& st : stretches) {
        if (!(st.duration_s >= 0.0) || !std::isfinite(st.duration_s))
            throw std::invalid_argument("OffLeakageSolver::advance: stretch duration must be finite and >= 0");
        if (st.duration_s == 0.0) continue;
        const int n = coupled() ? std::max(1, int(std::ceil(st.duration_s / h_max_s_))) : 1;
        const double h = st.duration_s / n;
        // On-time counts inside [0, window_s) of the stretch.
        auto sub_at = [&](int k) {
            const double off = (k == n - 1) ? st.duration_s - h : k * h;
            return Sub{h, st.gain, std::clamp(st.window_s - off, 0.0, h), int(&st - stretches.data()), off};
        };
        for (int k = 0; k < n; ++k) {
            // With the grid at the rail the per-node bound becomes uniform at its
            // largest (the rail pass carries one value), with or without the shortcut.
            const bool at_rail =
                coupled() && (opt_.rail_shortcut || !e_uniform_) && grid_at_rail(P, in, sub_at(k).gain);
            if (at_rail) uniform_bound(false);
            if (at_rail && opt_.rail_shortcut) {
                // A rail sub-step leaves Va, the buffers and the slews as they
                // were: the grid stays at the rail to the end of the stretch.
                rail_subs_.clear();
                for (int j = k; j < n; ++j) rail_subs_.push_back(sub_at(j));
                rail_substeps(P, in, rail_subs_, rep);
                rep.substeps += n - k;
                break;
            }
            const Sub s = sub_at(k);
            if (coupled())
                substep(P, in, s, rep);
            else
                uncoupled(P, in, s, rep);
            ++rep.substeps;
        }
    }
    rep.va_bound_v = e_bound_v_;
    if (P.q_error_s) {
        double mx = 0;
        cv::minMaxLoc(*P.q_error_s, nullptr, &mx);
        rep.max_q_error_s = mx;
    }
    return rep;
}

void OffLeakageSolver::uncoupled(const LeakagePlanes& P, const LeakageInputs& in, const Sub& s, LeakageReport& rep)
{
    const int W = net_.width, H = net_.height;
    const kernels::Thresholds th_u = kernels::make_thresholds(in.vth_uniform_v, in.hysteresis_v);
    for (std::size_t k = 0; k < watched_.size(); ++k) {
        const cv::Point n = watched_[k];
        watched_steps_[k].push_back(
            {s.stretch, s.t, s.h, s.gain, s.win, (*P.va_v)(n.y, n.x), s.gain * (*in.slew_v_per_s)(n.y, n.x)});
    }
    for (int y = 0; y < H; ++y) {
        double* vp = (*P.va_v)[y];
        std::uint8_t* onp = (*P.on)[y];
        double* qp = (*P.q_s)[y];
        double* tp = P.tint_s ? (*P.tint_s)[y] : nullptr;
        const double* ap = (*in.slew_v_per_s)[y];
        const double* vthp = in.vth_v ? (*in.vth_v)[y] : nullptr;
        for (int x = 0; x < W; ++x) {
            const kernels::Thresholds th = vthp ? kernels::make_thresholds(vthp[x], in.hysteresis_v) : th_u;
            const double slew = s.gain * ap[x];
            const kernels::SegmentStep r =
                kernels::step_segment(onp[x] != 0, vp[x], slew, s.h, s.win, th, in.va_floor_v);
            const double ton = in.force_on ? s.win : r.on_time_s;
            qp[x] += s.gain * ton;
            if (tp) tp[x] += ton;
            const double c = c_at(y, x);
            rep.photo_charge_c += c * slew * s.h;
            const double lin = vp[x] - slew * s.h;
            if (lin < in.va_floor_v) rep.clipped_charge_c += c * (in.va_floor_v - lin);
            onp[x] = r.on_after ? 1 : 0;
            vp[x] = r.v_after;
        }
    }
    for (std::size_t k = 0; k < watched_.size(); ++k) {
        const cv::Point n = watched_[k];
        WatchedStep& w = watched_steps_[k].back();
        w.v1_v = (*P.va_v)(n.y, n.x);
        w.q1_s = (*P.q_s)(n.y, n.x);
        w.on1 = (*P.on)(n.y, n.x) != 0;
    }
}

// Rows [r0, r1) of the deterministic row-block split (kBlockRows): every
// stage below writes only its own rows and reads the 3-row stencil of planes
// finished by the previous stage, so the result does not depend on the thread
// count.  Sums are kept per group of kernels::kRowsPerBlock rows, added in row
// order within a group and in group order at the end.
template <class Body>
void OffLeakageSolver::for_blocks(Body body) const
{
    const int H = net_.height, nb = (H + kBlockRows - 1) / kBlockRows;
    tbb::parallel_for(
        tbb::blocked_range<int>(0, nb, 1),
        [&](const tbb::blocked_range<int>& r) {
            for (int b = r.begin(); b != r.end(); ++b) body(b, b * kBlockRows, std::min(H, (b + 1) * kBlockRows));
        },
        tbb::simple_partitioner());
}

void OffLeakageSolver::inflow_row(const cv::Mat_<double>& v, int y, double* o) const
{
    const int H = net_.height;
    inflow_row(y > 0 ? v[y - 1] : nullptr, v[y], y + 1 < H ? v[y + 1] : nullptr, y, o);
}

SEHDR_WIDE void OffLeakageSolver::inflow_row(const double* up, const double* r, const double* dn, int y,
                                             double* o) const
{
    // Σ_j G_ij (v_j − v_i) / C_i (V/s), terms in the order left, right, up, down.
    const int W = net_.width;
    if (!uniform_) {
        for (int x = 0; x < W; ++x) {
            const double vi = r[x];
            double s = 0;
            if (x > 0) s += g_right(y, x - 1) * (r[x - 1] - vi);
            if (x + 1 < W) s += g_right(y, x) * (r[x + 1] - vi);
            if (up) s += g_down(y - 1, x) * (up[x] - vi);
            if (dn) s += g_down(y, x) * (dn[x] - vi);
            o[x] = s / c_at(y, x);
        }
        return;
    }
    const double k = g_uniform_ / net_.c_a_f;
    if (W == 1) {
        double t = 0.0;
        if (up) t += up[0] - r[0];
        if (dn) t += dn[0] - r[0];
        o[0] = t * k;
        return;
    }
    // One pass per row, no per-node branch in the interior (vectorised); the
    // missing neighbours of the border rows are selected outside the loop.
    auto row = [&](auto has_up, auto has_dn) {
        auto tail = [&](int x, double t) {
            if constexpr (decltype(has_up)::value) t += up[x] - r[x];
            if constexpr (decltype(has_dn)::value) t += dn[x] - r[x];
            return t * k;
        };
        o[0] = tail(0, 0.0 + (r[1] - r[0]));
        for (int x = 1; x + 1 < W; ++x) o[x] = tail(x, (0.0 + (r[x - 1] - r[x])) + (r[x + 1] - r[x]));
        o[W - 1] = tail(W - 1, 0.0 + (r[W - 2] - r[W - 1]));
    };
    // Written out, not through with_flag: the row loop must be inlined into
    // this function's AVX2 clone (with_flag's lambdas were not: default ISA).
    using T = std::true_type;
    using F = std::false_type;
    if (up && dn)
        row(T{}, T{});
    else if (up)
        row(T{}, F{});
    else if (dn)
        row(F{}, T{});
    else
        row(F{}, F{});
}

bool OffLeakageSolver::grid_at_rail(const LeakagePlanes& P, const LeakageInputs& in, double gain)
{
    const int W = net_.width;
    const double fl = in.va_floor_v;
    if (!std::isfinite(fl)) return false;
    // Bits, not values, on purpose: the shortcut holds for VL_a bit for bit (±0 differ).
    if (rail_row_.size() != std::size_t(W) ||
        std::memcmp(rail_row_.data(), &fl, sizeof fl) != 0)  // NOLINT(bugprone-suspicious-memory-comparison)
        rail_row_.assign(std::size_t(W), fl);
    if (off_row_.size() != std::size_t(W)) off_row_.assign(std::size_t(W), 0);
    for (int y = 0; y < net_.height; ++y) {
        // Va bit for bit VL_a, every buffer off, every node falling.
        if (std::memcmp((*P.va_v)[y], rail_row_.data(), sizeof(double) * std::size_t(W)) != 0) return false;
        if (std::memcmp((*P.on)[y], off_row_.data(), std::size_t(W)) != 0) return false;
        if (count_falling(W, (*in.slew_v_per_s)[y], gain) != W) return false;
    }
    return true;
}

void OffLeakageSolver::rail_substeps(const LeakagePlanes& P, const LeakageInputs& in, const std::vector<Sub>& subs,
                                     LeakageReport& rep)
{
    // The whole grid at the rail (grid_at_rail): the network carries no
    // current, so substep() finds d = 0 and W̄* = VL_a, then σ_i = g·a_i, every
    // node held at the rail with its buffer off, W̄ − W̄* = u = U = 0, ∫r = R =
    // Q = 0, every error contribution 0 and e(t1) = e(t0) + third.  Nothing of
    // that changes from one sub-step to the next, so the rest of the stretch
    // (subs: equal h, one gain) is done here in one pass with the same
    // arithmetic, sub-step by sub-step per node (the same values bit for bit,
    // tested): the on-time counters (forced-on buffers), the charge sums (the
    // same every sub-step: summed once, added once per sub-step), the on-time
    // bound, and Va left at VL_a.
    const int W = net_.width, H = net_.height;
    const int ns = int(subs.size());
    const double h = subs.front().h, g = subs.front().gain, fl = in.va_floor_v, hyst = in.hysteresis_v;
    const double r_max = 0.0, local_max = 0.0;
    const double kh = 2.0 * kappa_ * h;
    const double third =
        std::max(2.0 * kappa_ * r_max * ((std::expm1(kh) - kh) / (4.0 * kappa_ * kappa_) - 0.5 * h * h), 0.0);
    rail_steps_.resize(std::size_t(ns));
    const kernels::Thresholds th_u = kernels::make_thresholds(in.vth_uniform_v, hyst);
    double e = e_bound_v_;
    for (int k = 0; k < ns; ++k) {
        const double delta = e + (0.0 + 0.0) + third;
        const double win = subs[std::size_t(k)].win;
        rail_steps_[std::size_t(k)] = RailStep{delta, win, in.force_on ? win : 0.0};
        e = e + local_max + third;
    }
    const auto& steps = rail_steps_;
    const bool qbound = P.q_error_s && !in.force_on;
    if (qbound && (ambiguous_.rows != H || ambiguous_.cols != W))
        ambiguous_ = cv::Mat_<std::uint8_t>(H, W, std::uint8_t(0));
    const int ng = (H + kernels::kRowsPerBlock - 1) / kernels::kRowsPerBlock;
    part_.assign(std::size_t(ng), Part{});
    if (c_row_.size() != std::size_t(W)) c_row_.assign(std::size_t(W), net_.c_a_f);
    const int nb = (H + kBlockRows - 1) / kBlockRows;
    halo_.resize(std::size_t(nb) * 4 * std::size_t(W));
    auto scratch = [&](int b) { return &halo_[std::size_t(b) * 4 * std::size_t(W)]; };
    // Watched nodes: q before the pass, to replay their sub-steps.
    std::vector<double> q_watched(watched_.size());
    for (std::size_t k = 0; k < watched_.size(); ++k) q_watched[k] = (*P.q_s)(watched_[k].y, watched_[k].x);
    for_blocks([&](int b, int r0, int r1) {
        for (int y = r0; y < r1; ++y) {
            Part& pt = part_[std::size_t(y / kernels::kRowsPerBlock)];
            double* qp = (*P.q_s)[y];
            double* tp = P.tint_s ? (*P.tint_s)[y] : nullptr;
            const double* ap = (*in.slew_v_per_s)[y];
            const double* cp = net_.c_a_plane.empty() ? c_row_.data() : net_.c_a_plane[y];
            double* qe = qbound ? (*P.q_error_s)[y] : nullptr;
            std::uint8_t* amb = qbound ? ambiguous_[y] : nullptr;
            const double* vthp = in.vth_v ? (*in.vth_v)[y] : nullptr;
            // Counters (vectorisable loops; nothing to add unless the buffers
            // are forced on: q + 0 = q for q ≥ 0), then the charge sums in x
            // order.  The new Va, max(VL_a − σ_i·h, VL_a), is VL_a bit for bit:
            // Va is left as it is.
            if (in.force_on)
                for (const RailStep& st : steps) {
                    for (int x = 0; x < W; ++x) qp[x] += g * st.ton;
                    if (tp)
                        for (int x = 0; x < W; ++x) tp[x] += st.ton;
                }
            double photo = pt.photo, clipped = pt.clipped;
            for (int x = 0; x < W; ++x) {
                const double c = cp[x];
                photo += c * g * ap[x] * h;
                const double lin = fl - g * ap[x] * h;  // v0 = VL_a, σ_i = g·a_i
                if (lin < fl) clipped += c * (fl - lin);
            }
            pt.photo = photo;
            pt.clipped = clipped;
            if (!qbound) continue;
            // On-time bound: the model ramp is v0 = v1 = VL_a at slew g·a_i.
            double* sg = scratch(b);
            double* dl = sg + W;
            for (int x = 0; x < W; ++x) sg[x] = g * ap[x];
            // With a uniform threshold a node is "near" a switching point, or
            // "in band", for every node of the row or none: far from both (the
            // usual case, VL_a well below the threshold) a row without
            // ambiguous nodes has nothing to add, and after one pass none is
            // ambiguous.
            bool any_amb = std::memchr(amb, 1, std::size_t(W)) != nullptr;
            for (const RailStep& st : steps) {
                const OnTimeTerms k{g, st.win, th_u.fall_v, th_u.rise_v, 0.5 * hyst};
                bool far = false;
                if (!vthp) {
                    const double lo = fl - st.delta, hi = fl + st.delta;
                    const bool near =
                        (lo <= th_u.fall_v && th_u.fall_v <= hi) || (lo <= th_u.rise_v && th_u.rise_v <= hi);
                    const bool in_band = fl >= th_u.fall_v - st.delta && fl <= th_u.rise_v + st.delta;
                    far = !near && !in_band;
                    if (far && !any_amb) continue;
                }
                std::fill(dl, dl + W, st.delta);
                if (vthp)
                    ontime_bound_row<true>(W, vthp, rail_row_.data(), rail_row_.data(), sg, dl, qe, amb, k);
                else
                    ontime_bound_row<false>(W, vthp, rail_row_.data(), rail_row_.data(), sg, dl, qe, amb, k);
                any_amb = !far;
            }
        }
    });
    // Watched nodes: held at the rail, σ_i = g·a_i (as substep() records them).
    for (std::size_t k = 0; k < watched_.size(); ++k) {
        const cv::Point n = watched_[k];
        double q = q_watched[k];
        for (int j = 0; j < ns; ++j) {
            const Sub& s = subs[std::size_t(j)];
            q += g * steps[std::size_t(j)].ton;
            watched_steps_[k].push_back({s.stretch, s.t, h, g, s.win, fl, g * (*in.slew_v_per_s)(n.y, n.x),
                                         (*P.va_v)(n.y, n.x), q, (*P.on)(n.y, n.x) != 0});
        }
    }
    for (int k = 0; k < ns; ++k)
        for (const Part& pt : part_) {
            rep.photo_charge_c += pt.photo;
            rep.clipped_charge_c += pt.clipped;
        }
    e_bound_v_ = e;
}

SEHDR_WIDE void OffLeakageSolver::neighbour_sum_row(const double* up, const double* r, const double* dn,
                                                    double* o) const
{
    // r_i + left + right + up + down, in that order (a missing neighbour adds nothing).
    const int W = net_.width;
    auto row = [&](auto has_up, auto has_dn) {
        auto tail = [&](int x, double t) {
            if constexpr (decltype(has_up)::value) t += up[x];
            if constexpr (decltype(has_dn)::value) t += dn[x];
            return t;
        };
        if (W == 1) {
            o[0] = tail(0, r[0]);
            return;
        }
        o[0] = tail(0, r[0] + r[1]);
        for (int x = 1; x + 1 < W; ++x) o[x] = tail(x, (r[x] + r[x - 1]) + r[x + 1]);
        o[W - 1] = tail(W - 1, r[W - 1] + r[W - 2]);
    };
    // Written out, not through with_flag: the row loop must be inlined into
    // this function's AVX2 clone (with_flag's lambdas were not: default ISA).
    using T = std::true_type;
    using F = std::false_type;
    if (up && dn)
        row(T{}, T{});
    else if (up)
        row(T{}, F{});
    else if (dn)
        row(F{}, T{});
    else
        row(F{}, F{});
}

void OffLeakageSolver::substep(const LeakagePlanes& P, const LeakageInputs& in, const Sub& s, LeakageReport& rep)
{
    // The method of the header comment in three sweeps over memory, each row
    // computed from its 3-row stencil of the previous sweep's planes, rows in
    // parallel: 1.+2. predictor (with halo rows per block) and corrector with
    // the buffers, 3. residual integrals and sups, 4. error contributions and
    // the on-time bound.  The loop-invariant cases (threshold plane,
    // integration-time plane, forced-on buffers, on-time bound) are compiled
    // as separate loops (with_flag).
    const int W = net_.width, H = net_.height;
    const double h = s.h, g = s.gain, fl = in.va_floor_v, win = s.win, hyst = in.hysteresis_v;
    cv::Mat_<double>& va = *P.va_v;
    const cv::Mat_<double>& a = *in.slew_v_per_s;
    const double e0 = e_bound_v_;
    for (cv::Mat_<double>* m : {&v1_, &d_, &wstar_, &wbar_, &u_, &iu_, &q_, &sig_, &rsup_}) m->create(H, W);
    const int ng = (H + kernels::kRowsPerBlock - 1) / kernels::kRowsPerBlock;
    const int nb = (H + kBlockRows - 1) / kBlockRows;
    part_.assign(std::size_t(ng), Part{});
    auto& part = part_;
    // Per row block: W̄* of the rows above and below it and two scratch rows.
    halo_.resize(std::size_t(nb) * 4 * std::size_t(W));
    if (c_row_.size() != std::size_t(W)) c_row_.assign(std::size_t(W), net_.c_a_f);
    auto scratch = [&](int b) { return &halo_[std::size_t(b) * 4 * std::size_t(W)]; };

    // 1.+2. in one sweep per row block.  1. Predictor: own clipped ramp at the
    // inflow of the sub-step start, for the block's rows and, into the block's
    // own halo rows, for the row above and below it (recomputed, identical to
    // what the neighbouring block computes): the corrector's stencil then
    // never waits for another block.  The new Va goes to v1_ (the predictors
    // of other blocks still read the old one); sweep 4 copies it back.
    auto predict_row = [&](int y, double* ws, double* dtmp) {
        inflow_row(va, y, dtmp);
        const double* vp = va[y];
        const double* ap = a[y];
        predictor_row(W, vp, ap, dtmp, ws, g, h, fl);
    };
    // 2. Corrector: inflow on the averages, exact ramp per node.  wbar_ <- W̄ − W̄*.
    const kernels::Thresholds th_u = kernels::make_thresholds(in.vth_uniform_v, hyst);
    const double half_hyst = 0.5 * hyst, w_on = std::max(win, 0.0);
    fast_.resize(std::size_t(nb) * std::size_t(W));
    auto correct = [&](auto has_vth, auto has_tint, auto forced) {
        constexpr bool kVth = decltype(has_vth)::value, kTint = decltype(has_tint)::value;
        constexpr bool kForced = decltype(forced)::value;
        for_blocks([&](int b, int r0, int r1) {
            double* ws_up = scratch(b);
            double* ws_dn = ws_up + W;
            double* d = ws_dn + W;
            for (int y = r0; y < r1; ++y) predict_row(y, wstar_[y], d);
            if (r0 > 0) predict_row(r0 - 1, ws_up, d);
            if (r1 < H) predict_row(r1, ws_dn, d);
            for (int y = r0; y < r1; ++y) {
                Part& pt = part[std::size_t(y / kernels::kRowsPerBlock)];
                const double* wup = y == 0 ? nullptr : y == r0 ? ws_up : wstar_[y - 1];
                const double* wdn = y + 1 == H ? nullptr : y + 1 == r1 ? ws_dn : wstar_[y + 1];
                inflow_row(wup, wstar_[y], wdn, y, d);
                double* vp = v1_[y];
                std::uint8_t* onp = (*P.on)[y];
                double* qp = (*P.q_s)[y];
                double* tp = kTint ? (*P.tint_s)[y] : nullptr;
                const double* vthp = kVth ? (*in.vth_v)[y] : nullptr;
                const double* ap = a[y];
                const double* v0p = va[y];
                const double* ws = wstar_[y];
                double* sg = sig_[y];
                double* wd = wbar_[y];
                double* up = u_[y];
                double* iup = iu_[y];
                const double* cp = net_.c_a_plane.empty() ? c_row_.data() : net_.c_a_plane[y];
                std::uint8_t* fast = &fast_[std::size_t(b) * std::size_t(W)];
                // 2a. The common case in one vectorisable loop (common_ramp_row);
                // 2b. the charge sums (in x order, in locals: through pt they would
                // be stored and reloaded every node, the planes may alias) and every
                // other node: rail, rising ramps, buffer crossings.
                double* cl = d + W;
                common_ramp_row<kVth, kTint, kForced>(W, v0p, ws, ap, d, vthp, cp, onp, qp, tp, vp, sg, wd, up, iup, cl,
                                                      fast, CommonRamp{g, h, fl, win, w_on, th_u.fall_v, half_hyst});
                double photo = pt.photo, clipped = pt.clipped;
                for (int x = 0; x < W; ++x) {
                    const double c = cp[x];
                    photo += c * g * ap[x] * h;
                    clipped += cl[x];  // + 0 where nothing clipped
                    if (fast[x]) continue;
                    kernels::Thresholds th = th_u;
                    if constexpr (kVth) th = kernels::make_thresholds(vthp[x], hyst);
                    const double v0 = v0p[x];
                    const double sigma = g * ap[x] - d[x];
                    const double wsx = ws[x];
                    const kernels::SegmentStep r = step_ramp(onp[x] != 0, v0, sigma, h, win, th, fl);
                    const double ton = kForced ? win : r.on_time_s;
                    qp[x] += g * ton;
                    if constexpr (kTint) tp[x] += ton;
                    onp[x] = r.on_after ? 1 : 0;
                    vp[x] = r.v_after;
                    wd[x] = ramp_avg(v0, sigma, h, fl) - wsx;
                    up[x] = std::max(std::abs(v0 - wsx), std::abs(r.v_after - wsx));
                    iup[x] = ramp_abs_dev_integral(v0, sigma, h, fl, wsx);
                }
                pt.photo = photo;
                pt.clipped = clipped;
            }
        });
    };
    with_flag(in.vth_v != nullptr, [&](auto kv) {
        with_flag(P.tint_s != nullptr, [&](auto kt) { with_flag(in.force_on, [&](auto kf) { correct(kv, kt, kf); }); });
    });

    // Watched nodes: the ramp each one just followed (va still holds the start).
    for (std::size_t k = 0; k < watched_.size(); ++k) {
        const cv::Point n = watched_[k];
        watched_steps_[k].push_back({s.stretch, s.t, h, g, s.win, va(n.y, n.x), sig_(n.y, n.x), v1_(n.y, n.x),
                                     (*P.q_s)(n.y, n.x), (*P.on)(n.y, n.x) != 0});
    }

    // 3. ∫r_i = h·d_i (signed, closed form); sup R_i = inflow(u)_i + 2κ_i·u_i ≥ |r_i(t)|;
    //    integral Q_i = inflow(U)_i + 2κ_i·U_i ≥ ∫|r_i|.
    for_blocks([&](int, int r0, int r1) {
        for (int y = r0; y < r1; ++y) {
            Part& pt = part[std::size_t(y / kernels::kRowsPerBlock)];
            inflow_row(wbar_, y, d_[y]);
            double* rs = rsup_[y];
            double* qq = q_[y];
            inflow_row(u_, y, rs);
            inflow_row(iu_, y, qq);
            pt.r_max = residual_row(W, kappa_i_[y], u_[y], iu_[y], rs, qq, pt.r_max);
        }
    });
    double r_max = 0;
    for (const Part& pt : part) r_max = std::max(r_max, pt.r_max);
    // Propagation inside the sub-step, ∫((P_{h−s} − I) r(s))_i ds: with
    // |(A w)_i| ≤ 2κ_i·max_{N[i]}|w_j| and ‖(P_σ − I) r‖ ≤ (e^{2κσ} − 1)‖r‖,
    // at most 2κ_i·h·Σ_{j∈N[i]} Q_j (local) + 2κ·R_max·∫∫(e^{2κσ} − 1) (global, third order).
    const double kh = 2.0 * kappa_ * h;
    const double third =
        std::max(2.0 * kappa_ * r_max * ((std::expm1(kh) - kh) / (4.0 * kappa_ * kappa_) - 0.5 * h * h), 0.0);
    const double e_prov = e0 + h * r_max;  // ‖e(t)‖ within the sub-step

    // 4. Per-node error contributions (rail cases), the buffer on-time bound,
    // and the new per-node bound e_next_ = ê_i(end) + contribution + third.
    const bool qbound = P.q_error_s && !in.force_on;
    if (qbound && (ambiguous_.rows != H || ambiguous_.cols != W))
        ambiguous_ = cv::Mat_<std::uint8_t>(H, W, std::uint8_t(0));
    e_next_.create(H, W);
    const bool e_uniform = e_uniform_;
    const double kh1 = kappa_ * h, decay = std::exp(-kh1);
    const BoundTerms terms{h, fl, e_prov, third, kappa_, decay, std::max(0.0, -std::expm1(-kh1) - kh1 * decay) * e0,
                           e0};
    auto bound = [&](auto has_vth, auto has_qbound) {
        constexpr bool kVth = decltype(has_vth)::value, kQbound = decltype(has_qbound)::value;
        for_blocks([&](int b, int r0, int r1) {
            double* qns = scratch(b);
            for (int y = r0; y < r1; ++y) {
                Part& pt = part[std::size_t(y / kernels::kRowsPerBlock)];
                const double* qq = q_[y];
                neighbour_sum_row(y > 0 ? q_[y - 1] : nullptr, qq, y + 1 < H ? q_[y + 1] : nullptr, qns);
                const double* kp = kappa_i_[y];
                double* v0p = va[y];  // old Va; replaced by the new one after the row
                const double* v1p = v1_[y];
                const double* sg = sig_[y];
                const double* rs = rsup_[y];
                const double* d = d_[y];
                double* qe = kQbound ? (*P.q_error_s)[y] : nullptr;
                std::uint8_t* amb = kQbound ? ambiguous_[y] : nullptr;
                const double* vthp = kVth ? (*in.vth_v)[y] : nullptr;
                double* cb = qns + W;
                double* dl = cb + W;
                double* en = e_next_[y];
                if (e_uniform) {
                    bound_row<true>(W, kp, qns, qq, v0p, v1p, sg, rs, d, nullptr, nullptr, cb, dl, en, terms);
                } else {
                    double* inf = dl + W;
                    inflow_row(e_, y, inf);
                    bound_row<false>(W, kp, qns, qq, v0p, v1p, sg, rs, d, e_[y], inf, cb, dl, en, terms);
                }
                const double lm = row_max(W, cb, pt.local_max);
                pt.e_max = row_max(W, en, pt.e_max);
                if constexpr (kQbound)
                    ontime_bound_row<kVth>(W, vthp, v0p, v1p, sg, dl, qe, amb,
                                           OnTimeTerms{g, win, th_u.fall_v, th_u.rise_v, 0.5 * hyst});
                pt.local_max = lm;
                std::copy(v1p, v1p + W, v0p);
            }
        });
    };
    with_flag(in.vth_v != nullptr, [&](auto kv) { with_flag(qbound, [&](auto kq) { bound(kv, kq); }); });
    double local_max = 0, e_max = 0;
    for (const Part& pt : part) {
        rep.photo_charge_c += pt.photo;
        rep.clipped_charge_c += pt.clipped;
        local_max = std::max(local_max, pt.local_max);
        e_max = std::max(e_max, pt.e_max);
    }
    if (e_uniform && local_max == 0.0) {
        e_bound_v_ = (e0 + 0.0) + third;  // every node's (ê_i + 0) + third: still uniform
    } else {
        std::swap(e_, e_next_);
        e_uniform_ = false;
        e_bound_v_ = e_max;
    }
}

}  // namespace sehdr::rc
