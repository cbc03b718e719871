// The plane pass against closed forms and conservation laws, without SystemC.
#include "kernels/closed_form.hpp"
#include "kernels/interval_update.hpp"

#include <catch2/catch.hpp>
#include <tbb/global_control.h>

#include <cmath>
#include <random>

using namespace sehdr::kernels;

namespace {

// Log-uniform photocurrents over `decades` from 1e-14 A, seeded.
cv::Mat_<double> random_scene(int w, int h, double decades, unsigned seed)
{
    std::mt19937_64 rng(seed);
    cv::Mat_<double> I(h, w);
    for (auto& v : I) v = 1e-14 * std::pow(10.0, decades * double(rng() >> 11) * 0x1.0p-53);
    return I;
}

ArrayPlanes planes_for(const cv::Mat_<double>& I, const ElectricalParams& e)
{
    ArrayPlanes P;
    P.i_px_a = I;
    P.q_s.create(I.rows, I.cols);
    P.on.create(I.rows, I.cols);
    reset_planes(P, e.v_reset_v, e.v_mid_v, e.hysteresis_v);
    return P;
}

PassSpec spec_for(const ElectricalParams& e, double t_max)
{
    PassSpec s;
    s.window_end_s = t_max;
    s.va_floor_v = e.va_floor_v;
    s.hysteresis_v = e.hysteresis_v;
    s.v_mid_v = e.v_mid_v;
    s.k_a_uniform = 1.0 / (e.m * e.c_a_f);
    return s;
}

// Zero-width pulses at k*T_adj, driven by hand with the pass: the recurrence
// of docs/design.md §2, V̄_k from the pass's own mean.
std::vector<double> drive_zero_width(ArrayPlanes& P, const ElectricalParams& e, double t_adj, double t_max)
{
    std::vector<double> means;
    PassSpec s = spec_for(e, t_max);
    s.v_start_v = e.v_reset_v;
    double t0 = 0;
    for (int k = 1;; ++k) {
        const double t1 = std::min(k * t_adj, t_max);
        s.segments = {Segment{Segment::Kind::separate, t0, t1, 1.0, 0, 0, false}};
        const auto r = run_pass(P, s);
        if (t1 >= t_max) break;
        means.push_back(r.mean_va());
        s.v_start_v = r.mean_va();
        s.jump_at_start = true;
        t0 = t1;
    }
    return means;
}

}  // namespace

TEST_CASE("zero-width pulses: pass equals the closed form of docs/design.md §2 on a random scene", "[kernels]")
{
    ElectricalParams e;
    const auto I = random_scene(41, 29, 4.0, 7);
    auto P = planes_for(I, e);
    const auto means = drive_zero_width(P, e, 1.3e-3, 0.1);
    ClosedFormInput in;
    in.i_px_a = I;
    in.e = e;
    in.t_adj_s = 1.3e-3;
    in.t_max_s = 0.1;
    in.pulse_width_s = 0;
    const auto cf = closed_form_frame(in);
    REQUIRE(cf.pulse_means_v.size() == means.size());
    for (std::size_t k = 0; k < means.size(); ++k) CHECK(means[k] == Approx(cf.pulse_means_v[k]).margin(1e-12));
    double worst = 0;
    for (int y = 0; y < I.rows; ++y)
        for (int x = 0; x < I.cols; ++x) {
            const double vpx = std::max(e.v_reset_v - I(y, x) * P.q_s(y, x) / e.c_px_f, e.vpx_floor_v);
            worst = std::max(worst, std::fabs(vpx - cf.vpx_v(y, x)));
        }
    CHECK(worst <= 1e-9);
}

TEST_CASE("charge conservation: without clipping each pulse mean is the global ramp", "[kernels]")
{
    // 1 decade of light and a short frame: no Va reaches its floor.
    ElectricalParams e;
    e.va_floor_v = -10.0;
    const auto I = random_scene(32, 24, 1.0, 3);
    auto P = planes_for(I, e);
    const double t_adj = 0.5e-3, t_max = 0.02;
    const auto means = drive_zero_width(P, e, t_adj, t_max);
    double mean_a = 0;
    for (double v : I) mean_a += v / (e.m * e.c_a_f);
    mean_a /= double(I.total());
    for (std::size_t k = 0; k < means.size(); ++k)
        CHECK(means[k] == Approx(e.v_reset_v - mean_a * t_adj * double(k + 1)).epsilon(1e-13));
}

TEST_CASE("charge conservation with clipping: clipped charge is lost, the mean stays above the ramp", "[kernels]")
{
    ElectricalParams e;  // va_floor 0 V
    const auto I = random_scene(32, 24, 5.0, 5);
    auto P = planes_for(I, e);
    const double t_adj = 2e-3, t_max = 0.1;
    PassSpec s = spec_for(e, t_max);
    s.v_start_v = e.v_reset_v;
    s.segments = {Segment{Segment::Kind::separate, 0, t_adj, 1.0, 0, 0, false}};
    const auto r = run_pass(P, s);
    // Independent sum of the clipped node voltages.
    double sum = 0, sum_unclipped = 0;
    int clipped = 0;
    for (double i : I) {
        const double v = e.v_reset_v - i / (e.m * e.c_a_f) * t_adj;
        sum += std::max(v, e.va_floor_v);
        sum_unclipped += v;
        clipped += v < e.va_floor_v;
    }
    REQUIRE(clipped > 0);
    CHECK(r.mean_va() == Approx(sum / double(I.total())).epsilon(1e-14));
    CHECK(r.mean_va() > sum_unclipped / double(I.total()) + 1e-3);
}

TEST_CASE("weighted mean with unequal C_a", "[kernels]")
{
    ElectricalParams e;
    const auto I = random_scene(16, 12, 2.0, 9);
    auto P = planes_for(I, e);
    std::mt19937_64 rng(4);
    P.c_a_f.create(I.rows, I.cols);
    P.k_a.create(I.rows, I.cols);
    for (int i = 0; i < int(I.total()); ++i) {
        P.c_a_f(i / I.cols, i % I.cols) = e.c_a_f * (0.5 + double(rng() >> 11) * 0x1.0p-53);
        P.k_a(i / I.cols, i % I.cols) = 1.0 / (e.m * P.c_a_f(i / I.cols, i % I.cols));
    }
    PassSpec s = spec_for(e, 0.1);
    s.v_start_v = e.v_reset_v;
    s.segments = {Segment{Segment::Kind::separate, 0, 3e-3, 1.0, 0, 0, false}};
    const auto r = run_pass(P, s);
    double num = 0, den = 0, plain = 0;
    for (int i = 0; i < int(I.total()); ++i) {
        const int y = i / I.cols, x = i % I.cols;
        const double v = std::max(e.v_reset_v - I(y, x) / (e.m * P.c_a_f(y, x)) * 3e-3, e.va_floor_v);
        num += P.c_a_f(y, x) * v;
        den += P.c_a_f(y, x);
        plain += v;
    }
    CHECK(r.mean_va() == Approx(num / den).epsilon(1e-14));
    CHECK(std::fabs(r.mean_va() - plain / double(I.total())) > 1e-4);  // the weights matter
    // The common slew is charge-weighted too: sum(I/m) / sum(C_a).
    double qsum = 0;
    for (double i : I) qsum += i / e.m;
    CHECK(mean_slew_a(P, 0.0) == Approx(qsum / den).epsilon(1e-13));
}

TEST_CASE("tone curve: knees of the response at b = D_k / Delta_k", "[kernels]")
{
    // Identical pixels (a = b) of many slews; a zero-width-pulse frame gives
    // F(b) = sum_k min(b*Delta_k, D_k); its slope dF/db = sum of Delta_k over
    // intervals not yet saturated drops at each knee b_k = D_k/Delta_k.
    ElectricalParams e;
    // Row 0 sweeps 60 dB of light; the other rows, a uniform 1 pA background,
    // set the global mean (it crosses Vmid after about 15 ms).
    const int n = 4000;
    cv::Mat_<double> I(40, n, 1e-12);
    for (int i = 0; i < n; ++i) I(0, i) = 1e-13 * std::pow(10.0, 3.0 * i / (n - 1));
    auto P = planes_for(I, e);
    const double t_adj = 1e-3, t_max = 0.1;
    const auto means = drive_zero_width(P, e, t_adj, t_max);
    std::vector<double> delta, head{e.v_reset_v - e.v_mid_v};
    for (double m : means) head.push_back(m - e.v_mid_v);
    for (std::size_t k = 0; k < head.size(); ++k) delta.push_back(std::min(t_adj, t_max - k * t_adj));
    const double kb = 1.0 / e.c_px_f;
    double worst = 0;
    for (int i = 0; i < n; ++i) {
        const double b = I(0, i) * kb;
        worst = std::max(worst, std::fabs(b * P.q_s(0, i) - tone_curve_swing_v(b, 1.0, delta, head)));
    }
    CHECK(worst < 1e-12);
    // Knees: the discrete slope changes only where a knee lies between samples.
    int knees_seen = 0, knees_expected = 0;
    for (std::size_t k = 0; k < head.size(); ++k) {
        if (head[k] <= 0) continue;
        const double bk = head[k] / delta[k];
        if (bk > I(0, 1) * kb && bk < I(0, n - 2) * kb) ++knees_expected;
    }
    for (int i = 1; i + 1 < n; ++i) {
        const double b0 = I(0, i - 1) * kb, b1 = I(0, i) * kb, b2 = I(0, i + 1) * kb;
        const double s1 = (b1 * P.q_s(0, i) - b0 * P.q_s(0, i - 1)) / (b1 - b0);
        const double s2 = (b2 * P.q_s(0, i + 1) - b1 * P.q_s(0, i)) / (b2 - b1);
        if (std::fabs(s2 - s1) > 1e-6 * t_max) {  // a knee changes the slope by a whole Delta_k
            bool near_knee = false;
            for (std::size_t k = 0; k < head.size(); ++k)
                if (head[k] > 0) {
                    const double bk = head[k] / delta[k];
                    near_knee |= bk >= b0 && bk <= b2;
                }
            CHECK(near_knee);
            ++knees_seen;
        }
    }
    CHECK(knees_expected >= 3);
    CHECK(knees_seen >= knees_expected);
}

TEST_CASE("hysteresis: a buffer switched off needs Vth + h/2 to come back", "[kernels]")
{
    const auto th = make_thresholds(0.75, 0.1);
    CHECK(decide_after_jump(false, 0.79, th) == false);
    CHECK(decide_after_jump(false, 0.81, th) == true);
    CHECK(decide_after_jump(true, 0.71, th) == true);
    CHECK(decide_after_jump(true, 0.69, th) == false);
    // On-time runs until the input falls below Vth - h/2.
    const auto st = step_segment(true, 1.0, 10.0, 1.0, 1.0, th, 0.0);
    CHECK(st.on_time_s == Approx((1.0 - 0.70) / 10.0).epsilon(1e-15));
    CHECK_FALSE(st.on_after);
}

TEST_CASE("buffer delay: the counting window ends d before T_max", "[kernels]")
{
    ElectricalParams e;
    cv::Mat_<double> I(1, 2);
    I(0, 0) = 1e-15;  // never crosses in the frame
    I(0, 1) = 1e-11;  // crosses early
    auto P = planes_for(I, e);
    PassSpec s = spec_for(e, 0.1 - 1e-3);
    s.v_start_v = e.v_reset_v;
    s.segments = {Segment{Segment::Kind::separate, 0, 0.1, 1.0, 0, 0, false}};
    run_pass(P, s);
    CHECK(P.q_s(0, 0) == Approx(0.1 - 1e-3).epsilon(1e-15));
    CHECK(P.q_s(0, 1) == Approx((e.v_reset_v - e.v_mid_v) * e.c_a_f / 1e-11).epsilon(1e-14));
}

TEST_CASE("plane pass is bit-identical for 1 and 2 threads", "[kernels]")
{
    ElectricalParams e;
    const auto I = random_scene(333, 201, 5.0, 11);
    auto run = [&](int threads) {
        tbb::global_control gc(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
        auto P = planes_for(I, e);
        const auto means = drive_zero_width(P, e, 0.9e-3, 0.1);
        return std::make_pair(P.q_s.clone(), means);
    };
    const auto a = run(1), b = run(2);
    CHECK(cv::norm(a.first, b.first, cv::NORM_INF) == 0.0);
    REQUIRE(a.second.size() == b.second.size());
    for (std::size_t k = 0; k < a.second.size(); ++k) CHECK(a.second[k] == b.second[k]);
}

TEST_CASE("fast path and generic loop agree on the same passes", "[kernels]")
{
    // A threshold plane equal to the uniform threshold forces the generic loop
    // without changing the physics; every pass of a frame is compared.
    ElectricalParams e;
    const auto I = random_scene(64, 40, 5.0, 13);
    auto fast = planes_for(I, e);
    auto generic = planes_for(I, e);
    generic.vth_v = cv::Mat_<double>(I.rows, I.cols, e.v_mid_v);
    PassSpec s = spec_for(e, 0.1);
    double vf = e.v_reset_v;
    int dead_passes = 0;
    for (int k = 0; k < 60; ++k) {
        const double t0 = k * 1.6e-3, t1 = std::min((k + 1) * 1.6e-3, 0.1);
        const double a_mean = mean_slew_a(fast, s.k_a_uniform);
        auto segs = [&](double v) {
            std::vector<Segment> out;
            if (k > 0) out.push_back(Segment{Segment::Kind::common, t0, t0 + 5e-6, 1.0, v, a_mean, true});
            out.push_back(Segment{Segment::Kind::separate, k > 0 ? t0 + 5e-6 : 0.0, t1, 1.0, 0, 0, false});
            return out;
        };
        s.v_start_v = vf;
        s.segments = segs(vf);
        const auto rf = run_pass(fast, s);
        // Same start for both: the means may differ in the last bits (the
        // fast path sums in another fixed order), the per-pixel state may not.
        const auto rg = run_pass(generic, s);
        INFO("pass " << k);
        REQUIRE(rf.mean_va() == Approx(rg.mean_va()).epsilon(1e-14));
        CHECK(rf.pixels_on == rg.pixels_on);
        const double dq = cv::norm(fast.q_s, generic.q_s, cv::NORM_INF);
        CAPTURE(dq);
        CHECK(dq == 0.0);
        CHECK(cv::norm(fast.on, generic.on, cv::NORM_INF) == 0.0);
        dead_passes += rf.pixels_on == 0;
        vf = rf.mean_va();
        if (t1 >= 0.1) break;
    }
    CHECK(dead_passes > 5);  // the dead-frame shortcut was exercised too
}

TEST_CASE("closed form: the row loop for uniform thresholds equals the per-pixel loop bit for bit", "[kernels]")
{
    // A threshold plane equal to the uniform threshold forces the per-pixel
    // loop without changing the physics.  Dark pixels (zero current), bright
    // ones that reach the floor, intervals that start below the threshold
    // (every buffer off) and a threshold at the floor are all exercised.
    auto I = random_scene(37, 23, 6.0, 17);
    for (int i = 0; i < int(I.total()); i += 29) I(i / I.cols, i % I.cols) = 0.0;
    for (const double v_mid : {0.9, 0.0}) {
        for (const double t_adj : {0.0, 5.6e-3, 0.8e-3}) {
            ClosedFormInput in;
            in.i_px_a = I * 1e3;  // bright enough for the mean to fall below the threshold
            in.e.v_mid_v = v_mid;
            in.t_adj_s = t_adj;
            in.pulse_width_s = 5e-6;
            const auto row = closed_form_frame(in);
            in.vth_v = cv::Mat_<double>(I.rows, I.cols, v_mid);
            const auto pixel = closed_form_frame(in);
            INFO("v_mid " << v_mid << " t_adj " << t_adj);
            CHECK(cv::norm(row.tint_s, pixel.tint_s, cv::NORM_INF) == 0.0);
            CHECK(cv::norm(row.q_s, pixel.q_s, cv::NORM_INF) == 0.0);
            CHECK(cv::norm(row.va_v, pixel.va_v, cv::NORM_INF) == 0.0);
            CHECK(cv::norm(row.vpx_v, pixel.vpx_v, cv::NORM_INF) == 0.0);
            CHECK(row.pulse_means_v == pixel.pulse_means_v);
            // Not a vacuous comparison: a threshold at the floor never turns a
            // buffer off; global adaptation gives every pixel the same time;
            // local adaptation spreads the times.
            double lo = 0, hi = 0;
            cv::minMaxLoc(row.tint_s, &lo, &hi);
            if (v_mid == 0.0)
                CHECK(lo == in.t_max_s);
            else if (t_adj == 0.0)
                CHECK((hi == lo && hi < in.t_max_s));
            else
                CHECK(hi > 2 * lo);
        }
    }
}
