// The default probes show what the paper's Figs. 2 and 3 show.
#include "cli_support.hpp"
#include "sc_test_support.hpp"
#include "vcd_reader.hpp"

#include <catch2/catch.hpp>

using namespace sehdr::testing;

namespace {
// On-intervals (ps) of a buffer within [t0, t1).
std::vector<std::pair<std::uint64_t, std::uint64_t>> on_intervals(const std::vector<VcdChange>& buf, std::uint64_t t0,
                                                                  std::uint64_t t1)
{
    std::vector<std::pair<std::uint64_t, std::uint64_t>> out;
    bool on = false;
    std::uint64_t since = t0;
    for (const auto& c : buf) {
        if (c.t < t0) {
            on = c.value == "1";
            continue;
        }
        if (c.t >= t1) break;
        const bool v = c.value == "1";
        if (v && !on) since = c.t;
        if (!v && on) out.emplace_back(since, c.t);
        on = v;
    }
    if (on) out.emplace_back(since, t1);
    return out;
}

double value_at(const std::vector<VcdChange>& s, std::uint64_t t)
{
    double v = 0;
    for (const auto& c : s) {
        if (c.t > t) break;
        v = std::strtod(c.value.c_str(), nullptr);
    }
    return v;
}
}  // namespace

TEST_CASE(
    "default probes: a dark pixel gains integration time, a mid pixel, a bright pixel whose gain falls pulse by pulse",
    "[cli][probes]")
{
    const auto dir = scratch_dir("default-probes");
    const auto r = run_cli("run --quiet --frames 9 --set output.plots=false --set output.png_every=0 --out " +
                           (dir / "out").string());
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    const auto vcd = read_vcd((dir / "out" / "sehdr.vcd").string());
    std::vector<std::uint64_t> starts;
    for (const auto& c : vcd.at("RST"))
        if (c.value == "0" && c.t > 0) starts.push_back(c.t);
    REQUIRE(starts.size() >= 9);
    const std::uint64_t t_max = 100'000'000'000ull;
    // Frame 0: global adaptation; frame 8: tuned at 4.8 ms (README figures).
    const auto g0 = starts[0], g1 = starts[0] + t_max, u0 = starts[8], u1 = starts[8] + t_max;
    const auto dark_g = on_intervals(vcd.at("chip.probe.dark.buf"), g0, g1);
    const auto dark_u = on_intervals(vcd.at("chip.probe.dark.buf"), u0, u1);
    REQUIRE(!dark_g.empty());
    REQUIRE(!dark_u.empty());
    const double tint_dark_g = double(dark_g.back().second - g0), tint_dark_u = double(dark_u.back().second - u0);
    CHECK(tint_dark_u > 1.2 * tint_dark_g);  // extra integration time
    // The bright pixel integrates in several intervals, each shorter than the one before.
    const auto br = on_intervals(vcd.at("chip.probe.bright.buf"), u0, u1);
    REQUIRE(br.size() >= 3);
    for (std::size_t i = 1; i < br.size(); ++i) CHECK(br[i].second - br[i].first < br[i - 1].second - br[i - 1].first);
    // Under global adaptation it is saturated (Vpx at the rail), tuned it is not.
    CHECK(value_at(vcd.at("chip.probe.bright.vpx"), g1) < 0.05);
    CHECK(value_at(vcd.at("chip.probe.bright.vpx"), u1) > 0.05);
    // Dark and mid are apart (not one on top of the other) in both frames.
    for (auto t : {g1, u1})
        CHECK(value_at(vcd.at("chip.probe.dark.vpx"), t) - value_at(vcd.at("chip.probe.mid.vpx"), t) > 0.2);
}
