#include "kernels/interval_update.hpp"

#include "kernels/pixel_model.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cstddef>
#include <limits>
#include <memory>
#include <stdexcept>

namespace sehdr::kernels {

namespace {

int block_count(int rows) { return (rows + kRowsPerBlock - 1) / kRowsPerBlock; }

// Deterministic parallel sum: body(r0, r1) returns the block's partial; the
// partials are added in block order.
template <class T, class Body>
T blocked_reduce(int rows, Body body)
{
    const int nb = block_count(rows);
    std::vector<T> part(static_cast<std::size_t>(nb));
    tbb::parallel_for(
        tbb::blocked_range<int>(0, nb, 1),
        [&](const tbb::blocked_range<int>& r) {
            for (int b = r.begin(); b != r.end(); ++b)
                part[static_cast<std::size_t>(b)] = body(b * kRowsPerBlock, std::min(rows, (b + 1) * kRowsPerBlock));
        },
        tbb::simple_partitioner());
    T total{};
    for (const auto& p : part) total += p;
    return total;
}

struct Partial {
    double wsum = 0, w = 0, wsq = 0;
    std::int64_t on = 0;
    Partial& operator+=(const Partial& o)
    {
        wsum += o.wsum;
        w += o.w;
        wsq += o.wsq;
        on += o.on;
        return *this;
    }
};

// The loop, specialised on which optional planes exist so that the common
// case (uniform thresholds and capacitances, constant gain) streams as few
// bytes per pixel as possible.
template <bool kVth, bool kCa, bool kTint>
Partial pass_rows(ArrayPlanes& P, const PassSpec& S, int r0, int r1)
{
    Partial acc;
    const double half_h = 0.5 * S.hysteresis_v;
    const Thresholds th_uniform = make_thresholds(S.v_mid_v, S.hysteresis_v);
    const int W = P.width();
    const auto& segs = S.segments;
    const AdvanceContext ctx{S.window_end_s, S.va_floor_v, S.force_on};
    for (int y = r0; y < r1; ++y) {
        const double* ip = P.i_px_a[y];
        const double* kp = kCa ? P.k_a[y] : nullptr;
        const double* cp = kCa ? P.c_a_f[y] : nullptr;
        const double* vthp = kVth ? P.vth_v[y] : nullptr;
        double* qp = P.q_s[y];
        double* tp = kTint ? P.tint_s[y] : nullptr;
        double* vap = P.va_v.empty() ? nullptr : P.va_v[y];
        std::uint8_t* onp = P.on[y];
        double row_wsum = 0, row_w = 0, row_wsq = 0;
        std::int64_t row_on = 0;
        for (int x = 0; x < W; ++x) {
            const Thresholds th = kVth ? Thresholds{vthp[x] - half_h, vthp[x] + half_h} : th_uniform;
            const double a = ip[x] * (kCa ? kp[x] : S.k_a_uniform);
            NodeState n{S.load_va ? vap[x] : S.v_start_v, onp[x] != 0, qp[x], kTint ? tp[x] : 0.0};
            if (S.jump_at_start) n.on = decide_after_jump(n.on, n.v, th);
            const double* v1 = S.va_end ? &(*S.va_end)(y, x) : nullptr;
            for (const Segment& s : segs) advance(n, s, a, th, ctx, v1);
            const double v = n.v, q = n.q, tint = n.tint;
            const bool on = n.on;
            qp[x] = q;
            if (kTint) tp[x] = tint;
            if (S.store_va) vap[x] = v;
            onp[x] = on ? 1 : 0;
            const double w = kCa ? cp[x] : 1.0;
            row_wsum += w * v;
            row_wsq += w * v * v;
            row_w += w;
            row_on += on ? 1 : 0;
        }
        acc.wsum += row_wsum;
        acc.wsq += row_wsq;
        acc.w += row_w;
        acc.on += row_on;
    }
    return acc;
}

// The common case, specialised: ideal buffers (no hysteresis), uniform
// thresholds and capacitances, a common start voltage, and segments made of
// connected stretches followed by separate ones.  While connected every
// buffer sees the same voltage, so that prefix is evaluated once for each of
// the two possible prior buffer states; each pixel then only runs its own
// separate stretches, in a loop the compiler can vectorise.  The per-pixel
// arithmetic is the generic loop's (step_segment) when the connected prefix is
// at most one common segment; the mean is summed in another (fixed) order, so
// it may differ from the generic loop's in the last bits, never between runs.
struct UniformPrefix {
    double v_after = 0;
    double q_add[2] = {0, 0};
    bool on_after[2] = {false, true};
};

struct SepSeg {
    double gain, dt, win;
};

bool fast_path_applies(const ArrayPlanes& P, const PassSpec& S, UniformPrefix& pre, std::vector<SepSeg>& seps)
{
    if (!P.vth_v.empty() || !P.c_a_f.empty() || !P.k_a.empty() || !P.tint_s.empty() || S.hysteresis_v != 0 ||
        S.force_on || S.load_va)
        return false;
    const Thresholds th = make_thresholds(S.v_mid_v, 0.0);
    std::size_t i = 0;
    for (int prior = 0; prior < 2; ++prior) {
        double v = S.v_start_v, q = 0;
        bool on = prior != 0;
        if (S.jump_at_start) on = decide_after_jump(on, v, th);
        for (i = 0; i < S.segments.size() && S.segments[i].kind == Segment::Kind::common; ++i) {
            const Segment& sg = S.segments[i];
            const double dt = sg.t1_s - sg.t0_s;
            const double win = std::clamp(S.window_end_s - sg.t0_s, 0.0, dt);
            if (sg.jump) {
                v = sg.v0_common_v;
                on = decide_after_jump(on, v, th);
            }
            const SegmentStep st = step_segment(on, v, sg.slew_common_v_per_s, dt, win, th, S.va_floor_v);
            q += sg.gain * st.on_time_s;
            on = st.on_after;
            v = st.v_after;
        }
        pre.v_after = v;
        pre.q_add[prior] = q;
        pre.on_after[prior] = on;
    }
    seps.clear();
    for (; i < S.segments.size(); ++i) {
        const Segment& sg = S.segments[i];
        if (sg.kind != Segment::Kind::separate) return false;
        const double dt = sg.t1_s - sg.t0_s;
        seps.push_back({sg.gain, dt, std::clamp(S.window_end_s - sg.t0_s, 0.0, dt)});
    }
    return true;
}

// Sum and sum of squares of a row in a fixed order with four independent
// chains each (the same whatever the thread count, since rows never split
// across threads).  Inlined into each instruction-set clone of the pass, where
// the four chains become one vector register: same operations per chain, same
// bits.
struct RowSums {
    double sum, sumsq;
};
inline __attribute__((always_inline)) RowSums row_sums4(const double* v, int n)
{
    double s0 = 0, s1 = 0, s2 = 0, s3 = 0;
    double q0 = 0, q1 = 0, q2 = 0, q3 = 0;
    int x = 0;
    for (; x + 4 <= n; x += 4) {
        s0 += v[x];
        s1 += v[x + 1];
        s2 += v[x + 2];
        s3 += v[x + 3];
        q0 += v[x] * v[x];
        q1 += v[x + 1] * v[x + 1];
        q2 += v[x + 2] * v[x + 2];
        q3 += v[x + 3] * v[x + 3];
    }
    for (; x < n; ++x) {
        s0 += v[x];
        q0 += v[x] * v[x];
    }
    return {(s0 + s1) + (s2 + s3), (q0 + q1) + (q2 + q3)};
}

// Built for AVX-512, AVX2 and the x86-64 baseline; the loader picks one.  All
// use IEEE double arithmetic without contraction, so results do not depend
// on which one runs.
__attribute__((target_clones("avx512f", "avx2", "default"))) Partial pass_rows_fast(ArrayPlanes& P, const PassSpec& S,
                                                                                    const UniformPrefix& pre,
                                                                                    const std::vector<SepSeg>& seps,
                                                                                    int r0, int r1)
{
    Partial acc;
    // A threshold at or below the rail is never crossed: -inf makes every
    // crossing time +inf, as fall_crossing_s does.
    const double vth = S.v_mid_v > S.va_floor_v ? S.v_mid_v : -std::numeric_limits<double>::infinity();
    const double floor_v = S.va_floor_v, k = S.k_a_uniform;
    // Zero photocurrent: a slew of 1e-300 V/s gives a crossing time beyond any
    // frame, i.e. the same decisions as the +inf of the generic loop.
    constexpr double kTinySlew = 1e-300;
    const int W = P.width();
    const double on_a = pre.on_after[0] ? 1.0 : 0.0, on_b = pre.on_after[1] ? 1.0 : 0.0;
    const double qa = pre.q_add[0], qb = pre.q_add[1], v0 = pre.v_after;
    std::vector<double> vrow(static_cast<std::size_t>(W)), strow(static_cast<std::size_t>(W));
    double* vr = vrow.data();
    double* st = strow.data();
    // Every buffer off after the connected prefix (the mean has fallen below
    // Vth): in a separate stretch an input only falls, so no pixel integrates
    // again in this pass and the planes do not change; only the mean of Va is
    // needed.  A node ramps with absorbing floor, so several stretches act as
    // one of slew a_i * sum(g_j dt_j).
    const bool dead = !pre.on_after[0] && !pre.on_after[1] && !S.store_va && pre.q_add[0] == 0.0 && pre.q_add[1] == 0.0;
    double g_dt = 0;
    for (const SepSeg& sg : seps) g_dt += sg.gain * sg.dt;
    for (int y = r0; y < r1; ++y) {
        const double* ip = P.i_px_a[y];
        double* qp = P.q_s[y];
        std::uint8_t* onp = P.on[y];
        if (dead) {
            const double c = g_dt * k;
            for (int x = 0; x < W; ++x) vr[x] = std::max(v0 - c * ip[x], floor_v);
            std::fill(onp, onp + W, std::uint8_t(0));  // every buffer is off
            const RowSums rs = row_sums4(vr, W);
            acc.wsum += rs.sum;
            acc.wsq += rs.sumsq;
            acc.w += W;
            continue;
        }
        if (seps.size() == 1) {
            const double g = seps[0].gain, dt = seps[0].dt, win = std::max(seps[0].win, 0.0);
            // Three simple loops over one row (in L1), so that the middle one,
            // all doubles, vectorises; the buffer state goes through `st`.
            for (int x = 0; x < W; ++x) st[x] = onp[x] ? 1.0 : 0.0;
            for (int x = 0; x < W; ++x) {
                const bool prior = st[x] != 0.0;
                const double on0 = prior ? on_b : on_a;
                const double qadd = prior ? qb : qa;
                const double slew = g * (ip[x] * k);
                const double tc = std::max((v0 - vth) / std::max(slew, kTinySlew), 0.0);
                const double ton = on0 * std::min(tc, win);
                qp[x] = (qp[x] + qadd) + g * ton;
                st[x] = (on0 != 0.0 && !(tc < dt)) ? 1.0 : 0.0;
                vr[x] = std::max(v0 - slew * dt, floor_v);
            }
            for (int x = 0; x < W; ++x) onp[x] = st[x] != 0.0 ? 1 : 0;
        } else {
            for (int x = 0; x < W; ++x) {
                const int prior = onp[x] != 0;
                bool on = pre.on_after[prior];
                double v = v0;
                double q = qp[x] + pre.q_add[prior];
                const double a = ip[x] * k;
                for (const SepSeg& sg : seps) {
                    const double slew = sg.gain * a;
                    const double tc = std::max((v - vth) / std::max(slew, kTinySlew), 0.0);
                    const double ton = on ? std::min(tc, std::max(sg.win, 0.0)) : 0.0;
                    q += sg.gain * ton;
                    on = on && !(tc < sg.dt);
                    v = std::max(v - slew * sg.dt, floor_v);
                }
                qp[x] = q;
                onp[x] = on;
                vr[x] = v;
            }
        }
        if (S.store_va) std::copy(vr, vr + W, P.va_v[y]);
        std::int64_t row_on = 0;
        for (int x = 0; x < W; ++x) row_on += onp[x];
        const RowSums rs = row_sums4(vr, W);
        acc.wsum += rs.sum;
        acc.wsq += rs.sumsq;
        acc.w += W;
        acc.on += row_on;
    }
    return acc;
}

template <bool kVth, bool kCa, bool kTint>
PassResult run_typed(ArrayPlanes& P, const PassSpec& S)
{
    const Partial p =
        blocked_reduce<Partial>(P.height(), [&](int r0, int r1) { return pass_rows<kVth, kCa, kTint>(P, S, r0, r1); });
    return {p.wsum, p.w, p.wsq, p.on};
}

}  // namespace

double ArrayPlanes::bytes_per_pixel() const
{
    auto b = [](const cv::Mat& m) { return m.empty() ? 0.0 : double(m.elemSize()); };
    return b(i_px_a) + b(k_a) + b(c_a_f) + b(vth_v) + b(q_s) + b(tint_s) + b(va_v) + b(on);
}

PassResult run_pass(ArrayPlanes& P, const PassSpec& S)
{
    if ((S.load_va || S.store_va) && P.va_v.empty())
        throw std::logic_error("run_pass: Va plane requested but not allocated");
    if (S.va_end && (S.va_end->rows != P.height() || S.va_end->cols != P.width()))
        throw std::logic_error("run_pass: transient end plane size differs from the array");
    {
        UniformPrefix pre;
        std::vector<SepSeg> seps;
        if (fast_path_applies(P, S, pre, seps)) {
            const Partial p = blocked_reduce<Partial>(
                P.height(), [&](int r0, int r1) { return pass_rows_fast(P, S, pre, seps, r0, r1); });
            return {p.wsum, p.w, p.wsq, p.on};
        }
    }
    const bool vth = !P.vth_v.empty(), ca = !P.c_a_f.empty(), tint = !P.tint_s.empty();
    if (ca && P.k_a.empty()) throw std::logic_error("run_pass: per-pixel C_a needs k_a too");
    const int sel = (vth ? 4 : 0) | (ca ? 2 : 0) | (tint ? 1 : 0);
    switch (sel) {
    case 0: return run_typed<false, false, false>(P, S);
    case 1: return run_typed<false, false, true>(P, S);
    case 2: return run_typed<false, true, false>(P, S);
    case 3: return run_typed<false, true, true>(P, S);
    case 4: return run_typed<true, false, false>(P, S);
    case 5: return run_typed<true, false, true>(P, S);
    case 6: return run_typed<true, true, false>(P, S);
    default: return run_typed<true, true, true>(P, S);
    }
}

void reset_planes(ArrayPlanes& P, double v_reset_v, double v_mid_v, double hysteresis_v)
{
    const int H = P.height(), W = P.width();
    if (P.q_s.rows != H || P.q_s.cols != W) P.q_s.create(H, W);
    if (P.on.rows != H || P.on.cols != W) P.on.create(H, W);
    P.q_s.setTo(0.0);
    if (!P.tint_s.empty()) P.tint_s.setTo(0.0);
    if (!P.va_v.empty()) P.va_v.setTo(v_reset_v);
    for (int y = 0; y < H; ++y) {
        std::uint8_t* onp = P.on[y];
        const double* vthp = P.vth_v.empty() ? nullptr : P.vth_v[y];
        for (int x = 0; x < W; ++x) {
            const auto th = make_thresholds(vthp ? vthp[x] : v_mid_v, hysteresis_v);
            // Before reset the state is unknown; Vrst decides it as a rising input would.
            onp[x] = decide_after_jump(false, v_reset_v, th) ? 1 : 0;
        }
    }
}

double mean_slew_a(const ArrayPlanes& P, double k_a_uniform)
{
    const bool ca = !P.c_a_f.empty();
    struct S2 {
        double num = 0, den = 0;
        S2& operator+=(const S2& o)
        {
            num += o.num;
            den += o.den;
            return *this;
        }
    };
    const S2 s = blocked_reduce<S2>(P.height(), [&](int r0, int r1) {
        S2 acc;
        for (int y = r0; y < r1; ++y) {
            const double* ip = P.i_px_a[y];
            const double* kp = ca ? P.k_a[y] : nullptr;
            const double* cp = ca ? P.c_a_f[y] : nullptr;
            for (int x = 0; x < P.width(); ++x) {
                // C_a,i * a_i = C_a,i * I_i * k_i = I_i / m_i: summed charge rate.
                const double w = ca ? cp[x] : 1.0;
                acc.num += w * ip[x] * (ca ? kp[x] : k_a_uniform);
                acc.den += w;
            }
        }
        return acc;
    });
    return s.num / s.den;
}

void compute_vpx(const ArrayPlanes& P, double v_reset_v, double c_px_f, double vpx_floor_v, double delay_q_s,
                 cv::Mat_<double>& vpx_v)
{
    compute_vpx(P.i_px_a, P.q_s, v_reset_v, c_px_f, vpx_floor_v, delay_q_s, vpx_v);
}

void compute_vpx(const cv::Mat_<double>& I, const cv::Mat_<double>& Q, double v_reset_v, double c_px_f,
                 double vpx_floor_v, double delay_q_s, cv::Mat_<double>& vpx_v)
{
    if (I.size() != Q.size()) throw std::logic_error("compute_vpx: current and on-time planes differ in size");
    vpx_v.create(I.rows, I.cols);
    const double inv_c = 1.0 / c_px_f;
    tbb::parallel_for(tbb::blocked_range<int>(0, I.rows, kRowsPerBlock), [&](const tbb::blocked_range<int>& r) {
        for (int y = r.begin(); y != r.end(); ++y) {
            const double* ip = I[y];
            const double* qp = Q[y];
            double* out = vpx_v[y];
            for (int x = 0; x < I.cols; ++x)
                out[x] = std::max(v_reset_v - ip[x] * (qp[x] + delay_q_s) * inv_c, vpx_floor_v);
        }
    });
}

}  // namespace sehdr::kernels
