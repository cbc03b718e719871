// The closed loop end to end through the real binary: the T_adj sequence is
// the flowchart replayed on the logged metrics, and a late register write
// applies one frame later without changing where the loop settles.
#include "cli_support.hpp"
#include "csv_reader.hpp"
#include "sc_test_support.hpp"
#include "tuner/policy.hpp"

#include <catch2/catch.hpp>

using namespace sehdr;
using namespace sehdr::testing;

namespace {

// A scene and design point where the paper flowchart takes several steps.
const std::string loop_cfg = "array: {width: 80, height: 60}\n"
                             "pixel: {v_mid: 1.0}\n"
                             "tuner: {policy: paper, sat_compare: non_strict}\n"
                             "run: {frames: 24}\n"
                             "output: {plots: false, png_every: 0}\n";

std::vector<CsvRow> run_loop(const std::string& name, const std::string& extra)
{
    const auto dir = scratch_dir(name);
    write_text(dir / "c.yaml", loop_cfg);
    const auto r =
        run_cli("run --quiet --config " + (dir / "c.yaml").string() + " --out " + (dir / "out").string() + " " + extra);
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    return read_csv((dir / "out" / "frames.csv").string());
}

tuner::TunerConfig paper_cfg()
{
    tuner::TunerConfig c;
    c.policy = sehdr::tuner::PolicyKind::paper;
    c.sat_compare = sehdr::tuner::Compare::non_strict;
    return c;
}

double num(const CsvRow& r, const char* k) { return std::stod(r.at(k)); }

}  // namespace

TEST_CASE("closed loop: captured T_adj sequence equals the flowchart replayed on the logged metrics", "[loop]")
{
    const auto rows = run_loop("loop-replay", "");
    REQUIRE(rows.size() == 24);
    std::vector<tuner::Observation> obs;
    obs.reserve(rows.size());
    for (const auto& r : rows)
        obs.push_back({std::stoll(r.at("frame")), num(r, "t_adj_s"), std::stoll(r.at("sat_pixels")), num(r, "corr")});
    const auto dec = tuner::replay(paper_cfg(), 80 * 60, 0.1, 0.0, obs);
    REQUIRE(dec.size() == rows.size());
    int improving = 0;
    for (std::size_t i = 0; i < rows.size(); ++i) {
        INFO("frame " << i);
        CHECK(rows[i].at("tuner_event") == dec[i].event);
        CHECK(num(rows[i], "next_t_adj_s") == Approx(dec[i].next_t_adj_s).margin(1e-12));
        // No delay by default: frame i+1 is captured with the value decided on frame i.
        if (i + 1 < rows.size()) CHECK(num(rows[i + 1], "t_adj_s") == Approx(dec[i].next_t_adj_s).margin(1e-12));
        improving += dec[i].event == "improve";
    }
    CHECK(improving >= 3);  // the loop really tuned
    CHECK(rows.back().at("tuner_phase") == "locked");
}

TEST_CASE("loop timing: a write later than the inter-frame gap applies one frame later, same settled T_adj", "[loop]")
{
    const auto fast = run_loop("loop-fast", "");
    // Gap between READ and the next RST is 10 ms; 30 ms of link latency puts
    // every T_adj write after the next frame's shadow latch.
    // Every step then takes two frames: twice the frames to settle.
    const auto slow = run_loop("loop-slow", "--set host_link.latency=30e-3 --frames 48");
    REQUIRE(slow.size() == 48);
    // Fast: decided on frame i -> captured by frame i+1.  Slow: by frame i+2.
    int delayed = 0;
    for (std::size_t i = 0; i + 2 < slow.size(); ++i) {
        INFO("frame " << i);
        CHECK(num(slow[i + 2], "t_adj_s") == Approx(num(slow[i], "next_t_adj_s")).margin(1e-12));
        delayed += num(slow[i + 1], "t_adj_s") != num(slow[i], "next_t_adj_s");
    }
    CHECK(delayed >= 2);
    // Frames captured with a stale T_adj are recognised, not mistaken for a failed step.
    int pending = 0;
    for (const auto& r : slow) pending += r.at("tuner_event") == "pending";
    CHECK(pending >= 2);
    CHECK(slow.back().at("tuner_phase") == "locked");
    CHECK(num(slow.back(), "t_adj_s") == Approx(num(fast.back(), "t_adj_s")).margin(1e-12));
}

TEST_CASE("default scenario: the loop tunes, locks, restarts when the room dims, and locks again", "[loop][golden]")
{
    const auto dir = scratch_dir("loop-default");
    const auto r = run_cli("run --quiet --out " + (dir / "out").string() +
                           " --set output.plots=false --set output.vcd= --set output.png_every=0");
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    const auto rows = read_csv((dir / "out" / "frames.csv").string());
    REQUIRE(rows.size() == 40);
    // Frame 0 is global adaptation; the first lock is reached by improving steps.
    CHECK(num(rows[0], "t_adj_s") == 0.0);
    int first_stop = -1, restart = -1, second_stop = -1;
    for (int i = 0; i < 40; ++i) {
        const auto& e = rows[i].at("tuner_event");
        if (e == "stop" && first_stop < 0)
            first_stop = i;
        else if (e == "restart")
            restart = i;
        else if (e == "stop" && restart >= 0)
            second_stop = i;
    }
    REQUIRE(first_stop > 3);  // several improving steps first
    REQUIRE(restart == 20);   // the room dims at frame 20
    REQUIRE(second_stop > restart);
    const auto& locked1 = rows[first_stop + 1];
    const auto& locked2 = rows.back();
    CHECK(locked1.at("tuner_phase") == "locked");
    CHECK(locked2.at("tuner_phase") == "locked");
    // Tuned frames beat global adaptation on both of the flowchart's criteria.
    CHECK(std::stoll(locked1.at("sat_pixels")) < std::stoll(rows[0].at("sat_pixels")));
    CHECK(num(locked1, "corr") > num(rows[0], "corr"));
    CHECK(num(rows[restart + 1], "t_adj_s") == 0.0);  // restart from global adaptation
    // Golden values of this scenario (README): 4.8 ms, then 5.6 ms.
    CHECK(num(locked1, "t_adj_s") == Approx(4.8e-3).margin(1e-12));
    CHECK(num(locked2, "t_adj_s") == Approx(5.6e-3).margin(1e-12));
}

TEST_CASE("memorial Fig. 5 scenario: the real scene tunes out of saturation and spreads its histogram",
          "[loop][shared]")
{
    SKIP_WITHOUT_SHARED();
    const auto dir = scratch_dir("loop-memorial-fig5");
    const auto r =
        run_cli("run --quiet --config stimuli/scenarios/memorial_fig5.yaml --frames 8 --out " + (dir / "out").string() +
                    " --set output.plots=false --set output.vcd= --set output.png_every=0",
                SEHDR_SOURCE_DIR);
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    const auto rows = read_csv((dir / "out" / "frames.csv").string());
    REQUIRE(rows.size() == 8);
    CHECK(num(rows[0], "t_adj_s") == 0.0);
    CHECK(std::stoll(rows[0].at("sat_pixels")) > 500);  // the glass saturates under global adaptation
    const auto& last = rows.back();
    CHECK(last.at("tuner_phase") == "locked");
    CHECK(num(last, "t_adj_s") > 0.0);  // it tuned, not locked at T_adj = 0
    CHECK(std::stoll(last.at("sat_pixels")) < std::stoll(rows[0].at("sat_pixels")) / 10);
    CHECK(num(last, "corr") > num(rows[0], "corr") + 0.1);
}
