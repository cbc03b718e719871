// One pulse of the uniform RC network: against explicit Euler on the node
// equations (with photocurrents), conservation, the long-pulse limit and the
// cheap path, rails, and the slew cache; and the error of estimating a buffer's on-time
// inside a pulse from the Va values at its edges.
#include "rc/rc_redistributor.hpp"
#include "rc_test_support.hpp"

#include <catch2/catch.hpp>

#include <cmath>

using namespace sehdr::rc;
using namespace sehdr::rc::testing;

namespace {
const double kR = 10e3, kC = 20e-15, kRC = kR * kC;
double g_uniform(int, int, int, int) { return 1.0 / kR; }

// Integration time (s) of the large photodiode during one pulse, estimated from the Va values
// at the two pulse edges: both above the threshold -> t_pw; both below -> 0; one crossing ->
// the crossing time of a straight Va segment. The true on-time also lies in [0, t_pw], so the
// error is at most t_pw per pulse (b_i·t_pw on Vpx): the design bound of
// docs/models/switch_network_rc.md, which the last test shows is reached in practice.
double pulse_integration_time_s(double va_start_v, double va_end_v, double vth_v, double pulse_width_s)
{
    const bool on0 = va_start_v > vth_v, on1 = va_end_v > vth_v;
    if (on0 && on1) return pulse_width_s;
    if (!on0 && !on1) return 0.0;
    const double f = (va_start_v - vth_v) / (va_start_v - va_end_v);  // in (0, 1]
    return on0 ? f * pulse_width_s : (1.0 - f) * pulse_width_s;
}
}  // namespace

TEST_CASE("DCT pulse equals explicit Euler (Richardson-extrapolated) with photocurrents on even and odd grids")
{
    for (auto [w, h] : {std::pair{6, 4}, std::pair{5, 7}}) {
        const cv::Mat_<double> v0 = test_field(w, h, 0.2, 1.5, 1);
        const cv::Mat_<double> slew = test_field(w, h, 0.0, 2e8, 2);  // V/s: ~1 V per 25 RC
        const cv::Mat_<double> c(h, w, kC);
        const double gain = 0.8, t = 3.0 * kRC;
        RcRedistributor red(w, h, kR, kC);
        cv::Mat_<double> v = v0.clone();
        red.apply(v, slew, gain, t);
        REQUIRE_FALSE(red.last_pulse_took_cheap_path());
        // Euler is first order: the error halves with dt, and the
        // Richardson combination 2·E(dt/2) − E(dt) is second order.
        const double dt = kRC / 100.0;  // ≤ RC/10 as required, fine enough to extrapolate
        const cv::Mat_<double> e1 = euler(v0, c, g_uniform, slew, gain, t, dt);
        const cv::Mat_<double> e2 = euler(v0, c, g_uniform, slew, gain, t, dt / 2);
        const cv::Mat_<double> rich = 2.0 * e2 - e1;
        INFO(w << "x" << h);
        const double err1 = max_abs_diff(e1, v), err2 = max_abs_diff(e2, v);
        CHECK(err1 / err2 == Approx(2.0).epsilon(0.02));
        CHECK(max_abs_diff(rich, v) < 0.01 * err1);  // second order: ~dt/RC below Euler
        CHECK(max_abs_diff(rich, v) < 1e-6);
    }
}

TEST_CASE("the mean is conserved to 1e-12 relative without photocurrent and ramps at the mean slew with it")
{
    for (auto [w, h] : {std::pair{64, 48}, std::pair{33, 17}}) {
        RcRedistributor red(w, h, kR, kC);
        cv::Mat_<double> v = test_field(w, h, 0.3, 1.5, 3);
        const double m0 = cv::mean(v)[0];
        red.apply(v, cv::Mat_<double>(), 0.0, 50.0 * kRC);
        CHECK(std::abs(cv::mean(v)[0] - m0) < 1e-12 * m0);

        const cv::Mat_<double> slew = test_field(w, h, 1e6, 5e6, 4);
        const double t = 40.0 * kRC, g = 1.3;
        cv::Mat_<double> u = test_field(w, h, 0.3, 1.5, 5);
        const double mu0 = cv::mean(u)[0];
        red.apply(u, slew, g, t);
        CHECK(std::abs(cv::mean(u)[0] - (mu0 - g * cv::mean(slew)[0] * t)) < 1e-12 * mu0);
    }
}

TEST_CASE("a very long pulse equals the ideal model (common mean and mean ramp) and takes the cheap path")
{
    const int w = 40, h = 30;
    RcRedistributor red(w, h, kR, kC);
    const double t = 60.0 * red.tau_slow_s();
    cv::Mat_<double> v = test_field(w, h, 0.2, 1.5, 6);
    const double m0 = cv::mean(v)[0];
    red.apply(v, cv::Mat_<double>(), 0.0, t);
    CHECK(red.last_pulse_took_cheap_path());
    double mn, mx;
    cv::minMaxLoc(v, &mn, &mx);
    CHECK(mx - mn == 0.0);
    CHECK(std::abs(mn - m0) < 1e-14);

    // Uniform photocurrent: the ideal single node ramping at a.
    cv::Mat_<double> u = test_field(w, h, 0.2, 1.5, 7);
    const double mu = cv::mean(u)[0];
    const cv::Mat_<double> slew(h, w, 3e3);
    red.apply(u, slew, 1.0, t);
    CHECK(red.last_pulse_took_cheap_path());
    CHECK(max_abs_diff(u, cv::Mat_<double>(h, w, mu - 3e3 * t)) < 1e-12);

    // Just short of the threshold the exact path runs and agrees.
    cv::Mat_<double> s = test_field(w, h, 0.2, 1.5, 6);
    red.apply(s, cv::Mat_<double>(), 0.0, 20.0 * red.tau_slow_s());
    CHECK_FALSE(red.last_pulse_took_cheap_path());
    CHECK(max_abs_diff(s, cv::Mat_<double>(h, w, m0)) < 1e-8);
}

TEST_CASE("long pulse with non-uniform photocurrent: every node's excess current flows out through its switches")
{
    // Quasi-static limit: dV/dt is the same (−ā) at every node, so
    // L·V/R = −C·(a − ā): what finite switches cannot equalise.
    const int w = 12, h = 9;
    RcRedistributor red(w, h, kR, kC);
    const cv::Mat_<double> slew = test_field(w, h, 0.0, 1e4, 8);
    cv::Mat_<double> v = test_field(w, h, 0.5, 1.5, 9);
    red.apply(v, slew, 1.0, 80.0 * red.tau_slow_s());
    CHECK(red.last_pulse_took_cheap_path());
    const cv::Mat_<double> i = laplacian_current(v, g_uniform);  // A
    const double abar = cv::mean(slew)[0];
    cv::Mat_<double> expect = -kC * (slew - abar);
    CHECK(max_abs_diff(i, expect) < 1e-9 * kC * 1e4);
}

TEST_CASE("clipping at the floor after the pulse brackets the true rail behaviour within the reported bound")
{
    // True circuit (Euler with the rail: a node at the floor stops
    // discharging) must lie in [clipped linear, clipped linear + bound].
    const int w = 6, h = 4;
    const cv::Mat_<double> c(h, w, kC);
    cv::Mat_<double> v0 = test_field(w, h, 0.0, 0.3, 10);
    cv::Mat_<double> slew = test_field(w, h, 0.0, 1e9, 11);
    const double t = 2.0 * kRC, floor = 0.0;
    RcRedistributor red(w, h, kR, kC);
    red.set_va_floor(floor);
    cv::Mat_<double> v = v0.clone();
    red.apply(v, slew, 1.0, t);
    const double bound = red.last_clip_bound_v();
    REQUIRE(bound > 0.0);
    const cv::Mat_<double> truth = euler(v0, c, g_uniform, slew, 1.0, t, kRC / 4000.0, floor);
    double mn, mx;
    cv::minMaxLoc(truth - v, &mn, &mx);
    CHECK(mn > -1e-4 * bound);  // Euler's own error, first order in dt
    CHECK(mx <= bound);
    CHECK(mx > 0.0);  // the rail really mattered here

    // Far above the floor no node can reach it: bound 0, nothing changed.
    cv::Mat_<double> high = v0 + 1.0, lin = high.clone();
    red.apply(high, slew, 1.0, t);
    RcRedistributor plain(w, h, kR, kC);
    plain.apply(lin, slew, 1.0, t);
    CHECK(red.last_clip_bound_v() == 0.0);
    CHECK(max_abs_diff(high, lin) == 0.0);
}

TEST_CASE("a slew plane changed in place is detected by its content hash and not served from the cache")
{
    const int w = 8, h = 6;
    RcRedistributor a(w, h, kR, kC);
    cv::Mat_<double> slew = test_field(w, h, 0.0, 1e8, 12);
    cv::Mat_<double> v = test_field(w, h, 0.5, 1.5, 13);
    a.apply(v, slew, 1.0, kRC);
    slew(3, 4) += 5e7;  // same buffer, new content
    cv::Mat_<double> v1 = test_field(w, h, 0.5, 1.5, 13);
    a.apply(v1, slew, 1.0, kRC);
    RcRedistributor fresh(w, h, kR, kC);
    cv::Mat_<double> v2 = test_field(w, h, 0.5, 1.5, 13);
    fresh.apply(v2, slew, 1.0, kRC);
    CHECK(max_abs_diff(v1, v2) == 0.0);
}

TEST_CASE("buffer decision inside a pulse: integration time within 0 to t_pw and exact for a straight Va segment")
{
    const double tpw = 1e-6, vth = 0.75;
    CHECK(pulse_integration_time_s(1.0, 0.9, vth, tpw) == tpw);
    CHECK(pulse_integration_time_s(0.5, 0.6, vth, tpw) == 0.0);
    // Straight segment 1.0 -> 0.5 crosses 0.75 at the middle.
    CHECK(pulse_integration_time_s(1.0, 0.5, vth, tpw) == Approx(0.5 * tpw));
    CHECK(pulse_integration_time_s(0.5, 1.0, vth, tpw) == Approx(0.5 * tpw));
    // Against the true RC trajectory of a node (resolved in 2000 sub-pulses):
    // the error respects the bound t_pw (b·t_pw on Vpx, docs/design.md §2).
    // A node relaxing much faster than the pulse crosses early, and the
    // straight-line estimate puts the crossing late: the bound is not loose.
    const int w = 8, h = 8;
    RcRedistributor red(w, h, kR, kC);
    cv::Mat_<double> v(h, w, 0.5);
    v(0, 0) = 1.5;  // one bright corner node draining into the array
    const double t = 5.0 * kRC;
    const int steps = 2000;
    double t_int = 0.0;
    cv::Mat_<double> cur = v.clone();
    for (int s = 0; s < steps; ++s) {
        red.apply(cur, cv::Mat_<double>(), 0.0, t / steps);
        if (cur(0, 0) > vth) t_int += t / steps;
    }
    cv::Mat_<double> end = v.clone();
    red.apply(end, cv::Mat_<double>(), 0.0, t);
    const double est = pulse_integration_time_s(v(0, 0), end(0, 0), vth, t);
    CHECK(std::abs(est - t_int) <= t);
    CHECK(std::abs(est - t_int) > 0.25 * t);
}
