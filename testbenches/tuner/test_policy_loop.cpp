// Each search policy in the closed loop of the SystemC model: the T_adj it
// wrote is its own replay on the logged metrics (frames.csv), and it tunes
// the default scenario's room (window at 1.0 V Vmid) past the paper's lock.
#include "loop_support.hpp"

using namespace sehdr;
using namespace sehdr::testing;

namespace {

// The default scenario on a small array, 60 frames.
const std::string k_args = "--frames 60 --set array.width=80 --set array.height=60";

void check_replay(const std::string& policy)
{
    const auto rows = run_frames("loop-" + policy, k_args + " --set tuner.policy=" + policy);
    REQUIRE(rows.size() == 60);
    tuner::TunerConfig c;
    REQUIRE(tuner::from_name(policy, c.policy));
    const auto dec = tuner::replay(c, 80 * 60, 0.1, 0.0, observations(rows));
    int locks = 0, restarts = 0;
    for (std::size_t i = 0; i < rows.size(); ++i) {
        INFO("frame " << i);
        CHECK(rows[i].at("tuner_event") == dec[i].event);
        CHECK(rows[i].at("tuner_phase") == sehdr::tuner::name(dec[i].phase));
        CHECK(num(rows[i], "next_t_adj_s") == Approx(dec[i].next_t_adj_s).margin(1e-9));
        // No write delay by default: frame i+1 is captured with frame i's decision
        // (register resolution 1 ns).
        if (i + 1 < rows.size()) CHECK(num(rows[i + 1], "t_adj_s") == Approx(dec[i].next_t_adj_s).margin(1e-9));
        locks += dec[i].event == "stop";
        restarts += dec[i].event == "restart";
    }
    // It tuned away from global adaptation and locked once; at the lock the
    // window does not clip, so the room light step of frame 20 (×0.1) leaves
    // sat at 0 and corr above k2·prev_corr: no restart (measured: corr rises).
    CHECK(locks == 1);
    CHECK(restarts == 0);
    CHECK(rows.back().at("tuner_phase") == "locked");
    CHECK(num(rows.back(), "t_adj_s") > 0.0);
    CHECK(std::stoll(rows.back().at("sat_pixels")) == 0);
}

}  // namespace

TEST_CASE("closed loop: from_previous writes its own replay", "[loop][policy]") { check_replay("from_previous"); }

TEST_CASE("closed loop: dynamic_step writes its own replay", "[loop][policy]") { check_replay("dynamic_step"); }

TEST_CASE("closed loop: golden writes its own replay", "[loop][policy]") { check_replay("golden"); }
