// The paper's flowchart on scripted metric sequences: every branch.
#include "tuner/paper_policy.hpp"
#include "tuner/policy.hpp"
#include "tuner_test_support.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

using namespace sehdr::tuner;
using sehdr::tuner::test::peaked_scene;
using sehdr::tuner::test::run_loop;

namespace {
constexpr std::int64_t k_pixels = 320 * 240;
constexpr double k_dt = 800e-6, k_tmax = 100e-3;
const double k_ninf = -std::numeric_limits<double>::infinity();

PaperPolicy paper(const TunerConfig& c = {}, double t_max = k_tmax) { return PaperPolicy(c, k_pixels, t_max); }
Observation obs(double t, std::int64_t sat, double corr, std::int64_t frame = 0)
{
    return Observation{frame, t, sat, corr};
}
// Drives the policy through the peaked scene (best at step 7 = 5.6 ms) without
// delay until it locks; returns the policy.
PaperPolicy locked_at_5p6ms(const TunerConfig& c = {})
{
    PaperPolicy p = paper(c);
    const auto scene = peaked_scene(k_dt, 7);
    double t = 0;
    for (int i = 0; i < 9; ++i) {
        const auto [s, r] = scene(t);
        t = p.observe(obs(t, s, r)).next_t_adj_s;
    }
    REQUIRE(p.locked());
    REQUIRE(t == Approx(5.6e-3));
    return p;
}
}  // namespace

TEST_CASE("paper: the initial state is the flowchart's init", "[tuner][policy]")
{
    PaperPolicy p = paper();
    CHECK(p.name() == "paper");
    CHECK(p.initial_command_s() == 0.0);
    CHECK_FALSE(p.locked());
}

TEST_CASE("paper: an improving frame records it and steps T_adj by delta_t_adj", "[tuner][policy]")
{
    PaperPolicy p = paper();
    // First frame: any sat < W*H + 1 and any corr > -inf improves.
    const Decision d0 = p.observe(obs(0.0, 76800, 0.2));
    CHECK(d0.event == "improve");
    CHECK(d0.phase == sehdr::tuner::Phase::tuning);
    CHECK(d0.next_t_adj_s == k_dt);
    CHECK(d0.t_prev_s == 0.0);
    CHECK(d0.prev_sat == 76800);
    CHECK(d0.prev_corr == 0.2);
    const Decision d1 = p.observe(obs(k_dt, 4000, 0.25));
    CHECK(d1.event == "improve");
    CHECK(d1.next_t_adj_s == 2 * k_dt);
    CHECK(d1.t_prev_s == k_dt);
    CHECK(d1.prev_sat == 4000);
    CHECK(d1.prev_corr == 0.25);
}

TEST_CASE("paper: T_adj is a multiple of delta_t_adj, not a sum of rounded additions", "[tuner][policy]")
{
    PaperPolicy p = paper();
    double t = 0;
    for (int k = 0; k < 7; ++k) t = p.observe(obs(t, 5000 - k, 0.5 + 0.01 * k)).next_t_adj_s;
    CHECK(t == 7 * 800e-6);  // exactly the paper's 5.6 ms optimum value
}

TEST_CASE("paper: the first non-improving frame stops at the last improving T_adj", "[tuner][policy]")
{
    PaperPolicy p = paper();
    const auto scene = peaked_scene(k_dt, 7);
    std::vector<Decision> ds;
    double t = 0;
    for (int i = 0; i < 9; ++i) {
        const auto [s, r] = scene(t);
        ds.push_back(p.observe(obs(t, s, r, i)));
        t = ds.back().next_t_adj_s;
    }
    for (int i = 0; i < 8; ++i) CHECK(ds[i].event == "improve");
    const Decision& stop = ds[8];  // frame captured at 6.4 ms is worse
    CHECK(stop.event == "stop");
    CHECK(stop.phase == sehdr::tuner::Phase::locked);
    CHECK(stop.next_t_adj_s == Approx(5.6e-3));
    CHECK(stop.t_prev_s == Approx(5.6e-3));
    CHECK(stop.prev_sat == 5000 - 600 * 7);                // metrics of the optimum, not of
    CHECK(stop.prev_corr == Approx(0.97).epsilon(1e-12));  // the rejected frame
}

TEST_CASE("paper: sat down but corr down also stops (both must improve)", "[tuner][policy]")
{
    PaperPolicy p = paper();
    p.observe(obs(0.0, 3000, 0.90));
    const Decision d = p.observe(obs(k_dt, 1000, 0.89));
    CHECK(d.event == "stop");
    CHECK(d.next_t_adj_s == 0.0);
    PaperPolicy q = paper();
    q.observe(obs(0.0, 3000, 0.90));
    CHECK(q.observe(obs(k_dt, 3001, 0.99)).event == "stop");  // corr up, sat up
}

TEST_CASE("paper: strict comparisons stop on equal sat, non_strict carries on", "[tuner][policy]")
{
    PaperPolicy strict = paper();
    strict.observe(obs(0.0, 500, 0.90));
    CHECK(strict.observe(obs(k_dt, 500, 0.95)).event == "stop");
    TunerConfig c;
    c.sat_compare = sehdr::tuner::Compare::non_strict;
    PaperPolicy loose = paper(c);
    loose.observe(obs(0.0, 500, 0.90));
    CHECK(loose.observe(obs(k_dt, 500, 0.95)).event == "improve");
    CHECK(loose.observe(obs(2 * k_dt, 500, 0.95)).event == "stop");  // corr still strict
    c.corr_compare = sehdr::tuner::Compare::non_strict;
    PaperPolicy looser = paper(c);
    looser.observe(obs(0.0, 500, 0.90));
    CHECK(looser.observe(obs(k_dt, 500, 0.90)).event == "improve");
}

TEST_CASE("paper: locked holds T_adj and, by default, the optimum's metrics", "[tuner][policy]")
{
    PaperPolicy p = locked_at_5p6ms();
    // Small changes (noise): no restart, reference stays at the optimum's metrics.
    const Decision d = p.observe(obs(5.6e-3, 900, 0.95));
    CHECK(d.event == "lock_hold");
    CHECK(d.phase == sehdr::tuner::Phase::locked);
    CHECK(d.next_t_adj_s == Approx(5.6e-3));
    CHECK(d.prev_sat == 800);
    CHECK(d.prev_corr == Approx(0.97));
}

TEST_CASE("paper: locked_tracking = track refreshes prev_* with every locked frame", "[tuner][policy]")
{
    TunerConfig c;
    c.locked_tracking = sehdr::tuner::LockedTracking::track;
    PaperPolicy p = locked_at_5p6ms(c);
    const Decision d = p.observe(obs(5.6e-3, 900, 0.95));
    CHECK(d.event == "lock_hold");
    CHECK(d.prev_sat == 900);
    CHECK(d.prev_corr == 0.95);
    // A slow drift: each step is within k1/k2 of the previous frame, never restarts,
    // although it ends far beyond k1*800 and below k2*0.97 of the optimum.
    std::int64_t sat = 900;
    double corr = 0.95;
    for (int i = 0; i < 10; ++i) {
        sat = sat * 115 / 100, corr *= 0.85;
        CHECK(p.observe(obs(5.6e-3, sat, corr)).event == "lock_hold");
    }
    CHECK(sat > 3 * 800);
}

TEST_CASE("paper: hold (default) restarts on the same slow drift", "[tuner][policy]")
{
    PaperPolicy p = locked_at_5p6ms();
    std::int64_t sat = 900;
    double corr = 0.95;
    std::string event;
    int frames = 0;
    while (event != "restart" && frames < 10) {
        sat = sat * 115 / 100, corr *= 0.85;
        event = p.observe(obs(5.6e-3, sat, corr)).event;
        ++frames;
    }
    CHECK(event == "restart");
    // Reference 800 / 0.97: frame 1 (1035, 0.8075) has the sat rise but not yet
    // corr < 0.776; frame 2 (1190, 0.686) has both.
    CHECK(frames == 2);
}

TEST_CASE("paper: sat up and corr down together restart from the init state", "[tuner][policy]")
{
    PaperPolicy p = locked_at_5p6ms();                      // prev_sat 800, prev_corr 0.97
    const Decision d = p.observe(obs(5.6e-3, 961, 0.775));  // > 1.2*800, < 0.8*0.97
    CHECK(d.event == "restart");
    CHECK(d.phase == sehdr::tuner::Phase::tuning);
    CHECK(d.next_t_adj_s == 0.0);
    CHECK(d.t_prev_s == 0.0);
    CHECK(d.prev_sat == k_pixels + 1);
    CHECK(d.prev_corr == k_ninf);
    // The next frame at T_adj = 0 starts a new search.
    const Decision n = p.observe(obs(0.0, 20000, 0.5));
    CHECK(n.event == "improve");
    CHECK(n.next_t_adj_s == k_dt);
}

TEST_CASE("paper: a restart needs both changes, either alone holds", "[tuner][policy]")
{
    PaperPolicy p = locked_at_5p6ms();
    CHECK(p.observe(obs(5.6e-3, 5000, 0.97)).event == "lock_hold");  // only sat rose
    CHECK(p.observe(obs(5.6e-3, 800, 0.10)).event == "lock_hold");   // only corr fell
    CHECK(p.observe(obs(5.6e-3, 960, 0.70)).event == "lock_hold");   // sat == k1*prev: strict
    TunerConfig c;
    c.restart_rule = sehdr::tuner::RestartRule::either;
    PaperPolicy q = locked_at_5p6ms(c);
    CHECK(q.observe(obs(5.6e-3, 5000, 0.97)).event == "restart");
}

TEST_CASE("paper: T_adj is capped at T_max, the literal flowchart stops one frame later", "[tuner][policy]")
{
    PaperPolicy p = paper({}, 2.0e-3);  // T_max = 2 ms: steps 0, 0.8, 1.6, then 2.0
    CHECK(p.observe(obs(0.0, 900, 0.1)).event == "improve");
    CHECK(p.observe(obs(0.8e-3, 800, 0.2)).event == "improve");
    const Decision c1 = p.observe(obs(1.6e-3, 700, 0.3));
    CHECK(c1.event == "cap");  // 2.4 ms > T_max
    CHECK(c1.next_t_adj_s == 2.0e-3);
    const Decision c2 = p.observe(obs(2.0e-3, 600, 0.4));  // improves at T_max
    CHECK(c2.event == "cap");
    CHECK(c2.phase == sehdr::tuner::Phase::tuning);
    CHECK(c2.next_t_adj_s == 2.0e-3);
    CHECK(c2.t_prev_s == 2.0e-3);
    const Decision s = p.observe(obs(2.0e-3, 600, 0.4));  // same value, same metrics
    CHECK(s.event == "stop");
    CHECK(s.next_t_adj_s == 2.0e-3);
}

TEST_CASE("paper: cap_stops locks at T_max on the first improving frame there", "[tuner][policy]")
{
    TunerConfig c;
    c.cap_stops = true;
    PaperPolicy p = paper(c, 2.0e-3);
    p.observe(obs(0.0, 900, 0.1));
    p.observe(obs(0.8e-3, 800, 0.2));
    p.observe(obs(1.6e-3, 700, 0.3));
    const Decision d = p.observe(obs(2.0e-3, 600, 0.4));
    CHECK(d.event == "cap_stop");
    CHECK(d.phase == sehdr::tuner::Phase::locked);
    CHECK(d.next_t_adj_s == 2.0e-3);
    CHECK(d.prev_sat == 600);
}

TEST_CASE("paper: no saturation at all locks at T_adj = 0 after two frames", "[tuner][policy]")
{
    PaperPolicy p = paper();
    const Decision d0 = p.observe(obs(0.0, 0, 0.90));  // 0 < W*H + 1: improves
    CHECK(d0.event == "improve");
    // Even with a better corr, 0 < 0 is false: stop, back to T_prev = 0.
    const Decision d1 = p.observe(obs(k_dt, 0, 0.95));
    CHECK(d1.event == "stop");
    CHECK(d1.next_t_adj_s == 0.0);
    CHECK(d1.prev_sat == 0);
    CHECK(d1.prev_corr == 0.90);
}

TEST_CASE("paper: locked with prev_sat = 0, one saturated pixel plus a corr drop restarts", "[tuner][policy]")
{
    PaperPolicy p = paper();
    p.observe(obs(0.0, 0, 0.90));
    p.observe(obs(k_dt, 0, 0.95));
    // k1*0 = 0: the sat half of the test is met by any saturated pixel.
    CHECK(p.observe(obs(0.0, 1, 0.80)).event == "lock_hold");  // corr 0.80 >= 0.8*0.90
    CHECK(p.observe(obs(0.0, 1, 0.71)).event == "restart");
}

TEST_CASE("paper: non_strict sat lets a scene without saturation tune on corr", "[tuner][policy]")
{
    TunerConfig c;
    c.sat_compare = sehdr::tuner::Compare::non_strict;
    PaperPolicy p = paper(c);
    double t = 0;
    std::string ev;
    for (int k = 0; k < 6; ++k) {
        const double corr = k < 4 ? 0.90 + 0.01 * k : 0.90;  // best at step 3
        const Decision d = p.observe(obs(t, 0, corr));
        ev = d.event;
        t = d.next_t_adj_s;
        if (ev == "stop") break;
    }
    CHECK(ev == "stop");
    CHECK(t == Approx(3 * k_dt));
}

TEST_CASE("paper: a frame captured with another T_adj is pending and changes nothing", "[tuner][policy]")
{
    PaperPolicy p = paper();
    p.observe(obs(0.0, 5000, 0.5));  // now evaluating 0.8 ms
    // A second frame still captured with 0 (late write): ignored.
    const Decision d = p.observe(obs(0.0, 5000, 0.5));
    CHECK(d.event == "pending");
    CHECK(d.phase == sehdr::tuner::Phase::tuning);
    CHECK(d.next_t_adj_s == k_dt);  // keep writing the value under evaluation
    CHECK(d.prev_sat == 5000);
    // Without the rule (sat 5000 < 5000 false) it would have stopped at 0.
    CHECK(p.observe(obs(k_dt, 4000, 0.6)).event == "improve");
}

TEST_CASE("paper: pending frames after a stop and after a restart", "[tuner][policy]")
{
    PaperPolicy p = locked_at_5p6ms();
    // The frame after the stop may still be captured with the rejected 6.4 ms.
    CHECK(p.observe(obs(6.4e-3, 99999, 0.0)).event == "pending");
    CHECK(p.observe(obs(5.6e-3, 961, 0.775)).event == "restart");
    // Frames still captured with the old 5.6 ms are not the T_adj = 0 frame.
    const Decision d = p.observe(obs(5.6e-3, 961, 0.775));
    CHECK(d.event == "pending");
    CHECK(d.next_t_adj_s == 0.0);
    CHECK(p.observe(obs(0.0, 30000, 0.6)).event == "improve");
}

TEST_CASE("paper: captured T_adj within the tolerance matches", "[tuner][policy]")
{
    PaperPolicy p = paper();  // tolerance 1 us
    p.observe(obs(0.0, 5000, 0.5));
    CHECK(p.observe(obs(k_dt + 2e-6, 4000, 0.6)).event == "pending");
    CHECK(p.observe(obs(k_dt - 0.5e-6, 4000, 0.6)).event == "improve");
}

TEST_CASE("paper: one- and two-frame write delay and repeated frames settle on the same T_adj",
          "[tuner][policy][timing]")
{
    const auto scene = peaked_scene(k_dt, 7);
    PaperPolicy ref = paper();
    const auto base = run_loop(ref, scene, 30, 0, 0.0);
    REQUIRE(base.decisions.back().next_t_adj_s == Approx(5.6e-3));
    std::vector<std::string> base_events;
    for (const auto& d : base.decisions) base_events.push_back(d.event);
    CHECK(std::count(base_events.begin(), base_events.end(), "pending") == 0);

    for (int delay : {1, 2}) {
        for (const std::vector<int>& repeat : {std::vector<int>{}, std::vector<int>{3, 4, 12}}) {
            INFO("delay " << delay << " frames, repeated frames " << repeat.size());
            PaperPolicy p = paper();
            const auto r = run_loop(p, scene, 40, delay, 0.0, repeat);
            CHECK(r.decisions.back().next_t_adj_s == Approx(5.6e-3));
            CHECK(r.decisions.back().phase == sehdr::tuner::Phase::locked);
            // The evaluated frames are exactly those of the loop without delay.
            std::vector<std::string> evaluated;
            for (const auto& d : r.decisions)
                if (d.event != "pending") evaluated.push_back(d.event);
            REQUIRE(evaluated.size() >= 10);
            CHECK(std::vector<std::string>(evaluated.begin(), evaluated.begin() + 10) ==
                  std::vector<std::string>(base_events.begin(), base_events.begin() + 10));
            CHECK(std::count(evaluated.begin(), evaluated.end(), "stop") == 1);
            // `delay` stale frames after each of the 9 changes of command (8
            // improves, 1 stop), plus every repeated frame.
            const auto pending = r.decisions.size() - evaluated.size();
            CHECK(pending == static_cast<std::size_t>(9 * delay) + repeat.size());
        }
    }
}

TEST_CASE("paper: stale_frames = evaluate stops early under a one-frame delay", "[tuner][policy][timing]")
{
    TunerConfig c;
    c.stale_frames = sehdr::tuner::StaleFrames::evaluate;
    PaperPolicy p = paper(c);
    const auto r = run_loop(p, peaked_scene(k_dt, 7), 20, 1, 0.0);
    // Frame 1 was captured with T_adj = 0 again but judged as 0.8 ms: sat is not
    // lower, so it stops, and locks at T_prev = 0 instead of 5.6 ms.
    CHECK(r.decisions[1].event == "stop");
    CHECK(r.decisions.back().next_t_adj_s == 0.0);
}

TEST_CASE("paper: frames captured with a non-zero start value are pending until 0 lands", "[tuner][policy][timing]")
{
    auto p = make_policy(TunerConfig{}, k_pixels, k_tmax, 3e-3);
    CHECK(p->initial_command_s() == 0.0);
    const Decision d = p->observe(obs(3e-3, 100, 0.9));
    CHECK(d.event == "pending");
    CHECK(d.next_t_adj_s == 0.0);
}

TEST_CASE("paper: a NaN corr fails the improvement test and stops", "[tuner][policy]")
{
    PaperPolicy p = paper();
    const Decision d = p.observe(obs(0.0, 100, std::nan("")));
    CHECK(d.event == "stop");
    CHECK(d.next_t_adj_s == 0.0);
    CHECK(d.prev_corr == k_ninf);
    // Locked with prev_sat = W*H + 1 and prev_corr = -inf: it can never restart.
    CHECK(p.observe(obs(0.0, k_pixels, -1.0)).event == "lock_hold");
}

TEST_CASE("paper: reset returns to the init state", "[tuner][policy]")
{
    PaperPolicy p = locked_at_5p6ms();
    p.reset();
    CHECK_FALSE(p.locked());
    CHECK(p.t_adj_s() == 0.0);
    const Decision d = p.observe(obs(0.0, k_pixels, -0.5));  // W*H < W*H + 1, > -inf
    CHECK(d.event == "improve");
}
