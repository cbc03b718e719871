// The search policies (from_previous, dynamic_step, golden) on scripted
// scenes: where they lock against the scene's known optimum, how many frames
// it takes, no limit cycles, reaction to an illumination step, replay, T_max.
#include "tuner/policy.hpp"
#include "tuner/search_policy.hpp"
#include "tuner_test_support.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

using namespace sehdr::tuner;
using sehdr::tuner::test::LoopRecord;
using sehdr::tuner::test::run_loop;
using sehdr::tuner::test::Scene;

namespace {

constexpr std::int64_t k_pixels = 320 * 240;
constexpr double k_tmax = 100e-3;
constexpr double k_dt = 800e-6;
const std::vector<std::string> k_search{"from_previous", "dynamic_step", "golden"};

TunerConfig cfg_for(const std::string& policy)
{
    TunerConfig c;
    REQUIRE(from_name(policy, c.policy));
    return c;
}

// The hump, as a smooth function of T_adj (ms): sat rises from 5 % of
// the frame at T = 0 to 8 % at 4 ms, then falls to 0 at 20 ms and stays there;
// corr rises slowly to a maximum at `t_best_ms`, then falls.  J = corr −
// sat/N has its maximum at t_best_ms when t_best_ms >= 20.
Scene hump_scene(double t_best_ms)
{
    return [t_best_ms](double t_s) {
        const double t = t_s * 1e3;
        double f = 0.0;  // saturated fraction
        if (t < 4.0)
            f = 0.05 + 0.03 * t / 4.0;
        else if (t < 20.0)
            f = 0.08 * (20.0 - t) / 16.0;
        const double corr = 0.9 - 0.4 * std::pow(std::log(1.0 + t) - std::log(1.0 + t_best_ms), 2.0) / 10.0;
        return std::pair<std::int64_t, double>{std::llround(f * k_pixels), corr};
    };
}

// A unimodal J without saturation: corr peaks at t_best_ms.
Scene peak_scene(double t_best_ms)
{
    return [t_best_ms](double t_s) {
        const double t = t_s * 1e3;
        const double corr = 0.9 - 0.4 * std::pow(std::log(1.0 + t) - std::log(1.0 + t_best_ms), 2.0);
        return std::pair<std::int64_t, double>{0, corr};
    };
}

double objective(const Scene& s, double t)
{
    const auto m = s(t);
    return m.second - static_cast<double>(m.first) / k_pixels;
}

// Best J over a fine grid (10 µs): the oracle for "where it should lock".
double best_objective(const Scene& s)
{
    double best = -1e9;
    for (double t = 0; t <= k_tmax + 1e-12; t += 10e-6) best = std::max(best, objective(s, t));
    return best;
}

// First decision index after which the written T_adj never changes again.
std::size_t settle_index(const LoopRecord& r)
{
    std::size_t i = r.decisions.size() - 1;
    while (i > 0 && r.decisions[i - 1].next_t_adj_s == r.decisions.back().next_t_adj_s) --i;
    return i;
}

}  // namespace

TEST_CASE("policy names: every name builds its policy, name() round-trips", "[tuner][search]")
{
    for (const auto& n : tuner_policy_names()) {
        INFO(n);
        auto p = make_policy(cfg_for(n), k_pixels, k_tmax, 0.0);
        CHECK(p->name() == n);
    }
    TunerConfig bad = cfg_for("golden");
    bad.sat_weight = -1.0;
    CHECK_THROWS_WITH(make_policy(bad, k_pixels, k_tmax, 0.0), Catch::Matchers::Contains("tuner.sat_weight"));
}

TEST_CASE("hump: paper locks at T_adj = 0, golden reaches the far optimum", "[tuner][search]")
{
    const Scene s = hump_scene(40.0);
    const double best = best_objective(s);
    auto paper = make_policy(cfg_for("paper"), k_pixels, k_tmax, 0.0);
    const auto rp = run_loop(*paper, s, 40, 0, 0.0);
    CHECK(rp.decisions.back().next_t_adj_s == 0.0);
    CHECK(rp.decisions.back().phase == sehdr::tuner::Phase::locked);

    auto golden = make_policy(cfg_for("golden"), k_pixels, k_tmax, 0.0);
    const auto rg = run_loop(*golden, s, 60, 0, 0.0);
    const double t = rg.decisions.back().next_t_adj_s;
    CHECK(rg.decisions.back().phase == sehdr::tuner::Phase::locked);
    CHECK(s(t).first == 0);  // past the hump: no saturated pixel
    // Within the golden tolerance (1/16 of the bracket midpoint) of 40 ms the
    // objective is within 1e-3 of the best.
    CHECK(objective(s, t) >= best - 1e-3);
    CHECK(t == Approx(40e-3).epsilon(0.15));
    // Ladder (9 rungs) + golden steps + the return to the best: under 25 frames.
    CHECK(settle_index(rg) <= 25);
}

TEST_CASE("dynamic_step: a far optimum in O(log) frames, fixed step in O(n)", "[tuner][search]")
{
    const Scene s = peak_scene(60.0);  // 75 steps of ΔT_adj away
    const double best = best_objective(s);
    // min_gain = 0: the search itself, down to the ΔT_adj lattice (the default
    // 1e-3 stops as soon as the peak is that flat, see the next case).
    TunerConfig exact = cfg_for("dynamic_step");
    exact.min_gain = 0.0;
    auto dyn = make_policy(exact, k_pixels, k_tmax, 0.0);
    const auto rd = run_loop(*dyn, s, 100, 0, 0.0);
    REQUIRE(rd.decisions.back().phase == sehdr::tuner::Phase::locked);
    const double td = rd.decisions.back().next_t_adj_s;
    // Locks on the ΔT_adj lattice next to the peak.
    CHECK(std::abs(td - 60e-3) <= k_dt + 1e-12);
    CHECK(objective(s, td) >= best - 1e-3);
    // Doubling out (7 frames), halving back, then the refinement on both
    // sides to ΔT_adj: about 3·log2(75) frames, against 75 at a fixed step.
    CHECK(settle_index(rd) <= 24);

    exact.policy = sehdr::tuner::PolicyKind::from_previous;
    auto fp = make_policy(exact, k_pixels, k_tmax, 0.0);
    const auto rf = run_loop(*fp, s, 120, 0, 0.0);
    REQUIRE(rf.decisions.back().phase == sehdr::tuner::Phase::locked);
    CHECK(std::abs(rf.decisions.back().next_t_adj_s - 60e-3) <= k_dt + 1e-12);
    CHECK(settle_index(rf) >= 75);  // one step per frame
}

TEST_CASE("min_gain: a flat optimum locks where J first comes within min_gain of it", "[tuner][search]")
{
    const Scene s = peak_scene(60.0);
    const double best = best_objective(s);
    for (const auto& n : k_search) {
        INFO(n);
        auto p = make_policy(cfg_for(n), k_pixels, k_tmax, 0.0);
        const auto r = run_loop(*p, s, 120, 0, 0.0);
        REQUIRE(r.decisions.back().phase == sehdr::tuner::Phase::locked);
        // Each accepted step gained more than 1e-3, the lock is within a few
        // min_gain of the peak (a bracket edge may sit up to a step away).
        CHECK(objective(s, r.decisions.back().next_t_adj_s) >= best - 5e-3);
    }
}

TEST_CASE("no limit cycle: with metric noise every search policy locks once and holds", "[tuner][search]")
{
    // Deterministic noise on both metrics, far below the restart thresholds
    // (k1 = 1.2, k2 = 0.8) but above the differences between neighbouring
    // probes near the optimum: a policy that re-searched on noise would cycle.
    for (const auto& n : k_search) {
        INFO(n);
        const Scene base = hump_scene(30.0);
        std::uint64_t state = 12345;
        Scene noisy = [&](double t) {
            auto m = base(t);
            state = state * 6364136223846793005ULL + 1442695040888963407ULL;
            const double u = static_cast<double>(state >> 11) / 9007199254740992.0 - 0.5;
            m.second += 2e-3 * u;
            m.first += static_cast<std::int64_t>(std::llround(20.0 * (u + 0.5)));
            return m;
        };
        auto p = make_policy(cfg_for(n), k_pixels, k_tmax, 0.0);
        const auto r = run_loop(*p, noisy, 400, 0, 0.0);
        int stops = 0, restarts = 0;
        for (const auto& d : r.decisions) stops += d.event == "stop", restarts += d.event == "restart";
        CHECK(stops == 1);
        CHECK(restarts == 0);
        CHECK(settle_index(r) < 60);
        CHECK(r.decisions.back().phase == sehdr::tuner::Phase::locked);
    }
}

TEST_CASE("illumination step: every policy restarts on the first frame after it and locks at "
          "the new optimum",
          "[tuner][search]")
{
    // Frames 0..59: optimum at 30 ms; from frame 60 on the scene is 3x brighter:
    // the old T_adj saturates 10 % of the frame and corr drops (restart), and
    // the new optimum is at 10 ms.
    for (const auto& n : k_search) {
        INFO(n);
        int frame = 0;
        const Scene before = hump_scene(30.0);
        Scene scene = [&](double t) {
            std::pair<std::int64_t, double> m;
            if (frame < 60) {
                m = before(t);
            } else {
                const double tm = t * 1e3;
                const double corr = 0.85 - 0.4 * std::pow(std::log(1.0 + tm) - std::log(11.0), 2.0);
                const double f = tm > 10.0 ? 0.10 * std::min(1.0, (tm - 10.0) / 5.0) : 0.0;
                m = {std::llround(f * k_pixels), corr};
            }
            ++frame;
            return m;
        };
        auto p = make_policy(cfg_for(n), k_pixels, k_tmax, 0.0);
        const auto r = run_loop(*p, scene, 140, 0, 0.0);
        REQUIRE(r.decisions[59].phase == sehdr::tuner::Phase::locked);
        CHECK(r.decisions[60].event == "restart");
        const double t = r.decisions.back().next_t_adj_s;
        CHECK(r.decisions.back().phase == sehdr::tuner::Phase::locked);
        CHECK(std::abs(t - 10e-3) <= 1.5e-3);
        int restarts = 0;
        for (const auto& d : r.decisions) restarts += d.event == "restart";
        CHECK(restarts == 1);
    }
}

TEST_CASE("replay: each policy's logged observations re-run through a fresh policy give the "
          "same decisions",
          "[tuner][search]")
{
    for (const auto& n : tuner_policy_names()) {
        INFO(n);
        int frame = 0;
        const Scene a = hump_scene(30.0), b = hump_scene(8.0);
        Scene scene = [&](double t) {
            auto m = frame < 50 ? a(t) : b(t);
            if (frame >= 50) m.first += k_pixels / 5, m.second *= 0.6;  // the step
            ++frame;
            return m;
        };
        const TunerConfig c = cfg_for(n);
        auto live = make_policy(c, k_pixels, k_tmax, 2e-3);
        // One frame of write delay and a duplicated frame: pending frames too.
        const auto rec = run_loop(*live, scene, 110, 1, 2e-3, {5, 70});
        const auto rep = replay(c, k_pixels, k_tmax, 2e-3, rec.observations);
        REQUIRE(rep.size() == rec.decisions.size());
        for (std::size_t i = 0; i < rep.size(); ++i) {
            INFO("decision " << i);
            sehdr::tuner::test::check_same_decision(rep[i], rec.decisions[i]);
        }
    }
}

TEST_CASE("T_max: probes never exceed it, and an optimum at T_max locks there", "[tuner][search]")
{
    // corr rises all the way: the best T_adj is T_max.
    const Scene rising = [](double t) { return std::pair<std::int64_t, double>{0, 0.5 + 3.0 * t}; };
    for (const auto& n : k_search) {
        INFO(n);
        TunerConfig c = cfg_for(n);
        c.delta_t_adj_s = 7e-3;  // T_max is not on the step lattice
        auto p = make_policy(c, k_pixels, k_tmax, 0.0);
        const auto r = run_loop(*p, rising, 80, 0, 0.0);
        for (const auto& d : r.decisions) CHECK(d.next_t_adj_s <= k_tmax);
        CHECK(r.decisions.back().phase == sehdr::tuner::Phase::locked);
        CHECK(r.decisions.back().next_t_adj_s == k_tmax);
    }
}

TEST_CASE("search policies: pending frames change nothing; the objective is corr - w*sat/N", "[tuner][search]")
{
    TunerConfig c = cfg_for("dynamic_step");
    c.sat_weight = 2.0;
    auto p = make_policy(c, k_pixels, k_tmax, 0.0);
    auto* sp = dynamic_cast<SearchPolicy*>(p.get());
    REQUIRE(sp != nullptr);
    CHECK(sp->objective(k_pixels / 4, 0.9) == Approx(0.9 - 0.5));
    CHECK(p->initial_command_s() == 0.0);
    const Decision d0 = p->observe({0, 0.0, 100, 0.5});
    CHECK(d0.event == "improve");
    CHECK(d0.next_t_adj_s == Approx(k_dt));
    // A frame still captured at 0 (late write) is pending: same command again.
    const Decision d1 = p->observe({1, 0.0, 0, 0.99});
    CHECK(d1.event == "pending");
    CHECK(d1.next_t_adj_s == d0.next_t_adj_s);
    CHECK(d1.prev_sat == 100);
}
