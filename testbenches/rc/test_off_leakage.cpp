// Switch off-leakage between pulses (rc/off_leakage.hpp): the R_off = inf
// limit bit for bit, the R_off -> inf limit, an independent fine-step
// integration (explicit Euler, buffers by interpolation inside each tiny
// step) on small odd and even grids with rail clipping, hysteresis, rising
// nodes and mismatch, and charge conservation.
#include "rc/off_leakage.hpp"

#include <catch2/catch.hpp>
#include <tbb/global_control.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>

using namespace sehdr::rc;
namespace k = sehdr::kernels;

namespace {

constexpr double kC = 20e-15;

struct Scene {
    int w, h;
    cv::Mat_<double> va, slew, vth;
    cv::Mat_<std::uint8_t> on;
    cv::Mat_<double> q, tint, qerr;
};

// A checkerboard-ish HDR pattern: dim (0.05 V/s), mid and bright (clips within
// a stretch) nodes, starting around the threshold so that buffers cross.
Scene make_scene(int w, int h, std::uint64_t seed, double v_start = 0.9)
{
    Scene s{w, h, {}, {}, {}, {}, {}, {}, {}};
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    s.va.create(h, w);
    s.slew.create(h, w);
    s.vth.create(h, w);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const int cls = (x / 2 + y) % 3;
            s.slew(y, x) = cls == 0 ? 0.05 * (1 + u(rng)) : cls == 1 ? 20.0 * (1 + u(rng)) : 400.0 * (1 + u(rng));
            s.va(y, x) = v_start + 0.05 * (u(rng) - 0.5);
            s.vth(y, x) = 0.75 + 0.01 * (u(rng) - 0.5);
        }
    s.on = cv::Mat_<std::uint8_t>(h, w, std::uint8_t(1));
    s.q = cv::Mat_<double>(h, w, 0.0);
    s.tint = cv::Mat_<double>(h, w, 0.0);
    s.qerr = cv::Mat_<double>(h, w, 0.0);
    return s;
}

LeakagePlanes planes_of(Scene& s) { return {&s.va, &s.on, &s.q, &s.tint, &s.qerr}; }

// Independent reference: explicit Euler on C dV/dt = Σ G (Vj − Vi) − C g a
// with the rail (a node at the floor stops discharging but keeps its inflow),
// dt far below the network time constant; each buffer follows the straight
// line of each tiny step (hysteresis both ways).
struct Reference {
    cv::Mat_<double> va, q;
    cv::Mat_<std::uint8_t> on;
};

Reference fine_reference(const Scene& s0, const cv::Mat_<double>& c, const std::function<double(int, int, int, int)>& g,
                         const std::vector<LeakageStretch>& st, double hyst, double floor_v, double dt_target)
{
    Reference r{s0.va.clone(), cv::Mat_<double>(s0.h, s0.w, 0.0), s0.on.clone()};
    const int W = s0.w, H = s0.h;
    for (const auto& seg : st) {
        const int n = std::max(1, int(std::ceil(seg.duration_s / dt_target)));
        const double dt = seg.duration_s / n;
        for (int k = 0; k < n; ++k) {
            const double t0 = k * dt;
            const double win = std::clamp(seg.window_s - t0, 0.0, dt);
            cv::Mat_<double> nv = r.va.clone();
            for (int y = 0; y < H; ++y)
                for (int x = 0; x < W; ++x) {
                    double in = 0;
                    const int nb[4][2] = {{x - 1, y}, {x + 1, y}, {x, y - 1}, {x, y + 1}};
                    for (const auto& p : nb) {
                        if (p[0] < 0 || p[0] >= W || p[1] < 0 || p[1] >= H) continue;
                        in += g(x, y, p[0], p[1]) * (r.va(p[1], p[0]) - r.va(y, x));
                    }
                    const double v0 = r.va(y, x);
                    const double v1 = std::max(v0 + dt * (in / c(y, x) - seg.gain * s0.slew(y, x)), floor_v);
                    nv(y, x) = v1;
                    const k::Thresholds th = k::make_thresholds(s0.vth(y, x), hyst);
                    bool on = r.on(y, x) != 0;
                    double ton = 0;
                    if (on) {
                        if (v1 < th.fall_v) {
                            const double f = (v0 - th.fall_v) / (v0 - v1);
                            ton = std::min(std::clamp(f, 0.0, 1.0) * dt, win);
                            on = false;
                        } else {
                            ton = win;
                        }
                    } else if (v1 > th.rise_v) {
                        const double f = (th.rise_v - v0) / (v1 - v0);
                        ton = std::max(win - std::clamp(f, 0.0, 1.0) * dt, 0.0);
                        on = true;
                    }
                    r.q(y, x) += seg.gain * ton;
                    r.on(y, x) = on ? 1 : 0;
                }
            r.va = nv;
        }
    }
    return r;
}

double max_abs_diff(const cv::Mat_<double>& a, const cv::Mat_<double>& b)
{
    double m = 0;
    cv::minMaxLoc(cv::abs(a - b), nullptr, &m);
    return m;
}

double weighted_sum(const cv::Mat_<double>& v, const cv::Mat_<double>& c) { return cv::sum(v.mul(c))[0]; }

const std::vector<LeakageStretch> kStretches = {
    {5.6e-3, 1.0, 1.0}, {2.0e-3, 0.7, 1.0}, {3.6e-3, 1.3, 2.5e-3}};  // gain step, window ends inside the last

}  // namespace

TEST_CASE("R_off = inf is the ideal clipped ramp of step_segment, bit for bit")
{
    Scene s = make_scene(7, 5, 1);
    Scene ref = make_scene(7, 5, 1);
    OffLeakageSolver sol({7, 5, std::numeric_limits<double>::infinity(), kC, {}, {}});
    REQUIRE_FALSE(sol.coupled());
    LeakageInputs in{&s.slew, &s.vth, 0.75, 0.02, 0.0, false};
    const LeakageReport rep = sol.advance(planes_of(s), in, kStretches);
    CHECK(rep.substeps == 3);
    CHECK(rep.va_bound_v == 0.0);
    for (int y = 0; y < 5; ++y)
        for (int x = 0; x < 7; ++x) {
            bool on = true;
            double v = ref.va(y, x), q = 0;
            for (const auto& st : kStretches) {
                const auto th = k::make_thresholds(ref.vth(y, x), 0.02);
                const auto r = k::step_segment(on, v, st.gain * ref.slew(y, x), st.duration_s,
                                               std::clamp(st.window_s, 0.0, st.duration_s), th, 0.0);
                q += st.gain * r.on_time_s;
                on = r.on_after;
                v = r.v_after;
            }
            CHECK(s.va(y, x) == v);
            CHECK(s.q(y, x) == q);
            CHECK((s.on(y, x) != 0) == on);
        }
}

TEST_CASE("R_off -> inf converges to the ideal ramp")
{
    Scene s = make_scene(6, 4, 2);
    Scene ideal = make_scene(6, 4, 2);
    OffLeakageSolver sol({6, 4, 1e30, kC, {}, {}});
    OffLeakageSolver open({6, 4, std::numeric_limits<double>::infinity(), kC, {}, {}});
    LeakageInputs in{&s.slew, &s.vth, 0.75, 0.0, 0.0, false};
    LeakageInputs in_i{&ideal.slew, &ideal.vth, 0.75, 0.0, 0.0, false};
    const auto rep = sol.advance(planes_of(s), in, kStretches);
    open.advance(planes_of(ideal), in_i, kStretches);
    CHECK(rep.substeps == 3);  // one sub-step per stretch: 1/κ is 1.25e15 s
    CHECK(max_abs_diff(s.va, ideal.va) < 1e-12);
    CHECK(max_abs_diff(s.q, ideal.q) < 1e-15);
    CHECK(rep.va_bound_v < 1e-12);
}

TEST_CASE("Finite R_off agrees with a fine-step integration within the reported bounds (odd and even grids)")
{
    for (auto [w, h, r_off] : {std::tuple{5, 7, 1e12}, std::tuple{6, 4, 1e13}, std::tuple{9, 9, 2e11}}) {
        CAPTURE(w, h, r_off);
        for (double hyst : {0.0, 0.03}) {
            CAPTURE(hyst);
            Scene s = make_scene(w, h, 3);
            const Scene s0 = make_scene(w, h, 3);
            Scene ideal = make_scene(w, h, 3);
            OffLeakageSolver sol({w, h, r_off, kC, {}, {}});
            LeakageInputs in{&s.slew, &s.vth, 0.75, hyst, 0.0, false};
            const auto rep = sol.advance(planes_of(s), in, kStretches);
            const cv::Mat_<double> c(h, w, kC);
            const auto ref = fine_reference(
                s0, c, [g_off = 1.0 / r_off](int, int, int, int) { return g_off; }, kStretches, hyst, 0.0, 2e-7);
            // Euler's own error at dt = 0.2 µs: well below 1 µV here.
            const double dva = max_abs_diff(s.va, ref.va);
            CHECK(dva <= rep.va_bound_v + 1e-6);
            for (int y = 0; y < h; ++y)
                for (int x = 0; x < w; ++x) {
                    CAPTURE(x, y, s.q(y, x), ref.q(y, x), s.qerr(y, x));
                    CHECK(std::abs(s.q(y, x) - ref.q(y, x)) <= s.qerr(y, x) + 2e-6);
                    CHECK(std::abs(s.va(y, x) - ref.va(y, x)) <= sol.va_bound_at(x, y) + 1e-6);  // per node
                }
            // The leakage is not negligible here, so the test can fail: the
            // ideal (open-switch) answer lies far outside the bound.
            OffLeakageSolver open({w, h, std::numeric_limits<double>::infinity(), kC, {}, {}});
            LeakageInputs in_i{&ideal.slew, &ideal.vth, 0.75, hyst, 0.0, false};
            open.advance(planes_of(ideal), in_i, kStretches);
            CHECK(max_abs_diff(ideal.va, ref.va) > 10 * (rep.va_bound_v + 1e-6));
            WARN("grid " << w << "x" << h << " R_off " << r_off << " hyst " << hyst << ": |dVa| " << dva << " bound "
                         << rep.va_bound_v << " max q bound " << rep.max_q_error_s << " substeps " << rep.substeps
                         << "; ideal off by " << max_abs_diff(ideal.va, ref.va));
        }
    }
}

TEST_CASE("Halving the sub-step shrinks the error at second order")
{
    const int w = 7, h = 5;
    const double r_off = 1e12;
    const Scene s0 = make_scene(w, h, 4);
    const cv::Mat_<double> c(h, w, kC);
    const auto ref = fine_reference(
        s0, c, [&](int, int, int, int) { return 1.0 / r_off; }, kStretches, 0.0, 0.0, 1e-7);
    double err[2], bnd[2];
    for (int i = 0; i < 2; ++i) {
        Scene s = make_scene(w, h, 4);
        OffLeakageSolver sol({w, h, r_off, kC, {}, {}}, OffLeakageOptions{i == 0 ? 0.1 : 0.05});
        LeakageInputs in{&s.slew, &s.vth, 0.75, 0.0, 0.0, false};
        bnd[i] = sol.advance(planes_of(s), in, kStretches).va_bound_v;
        err[i] = max_abs_diff(s.va, ref.va);
    }
    WARN("error " << err[0] << " -> " << err[1] << ", bound " << bnd[0] << " -> " << bnd[1]);
    CHECK(err[1] < 0.4 * err[0]);
    CHECK(bnd[1] < bnd[0]);
}

TEST_CASE("A node below threshold next to high nodes rises back through the rise point (off -> on)")
{
    // 3x3: centre dark-ish node at 0.70 V with hysteresis 20 mV, its
    // neighbours at 1.4 V and dim: the inflow raises it above 0.76 V.
    const int w = 3, h = 3;
    Scene s = make_scene(w, h, 5);
    s.va.setTo(1.4);
    s.slew.setTo(0.01);
    s.vth.setTo(0.75);
    s.va(1, 1) = 0.70;
    s.on(1, 1) = 0;
    const Scene s0 = s;
    Scene sc{
        w, h, s.va.clone(), s.slew.clone(), s.vth.clone(), s.on.clone(), s.q.clone(), s.tint.clone(), s.qerr.clone()};
    const double r_off = 1e12;
    OffLeakageSolver sol({w, h, r_off, kC, {}, {}});
    LeakageInputs in{&sc.slew, &sc.vth, 0.75, 0.02, 0.0, false};
    const std::vector<LeakageStretch> st = {{5.6e-3, 1.0, 1.0}};
    sol.advance(planes_of(sc), in, st);
    const cv::Mat_<double> c(h, w, kC);
    const auto ref = fine_reference(
        s0, c, [&](int, int, int, int) { return 1.0 / r_off; }, st, 0.02, 0.0, 1e-7);
    REQUIRE(ref.on(1, 1) == 1);
    CHECK(sc.on(1, 1) == 1);
    CHECK(sc.q(1, 1) > 1e-3);
    CHECK(std::abs(sc.q(1, 1) - ref.q(1, 1)) <= sc.qerr(1, 1) + 1e-6);
}

TEST_CASE("Charge: sum C_a*Va changes only by the photocurrent and the charge lost at the rail (uniform and mismatched)")
{
    for (bool mism : {false, true}) {
        CAPTURE(mism);
        const int w = 8, h = 5;
        Scene s = make_scene(w, h, 6, 0.6);
        OffLeakageNetwork net{w, h, 5e11, kC, {}, {}};
        cv::Mat_<double> c(h, w, kC);
        if (mism) {
            net.c_a_plane = make_c_a_plane(w, h, kC, 0.05, 11);
            net.g_plane = make_conductances(w, h, 5e11, 0.3, 12);
            c = net.c_a_plane;
        }
        const double q0 = weighted_sum(s.va, c);
        OffLeakageSolver sol(net);
        LeakageInputs in{&s.slew, &s.vth, 0.75, 0.0, 0.0, false};
        const auto rep = sol.advance(planes_of(s), in, kStretches);
        REQUIRE(rep.clipped_charge_c > 0);  // bright nodes reach the rail
        const double q1 = weighted_sum(s.va, c);
        CHECK(std::abs((q1 - q0) - (rep.clipped_charge_c - rep.photo_charge_c)) <= 1e-12 * rep.photo_charge_c);
        double vmin = 0;
        cv::minMaxLoc(s.va, &vmin, nullptr);
        CHECK(vmin >= 0.0);
    }
}

TEST_CASE("Mismatched C_a and R_off agree with the fine-step integration within the bounds")
{
    const int w = 5, h = 6;
    const double r_off = 1e12;
    OffLeakageNetwork net{w, h, r_off, kC, make_c_a_plane(w, h, kC, 0.05, 21), make_conductances(w, h, r_off, 0.3, 22)};
    Scene s = make_scene(w, h, 7);
    const Scene s0 = make_scene(w, h, 7);
    OffLeakageSolver sol(net);
    LeakageInputs in{&s.slew, &s.vth, 0.75, 0.0, 0.0, false};
    const auto rep = sol.advance(planes_of(s), in, kStretches);
    auto g = [&](int x, int y, int x2, int y2) {
        if (y == y2) return net.g_plane.right_s(y, std::min(x, x2));
        return net.g_plane.down_s(std::min(y, y2), x);
    };
    const auto ref = fine_reference(s0, net.c_a_plane, g, kStretches, 0.0, 0.0, 2e-7);
    CHECK(max_abs_diff(s.va, ref.va) <= rep.va_bound_v + 1e-6);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            CHECK(std::abs(s.q(y, x) - ref.q(y, x)) <= s.qerr(y, x) + 2e-6);
            CHECK(std::abs(s.va(y, x) - ref.va(y, x)) <= sol.va_bound_at(x, y) + 1e-6);
        }
}

namespace {

// Every node to the C-weighted mean and its buffer re-decided (an ideal pulse).
void ideal_pulse(cv::Mat_<double>& va, cv::Mat_<std::uint8_t>& on, const cv::Mat_<double>& vth,
                 const cv::Mat_<double>& c)
{
    const double mean = weighted_sum(va, c) / cv::sum(c)[0];
    va.setTo(mean);
    for (int y = 0; y < va.rows; ++y)
        for (int x = 0; x < va.cols; ++x) on(y, x) = mean > vth(y, x) ? 1 : 0;
}

}  // namespace

TEST_CASE(
    "The Va bound is per node: it spreads as the network does, and restarts from its weighted mean after an ideal pulse")
{
    // 24 x 5: an HDR pattern in the first 6 columns, a quiet uniform rest
    // (one slew, one start: no current flows there until the HDR part's
    // disturbance arrives at the network's own speed).
    const int w = 24, h = 5;
    const double r_off = 1e12;
    auto scene = [&] {
        Scene s = make_scene(w, h, 31);
        for (int y = 0; y < h; ++y)
            for (int x = 6; x < w; ++x) {
                s.va(y, x) = 0.9;
                s.slew(y, x) = 10.0;
            }
        return s;
    };
    const std::vector<LeakageStretch> first = {{5.6e-3, 1.0, 1.0}}, second = {{4.0e-3, 1.0, 1.0}};
    for (const bool mismatched : {false, true}) {
        CAPTURE(mismatched);
        // Mismatched C_a: the pulse's mean, and the bound's restart, are C-weighted.
        const cv::Mat_<double> c = mismatched ? make_c_a_plane(w, h, kC, 0.2, 41) : cv::Mat_<double>(h, w, kC);
        auto g = [&](int, int, int, int) { return 1.0 / r_off; };
        Scene s = scene();
        const Scene s0 = scene();
        OffLeakageSolver sol({w, h, r_off, kC, mismatched ? c : cv::Mat_<double>(), {}});
        const LeakageInputs in{&s.slew, &s.vth, 0.75, 0.0, 0.0, false};
        const LeakageReport rep1 = sol.advance(planes_of(s), in, first);
        auto ref = fine_reference(s0, c, g, first, 0.0, 0.0, 2e-7);
        // Local: the far end's bound is a small fraction of the largest (the
        // ∞-norm accumulation gives every node the largest; what reaches the far
        // end is the global tail r2·max of every sub-step).
        REQUIRE(rep1.va_bound_v > 0);
        CHECK(sol.va_bound_at(w - 1, 2) < 0.15 * rep1.va_bound_v);
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) CHECK(std::abs(s.va(y, x) - ref.va(y, x)) <= sol.va_bound_at(x, y) + 1e-6);

        // An ideal pulse on both, then the second stretch with each start rule.
        ideal_pulse(s.va, s.on, s.vth, c);
        Scene r1 = s0;
        r1.va = ref.va.clone();
        r1.on = ref.on.clone();
        ideal_pulse(r1.va, r1.on, r1.vth, c);
        const auto ref2 = fine_reference(r1, c, g, second, 0.0, 0.0, 2e-7);
        const double far_end = sol.va_bound_at(w - 1, 2);
        const OffLeakageSolver::Carry after_first = sol.carry();
        double bound[2];
        for (int k = 0; k < 2; ++k) {
            const BoundStart start = k == 0 ? BoundStart::max : BoundStart::weighted_mean;
            CAPTURE(k);
            Scene t = s;
            t.va = s.va.clone();
            t.on = s.on.clone();
            t.q = cv::Mat_<double>(h, w, 0.0);
            t.qerr = cv::Mat_<double>(h, w, 0.0);
            sol.restore(after_first);
            const LeakageInputs ink{&t.slew, &t.vth, 0.75, 0.0, 0.0, false};
            const LeakageReport rep2 = sol.advance(planes_of(t), ink, second, start);
            bound[k] = rep2.va_bound_v;
            for (int y = 0; y < h; ++y)
                for (int x = 0; x < w; ++x) {
                    CHECK(std::abs(t.va(y, x) - ref2.va(y, x)) <= sol.va_bound_at(x, y) + 1e-6);
                    CHECK(std::abs(t.q(y, x) - ref2.q(y, x)) <= t.qerr(y, x) + 2e-6);
                }
        }
        // Restarting from the mean of the bounds, not their largest, keeps the end bound lower.
        CHECK(bound[1] < 0.75 * bound[0]);
        WARN("mismatched " << mismatched << ": largest Va bound " << rep1.va_bound_v << " V, at the far end " << far_end
                           << " V; after the pulse, from the largest " << bound[0] << " V, from the mean " << bound[1]
                           << " V");
    }
}

TEST_CASE("Leakage doubles per doubling temperature: R_off(T)")
{
    CHECK(r_off_at(1e14, 300.0, 300.0, 8.0) == 1e14);
    CHECK(r_off_at(1e14, 308.0, 300.0, 8.0) == Approx(0.5e14).epsilon(1e-14));
    CHECK(r_off_at(1e14, 284.0, 300.0, 8.0) == Approx(4e14).epsilon(1e-14));
    CHECK(std::isinf(r_off_at(std::numeric_limits<double>::infinity(), 350.0, 300.0, 8.0)));
}

TEST_CASE("Bad solver arguments are rejected")
{
    CHECK_THROWS_AS(OffLeakageSolver({0, 3, 1e12, kC, {}, {}}), std::invalid_argument);
    CHECK_THROWS_AS(OffLeakageSolver({3, 3, -1.0, kC, {}, {}}), std::invalid_argument);
    CHECK_THROWS_AS(OffLeakageSolver({3, 3, 1e12, 0.0, {}, {}}), std::invalid_argument);
    CHECK_THROWS_AS(OffLeakageSolver({3, 3, 1e12, kC, {}, {}}, OffLeakageOptions{0.5}), std::invalid_argument);
    Scene s = make_scene(4, 3, 1);
    OffLeakageSolver sol({3, 3, 1e12, kC, {}, {}});
    LeakageInputs in{&s.slew, nullptr, 0.75, 0.0, 0.0, false};
    CHECK_THROWS_AS(sol.advance(planes_of(s), in, kStretches), std::invalid_argument);
    // Bad values inside the optional planes, each named.
    const double nan = std::numeric_limits<double>::quiet_NaN();
    for (const double bad : {0.0, -kC, nan, std::numeric_limits<double>::infinity()}) {
        CAPTURE(bad);
        cv::Mat_<double> c(3, 3, kC);
        c(1, 2) = bad;
        CHECK_THROWS_WITH(OffLeakageSolver({3, 3, 1e12, kC, c, {}}), Catch::Contains("C_a of the plane"));
    }
    for (const double bad : {-1e-12, nan, std::numeric_limits<double>::infinity()}) {
        CAPTURE(bad);
        SwitchConductances g = make_conductances(3, 3, 1e12, 0.0, 1);
        g.down_s(1, 0) = bad;
        CHECK_THROWS_WITH(OffLeakageSolver({3, 3, 1e12, kC, {}, g}), Catch::Contains("switch conductance"));
    }
}

TEST_CASE("The solver owns its network planes: a caller's later write does not reach it")
{
    const int w = 5, h = 4;
    OffLeakageNetwork net{w, h, 1e12, kC, make_c_a_plane(w, h, kC, 0.05, 3), make_conductances(w, h, 1e12, 0.3, 4)};
    OffLeakageSolver kept(net);
    OffLeakageSolver fresh(OffLeakageNetwork{
        w, h, 1e12, kC, net.c_a_plane.clone(), {net.g_plane.right_s.clone(), net.g_plane.down_s.clone()}});
    // Shallow copies: without the solver's own clone these writes would change `kept`.
    net.c_a_plane.setTo(4.0 * kC);
    net.g_plane.right_s.setTo(1e-9);
    Scene a = make_scene(w, h, 5), b = make_scene(w, h, 5);
    LeakageInputs ia{&a.slew, &a.vth, 0.75, 0.0, 0.0, false}, ib{&b.slew, &b.vth, 0.75, 0.0, 0.0, false};
    const auto ra = kept.advance(planes_of(a), ia, kStretches);
    const auto rb = fresh.advance(planes_of(b), ib, kStretches);
    CHECK(max_abs_diff(a.va, b.va) == 0.0);
    CHECK(max_abs_diff(a.q, b.q) == 0.0);
    CHECK(ra.va_bound_v == rb.va_bound_v);
    CHECK(ra.substeps == rb.substeps);
}

TEST_CASE("Off-leakage rows run in parallel: bit-identical planes and bounds for 1, 2 and 4 threads")
{
    // 45 x 37: several row blocks and a partial last block; mismatched C_a takes the general stencil.
    for (const bool mismatched : {false, true}) {
        INFO("mismatched C_a: " << mismatched);
        cv::Mat_<double> ref_va, ref_q, ref_qerr;
        double ref_bound = -1, ref_clip = -1;
        for (const int threads : {1, 2, 4}) {
            Scene s = make_scene(45, 37, 11);
            cv::Mat_<double> c(37, 45, kC);
            if (mismatched)
                for (int y = 0; y < 37; ++y)
                    for (int x = 0; x < 45; ++x) c(y, x) = kC * (1.0 + 0.02 * std::sin(0.7 * x + 1.3 * y));
            OffLeakageSolver sol({45, 37, 5e11, kC, mismatched ? c : cv::Mat_<double>(), {}});
            const LeakageInputs in{&s.slew, &s.vth, 0.75, 0.02, 0.0, false};
            tbb::global_control gc(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
            const LeakageReport rep = sol.advance(planes_of(s), in, kStretches);
            if (ref_bound < 0) {
                ref_va = s.va.clone();
                ref_q = s.q.clone();
                ref_qerr = s.qerr.clone();
                ref_bound = rep.va_bound_v;
                ref_clip = rep.clipped_charge_c;
                continue;
            }
            INFO("threads: " << threads);
            CHECK(cv::norm(s.va, ref_va, cv::NORM_INF) == 0.0);
            CHECK(cv::norm(s.q, ref_q, cv::NORM_INF) == 0.0);
            CHECK(cv::norm(s.qerr, ref_qerr, cv::NORM_INF) == 0.0);
            CHECK(rep.va_bound_v == ref_bound);
            CHECK(rep.clipped_charge_c == ref_clip);
        }
    }
}

namespace {

bool same_bits(const cv::Mat& a, const cv::Mat& b)
{
    if (a.size() != b.size() || a.type() != b.type()) return false;
    for (int y = 0; y < a.rows; ++y)
        if (std::memcmp(a.ptr(y), b.ptr(y), a.cols * a.elemSize()) != 0) return false;
    return true;
}

bool bits_equal(double a, double b)
{
    // Bit patterns, not values: -0.0 and 0.0 differ, NaN equals itself.
    std::uint64_t ua = 0, ub = 0;
    std::memcpy(&ua, &a, sizeof a);
    std::memcpy(&ub, &b, sizeof b);
    return ua == ub;
}

}  // namespace

TEST_CASE("A grid wholly at the rail: the one-pass shortcut gives the general sub-step's planes and report bit for bit")
{
    // Bright nodes from a low uniform start with their buffers off: within the
    // first stretch every node reaches the rail, so the later sub-steps of
    // every stretch start with the grid at the rail (the shortcut's condition:
    // the rest of the stretch in one pass); thresholds just above the rail
    // keep the on-time bound's near and ambiguous cases busy.  Thresholds:
    // 0 a plane just above the rail, 1 uniform just above it, 2 uniform far
    // above it, from a start above it with the buffers on (the nodes cross it
    // in the first sub-steps, some ending them ambiguous, then fall to the
    // rail: the shortcut's "far from both switching points" case).
    for (const int thresholds : {0, 1, 2})
        for (const bool mismatched : {false, true})
            for (const bool forced : {false, true}) {
                INFO("thresholds: " << thresholds << ", mismatched: " << mismatched << ", forced on: " << forced);
                Scene out[2];
                LeakageReport rep[2][3];
                std::vector<std::vector<WatchedStep>> watched[2];
                for (int k = 0; k < 2; ++k) {
                    Scene& s = out[k];
                    s = make_scene(21, 19, 5);
                    for (auto& a : s.slew) a += 100.0;
                    for (auto& v : s.vth) v = 0.002 + 0.1 * (v - 0.75);
                    s.va.setTo(thresholds == 2 ? 0.8 : 0.05);
                    s.on.setTo(thresholds == 2 ? 1 : 0);
                    OffLeakageNetwork net{21, 19, 1e12, kC, {}, {}};
                    if (mismatched) {
                        net.c_a_plane.create(19, 21);
                        for (int y = 0; y < 19; ++y)
                            for (int x = 0; x < 21; ++x)
                                net.c_a_plane(y, x) = kC * (1.0 + 0.1 * std::sin(0.9 * x + 0.4 * y));
                    }
                    OffLeakageOptions opt;
                    opt.rail_shortcut = k == 0;
                    OffLeakageSolver sol(net, opt);
                    sol.set_watched({{0, 0}, {7, 5}, {20, 18}});
                    const LeakageInputs in{&s.slew,
                                           thresholds == 0 ? &s.vth : nullptr,
                                           thresholds == 2 ? 0.75 : 0.002,
                                           thresholds == 2 ? 0.03 : 0.001,
                                           0.0,
                                           forced};
                    for (int call = 0; call < 3; ++call) {
                        rep[k][call] = sol.advance(planes_of(s), in, kStretches);
                        if (call == 2) watched[k] = sol.watched_steps();
                        if (call == 0 && k == 0) {
                            // The shortcut's condition holds from here on.
                            CHECK(cv::countNonZero(s.va) == 0);
                            CHECK(cv::countNonZero(s.on) == 0);
                        }
                    }
                }
                CHECK(same_bits(out[0].va, out[1].va));
                CHECK(same_bits(out[0].on, out[1].on));
                CHECK(same_bits(out[0].q, out[1].q));
                CHECK(same_bits(out[0].tint, out[1].tint));
                CHECK(same_bits(out[0].qerr, out[1].qerr));
                for (int call = 0; call < 3; ++call) {
                    CHECK(rep[0][call].substeps == rep[1][call].substeps);
                    CHECK(bits_equal(rep[0][call].va_bound_v, rep[1][call].va_bound_v));
                    CHECK(bits_equal(rep[0][call].max_q_error_s, rep[1][call].max_q_error_s));
                    CHECK(bits_equal(rep[0][call].clipped_charge_c, rep[1][call].clipped_charge_c));
                    CHECK(bits_equal(rep[0][call].photo_charge_c, rep[1][call].photo_charge_c));
                }
                // Watched nodes (probes) record the same ramps.
                REQUIRE(watched[0].size() == watched[1].size());
                for (std::size_t n = 0; n < watched[0].size(); ++n) {
                    REQUIRE(watched[0][n].size() == watched[1][n].size());
                    for (std::size_t i = 0; i < watched[0][n].size(); ++i) {
                        const WatchedStep &a = watched[0][n][i], &b = watched[1][n][i];
                        CHECK(a.stretch == b.stretch);
                        CHECK(a.on1 == b.on1);
                        for (const auto& [u, v] : {std::pair{a.t_s, b.t_s},
                                                   {a.h_s, b.h_s},
                                                   {a.gain, b.gain},
                                                   {a.window_s, b.window_s},
                                                   {a.v0_v, b.v0_v},
                                                   {a.sigma_v_per_s, b.sigma_v_per_s},
                                                   {a.v1_v, b.v1_v},
                                                   {a.q1_s, b.q1_s}})
                            CHECK(bits_equal(u, v));
                    }
                }
                // Not a trivial comparison: charge is lost at the rail, the bound of the
                // first sub-steps carries over and the on-time bound (or, forced on,
                // the integration time) accumulates.
                CHECK(rep[0][2].clipped_charge_c > 0);
                CHECK(rep[0][2].va_bound_v > 0);
                CHECK(cv::norm(forced ? out[0].tint : out[0].qerr, cv::NORM_INF) > 0);
            }
}

TEST_CASE("Watched nodes: each sub-step's ramp as the planes follow it, planes unchanged bit for bit")
{
    const int w = 6, h = 5;
    for (double r_off : {1e12, std::numeric_limits<double>::infinity()}) {
        CAPTURE(r_off);
        Scene s = make_scene(w, h, 8), plain = make_scene(w, h, 8);
        const Scene s0 = make_scene(w, h, 8);
        OffLeakageSolver sol({w, h, r_off, kC, {}, {}}), ref({w, h, r_off, kC, {}, {}});
        const std::vector<cv::Point> nodes = {{0, 0}, {3, 2}, {5, 4}, {2, 1}};
        sol.set_watched(nodes);
        LeakageInputs in{&s.slew, &s.vth, 0.75, 0.02, 0.0, false};
        LeakageInputs in_p{&plain.slew, &plain.vth, 0.75, 0.02, 0.0, false};
        const auto rep = sol.advance(planes_of(s), in, kStretches);
        ref.advance(planes_of(plain), in_p, kStretches);
        CHECK(cv::norm(s.va, plain.va, cv::NORM_INF) == 0.0);
        CHECK(cv::norm(s.q, plain.q, cv::NORM_INF) == 0.0);
        CHECK(cv::norm(s.on, plain.on, cv::NORM_INF) == 0.0);
        CHECK(cv::norm(s.qerr, plain.qerr, cv::NORM_INF) == 0.0);
        REQUIRE(sol.watched_steps().size() == nodes.size());
        for (std::size_t k = 0; k < nodes.size(); ++k) {
            const auto& st = sol.watched_steps()[k];
            const cv::Point n = nodes[k];
            REQUIRE(st.size() == std::size_t(rep.substeps));
            double v = s0.va(n.y, n.x), t_end = 0;
            int stretch = 0;
            for (const WatchedStep& w1 : st) {
                if (w1.stretch != stretch) {
                    CHECK(w1.stretch == stretch + 1);
                    CHECK(t_end == Approx(kStretches[std::size_t(stretch)].duration_s).epsilon(1e-12));
                    stretch = w1.stretch;
                    t_end = 0;
                }
                CHECK(w1.t_s == Approx(t_end).margin(1e-15));
                CHECK(w1.v0_v == v);
                CHECK(w1.gain == kStretches[std::size_t(w1.stretch)].gain);
                const double lin = w1.v0_v - w1.sigma_v_per_s * w1.h_s;
                CHECK(w1.v1_v == Approx(w1.sigma_v_per_s > 0 ? std::max(lin, 0.0) : lin).margin(1e-15));
                v = w1.v1_v;
                t_end = w1.t_s + w1.h_s;
            }
            CHECK(stretch == int(kStretches.size()) - 1);
            CHECK(st.back().v1_v == s.va(n.y, n.x));
            CHECK(st.back().q1_s == s.q(n.y, n.x));
            CHECK(st.back().on1 == (s.on(n.y, n.x) != 0));
        }
        // A second call records only its own sub-steps.
        const double v_before = s.va(0, 0);
        const int n2 = sol.advance(planes_of(s), in, {{1e-3, 1.0, 1.0}}).substeps;
        CHECK(sol.watched_steps()[0].size() == std::size_t(n2));
        CHECK(sol.watched_steps()[0].front().v0_v == v_before);
        CHECK(sol.watched_steps()[0].front().t_s == 0.0);
    }
}
