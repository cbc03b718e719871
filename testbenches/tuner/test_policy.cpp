// Policy factory, the fixed policy, and replay.
#include "config/param_registry.hpp"
#include "tuner/policy.hpp"
#include "tuner_test_support.hpp"

#include <catch2/catch.hpp>

using namespace sehdr::tuner;
using Catch::Matchers::Contains;

namespace {
constexpr std::int64_t k_pixels = 320 * 240;
}

TEST_CASE("fixed: keeps the initial T_adj and reports phase fixed", "[tuner][policy]")
{
    TunerConfig c;
    c.policy = sehdr::tuner::PolicyKind::fixed;
    auto p = make_policy(c, k_pixels, 100e-3, 4.0e-3);
    CHECK(p->name() == "fixed");
    CHECK(p->initial_command_s() == 4.0e-3);
    for (std::int64_t sat : {0, 500, 76800}) {
        const Decision d = p->observe({1, 4.0e-3, sat, 0.5});
        CHECK(d.next_t_adj_s == 4.0e-3);
        CHECK(d.phase == sehdr::tuner::Phase::fixed);
        CHECK(d.event == "fixed");
        CHECK(d.t_prev_s == 4.0e-3);
        CHECK(d.prev_sat == sat);
        CHECK(d.prev_corr == 0.5);
    }
}

TEST_CASE("make_policy: builds the configured policy and validates first", "[tuner][policy]")
{
    CHECK(make_policy(TunerConfig{}, k_pixels, 100e-3, 0.0)->name() == "paper");
    TunerConfig bad;
    bad.k1 = 1.0;
    CHECK_THROWS_WITH(make_policy(bad, k_pixels, 100e-3, 0.0), Contains("tuner.k1"));
    TunerConfig unknown;
    unknown.policy = static_cast<sehdr::tuner::PolicyKind>(77);
    CHECK_THROWS_WITH(make_policy(unknown, k_pixels, 100e-3, 0.0), Contains("tuner.policy"));
    CHECK_THROWS_AS(make_policy(TunerConfig{}, 0, 100e-3, 0.0), std::invalid_argument);
    CHECK_THROWS_AS(make_policy(TunerConfig{}, k_pixels, 0.0, 0.0), std::invalid_argument);
}

TEST_CASE("replay equals observing the same log step by step", "[tuner][policy]")
{
    // A closed-loop log with a one-frame delay, a repeated frame and, later, an
    // illumination change (sat x4, corr x0.5) that restarts the search.
    const double dt = 800e-6;
    auto bright = sehdr::tuner::test::peaked_scene(dt, 7);
    int frame = 0;
    sehdr::tuner::test::Scene scene = [&](double t) {
        auto m = bright(t);
        if (frame >= 25) m.first *= 4, m.second *= 0.5;
        ++frame;
        return m;
    };
    TunerConfig c;
    auto live = make_policy(c, k_pixels, 100e-3, 0.0);
    const auto rec = sehdr::tuner::test::run_loop(*live, scene, 50, 1, 0.0, {5});
    const auto rep = replay(c, k_pixels, 100e-3, 0.0, rec.observations);
    REQUIRE(rep.size() == rec.decisions.size());
    int restarts = 0;
    for (std::size_t i = 0; i < rep.size(); ++i) {
        INFO("decision " << i);
        sehdr::tuner::test::check_same_decision(rep[i], rec.decisions[i]);
        restarts += rep[i].event == "restart";
    }
    CHECK(restarts == 1);
}
