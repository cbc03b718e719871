// Waveforms: control edges on the exact tick, probes' exact crossings.
#include "system_harness.hpp"
#include "vcd_reader.hpp"

#include <catch2/catch.hpp>

using namespace sehdr;
using namespace sehdr::testing;

TEST_CASE("VCD: GL_EN rises at k*T_adj after integration start, to the picosecond", "[system][vcd]")
{
    auto cfg = test_config(24, 16);
    cfg.core.sequencer.t_adj_s = 1.3e-3;
    cfg.core.switches.pulse_width_s = 2e-6;
    const auto run = run_system(cfg, random_plane(24, 16, 1e-13, 2.0, 6), 2, "sehdr_test_gl_en");
    const auto vcd = read_vcd(run.vcd.string());
    REQUIRE(vcd.count("GL_EN"));
    REQUIRE(vcd.count("RST"));
    // Integration starts at each RST falling edge.
    std::vector<std::uint64_t> starts;
    for (const auto& c : vcd.at("RST"))
        if (c.value == "0" && c.t > 0) starts.push_back(c.t);
    REQUIRE(starts.size() >= 2);
    const std::uint64_t t_adj_ps = 1'300'000'000, pw_ps = 2'000'000, t_max_ps = 100'000'000'000;
    std::vector<std::uint64_t> rises, falls;
    for (const auto& c : vcd.at("GL_EN"))
        if (c.t > 0) (c.value == "1" ? rises : falls).push_back(c.t);  // t = 0: initial values
    std::vector<std::uint64_t> want_r, want_f;
    for (std::size_t f = 0; f < 2; ++f)
        for (std::uint64_t k = 1; k * t_adj_ps < t_max_ps; ++k) {
            want_r.push_back(starts[f] + k * t_adj_ps);
            want_f.push_back(starts[f] + k * t_adj_ps + pw_ps);
        }
    REQUIRE(rises.size() >= want_r.size());
    for (std::size_t i = 0; i < want_r.size(); ++i) {
        CHECK(rises[i] == want_r[i]);
        CHECK(falls[i] == want_f[i]);
    }
    CHECK(starts[1] - starts[0] == 110'000'000'000ull);  // frame period
}

TEST_CASE("VCD: a probe's buffer falls at its exact crossing time and its Vpx ends on the plane", "[system][vcd]")
{
    auto cfg = test_config(20, 10);
    cfg.core.sequencer.t_adj_s = 0.25;  // no pulse: crossing at (Vrst - Vmid)/a
    auto I = random_plane(20, 10, 1e-13, 1.0, 7);
    I(3, 4) = 2.345e-13;
    const auto run = run_system(cfg, I, 1, "sehdr_test_probe", {{4, 3}});
    const auto vcd = read_vcd(run.vcd.string());
    REQUIRE(vcd.count("chip.probe.p0.buf"));
    std::uint64_t t0 = 0;
    for (const auto& c : vcd.at("RST"))
        if (c.value == "0" && c.t > 0) {
            t0 = c.t;
            break;
        }
    const double a = 2.345e-13 / (cfg.core.pixel.m * cfg.core.pixel.c_a_f);
    const double t_cross_ps = (cfg.core.pixel.v_reset_v - cfg.core.pixel.v_mid_v) / a * 1e12;
    std::uint64_t fall = 0;
    for (const auto& c : vcd.at("chip.probe.p0.buf"))
        if (c.value == "0") {
            fall = c.t;
            break;
        }
    REQUIRE(fall > 0);
    CHECK(double(fall - t0) >= t_cross_ps);
    CHECK(double(fall - t0) - t_cross_ps <= 1.0);  // rounded up to the 1 ps resolution
    REQUIRE(run.probes.size() == 1);
    CHECK(run.probes[0].final_vpx_v == Approx(run.frames[0].vpx_v(3, 4)).margin(1e-12));
    // The display-rate samples plus breakpoints put Vpx's knee in the trace.
    const auto& vpx = vcd.at("chip.probe.p0.vpx");
    bool knee = false;
    for (const auto& c : vpx) knee |= c.t == fall;
    CHECK(knee);
}
