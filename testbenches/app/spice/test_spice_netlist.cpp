// The netlist writer and the raw-file reader, without ngspice.
#include "app/spice_netlist.hpp"
#include "app/spice_raw.hpp"

#include <catch2/catch.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

using namespace sehdr::app;

namespace {
int count(const std::string& s, const std::regex& re)
{
    return int(std::distance(std::sregex_iterator(s.begin(), s.end(), re), std::sregex_iterator()));
}

SpiceWindow small_window(int w, int h)
{
    SpiceWindow sw;
    sw.width = w;
    sw.height = h;
    sw.i_px_a = cv::Mat_<double>(h, w);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) sw.i_px_a(y, x) = 1e-12 * (1 + x + 10 * y) + 1.234567890123e-16;
    sw.i_a_a = sw.i_px_a * 0.5;
    sw.c_a_f = cv::Mat_<double>(h, w, 20e-15);
    sw.vth_v = cv::Mat_<double>(h, w, 0.77);
    sw.c_px_f = 20e-15;
    sw.v_reset_v = 1.5;
    sw.r_right_ohm = cv::Mat_<double>(h, w - 1, 1e3);
    sw.r_down_ohm = cv::Mat_<double>(h - 1, w, 2e3);
    sw.rst.edges = {{0, true}, {1000000, false}};
    sw.gl_en.edges = {{5000000000, true}, {5010000000, false}};
    sw.t_stop_s = 0.01;
    return sw;
}
}  // namespace

std::vector<double> pwl_numbers(const std::string& pwl)
{
    std::vector<double> v;
    std::istringstream in(pwl.substr(4, pwl.size() - 5));
    for (double d; in >> d;) v.push_back(d);
    return v;
}

TEST_CASE("PWL control lines: ramps centred on the sequencer's edges, t = 0 edge is the initial level")
{
    ControlEdges rst;
    rst.edges = {{0, true}, {1000000, false}, {20000000000, true}};  // ps: 0, 1 us, 20 ms
    // RST rises at t = 0 (initial level 1); the edge at 20 ms lies after t_stop = 10 ms: dropped.
    auto v = pwl_numbers(pwl_source(rst, 1e-9, 0.01));
    REQUIRE(v.size() == 6);
    CHECK(v[0] == 0.0);
    CHECK(v[1] == 1.0);
    CHECK(v[2] == Approx(1e-6 - 0.5e-9).epsilon(1e-12));
    CHECK(v[3] == 1.0);
    CHECK(v[4] == Approx(1e-6 + 0.5e-9).epsilon(1e-12));
    CHECK(v[5] == 0.0);
    ControlEdges gl;
    gl.edges = {{5000000000, true}, {5000000000, true}, {5010000000, false}};  // a repeated level is no edge
    v = pwl_numbers(pwl_source(gl, 2e-9, 0.01));
    REQUIRE(v.size() == 10);
    CHECK(v[1] == 0.0);
    CHECK(v[2] == Approx(5e-3 - 1e-9).epsilon(1e-12));
    CHECK(v[4] == Approx(5e-3 + 1e-9).epsilon(1e-12));
    CHECK(v[5] == 1.0);
    CHECK(v[6] == Approx(5.01e-3 - 1e-9).epsilon(1e-12));
    CHECK(v[8] == Approx(5.01e-3 + 1e-9).epsilon(1e-12));
    CHECK(v[9] == 0.0);
    // Pulse area (the integral of the conductance) equals the sequencer's pulse width.
    CHECK(0.5 * (v[6] + v[8]) - 0.5 * (v[2] + v[4]) == Approx(10e-6).epsilon(1e-9));
}

TEST_CASE("Breakpoints: a grid of zero-volt PWL corners inside every GL_EN pulse, none outside")
{
    ControlEdges gl;
    // ps: pulses at 1.0-1.2 us and 5.0-5.2 us, and one that the analysis end (6.1 us) cuts.
    gl.edges = {{1000000, true},  {1200000, false}, {5000000, true},
                {5200000, false}, {6000000, true},  {7000000, false}};
    const auto v = pwl_numbers(breakpoint_source(gl, 4, 1e-9, 6.1e-6));
    REQUIRE(v.size() % 2 == 0);
    std::vector<double> t;
    for (std::size_t i = 0; i < v.size(); i += 2) {
        CHECK(v[i + 1] == 0.0);
        t.push_back(v[i]);
    }
    REQUIRE(t.size() == 1 + 3 + 3 + 3);
    CHECK(t[0] == 0.0);
    CHECK(t[1] == Approx(1.05e-6).epsilon(1e-12));
    CHECK(t[3] == Approx(1.15e-6).epsilon(1e-12));
    CHECK(t[4] == Approx(5.05e-6).epsilon(1e-12));
    CHECK(t[7] == Approx(6.025e-6).epsilon(1e-12));  // the cut pulse: its grid ends at t_stop
    for (std::size_t i = 1; i < t.size(); ++i) CHECK(t[i] > t[i - 1]);
    // GL_EN never high (local adaptation): no breakpoints.
    CHECK(breakpoint_source(ControlEdges{}, 50, 1e-9, 1e-3) == "PWL(0 0)");
}

TEST_CASE("Netlist: one pixel per node, switches to the 4 neighbours, the model's values at full precision")
{
    const int w = 4, h = 3;
    SpiceWindow sw = small_window(w, h);
    SpiceNumerics n;
    n.max_step_s = 1e-6;
    n.out_step_s = 5e-6;
    const std::string net = array_netlist(sw, n, "cells/my.lib", "out.raw");
    CHECK(net.find(".include \"cells/my.lib\"") != std::string::npos);
    CHECK(count(net, std::regex(R"(\nXp_\d+_\d+ )")) == w * h);
    CHECK(count(net, std::regex(R"(\nXsr_\d+_\d+ )")) == (w - 1) * h);
    CHECK(count(net, std::regex(R"(\nXsd_\d+_\d+ )")) == w * (h - 1));
    // Full precision: the photocurrent of (3, 2) survives a round trip through the text.
    const double i32 = sw.i_px_a(2, 3);
    std::smatch m;
    REQUIRE(std::regex_search(net, m, std::regex(R"(Xp_3_2 [^\n]* ipx=(\S+))")));
    CHECK(std::stod(m[1].str()) == i32);
    REQUIRE(std::regex_search(net, m, std::regex(R"(Xp_3_2 [^\n]* ia=(\S+))")));
    CHECK(std::stod(m[1].str()) == sw.i_a_a(2, 3));
    // No R_off: open switches do not conduct.
    CHECK(count(net, std::regex(R"(g_off=0\n)")) == (w - 1) * h + w * (h - 1));
    CHECK(net.find("r_on=1000 ") != std::string::npos);
    CHECK(net.find("r_on=2000 ") != std::string::npos);
    // The analysis: interpolated output grid, maximum step, uic, raw file written at the end.
    REQUIRE(std::regex_search(net, m, std::regex(R"(\.tran (\S+) (\S+) 0 (\S+) uic)")));
    CHECK(std::stod(m[1].str()) == 5e-6);
    CHECK(std::stod(m[2].str()) == 0.01);
    CHECK(std::stod(m[3].str()) == 1e-6);
    CHECK(net.find("write out.raw") != std::string::npos);
    CHECK(net.find("method=gear") != std::string::npos);
    // Every node starts at Vrst with its buffer on.
    CHECK(count(net, std::regex(R"(\.ic v\(va_\d+_\d+\)=1\.5 v\(vpx_\d+_\d+\)=1\.5 v\(en_\d+_\d+\)=1 )")) == w * h);
}

TEST_CASE("Netlist: a finite R_off becomes the open conductance of every switch")
{
    SpiceWindow sw = small_window(3, 3);
    sw.r_off_ohm = 1e12;
    SpiceNumerics n;
    n.max_step_s = 1e-6;
    n.out_step_s = 5e-6;
    const std::string net = array_netlist(sw, n, "x.lib", "o.raw");
    std::smatch m;
    REQUIRE(std::regex_search(net, m, std::regex(R"(Xsr_0_0 [^\n]* g_off=(\S+))")));
    CHECK(std::stod(m[1].str()) == 1e-12);
    CHECK(count(net, std::regex(R"(g_off=0\n)")) == 0);
}

TEST_CASE("Cell library: rails, reset, comparator with hysteresis and lag, on-time integrator")
{
    SpiceNumerics n;
    const std::string lib = cell_library(n);
    CHECK(lib.find(".subckt sehdr_pixel va vpx en ton rst ") != std::string::npos);
    CHECK(lib.find(".subckt sehdr_switch a b gl ") != std::string::npos);
    CHECK(lib.find("/ 0.0001))") != std::string::npos);  // rail clamp width
    // Hysteresis as a set/reset latch: set above vth + hys/2, reset below vth - hys/2, held between
    // (no threshold fed back from the state, so every time step has a single solution).
    CHECK(lib.find("min(1, max(0, (V(va) - {vth} - 0.5 * {hys}) / 5.0000000000000002e-05)) * (1 - V(st))") !=
          std::string::npos);
    CHECK(lib.find("min(1, max(0, ({vth} - 0.5 * {hys} - V(va)) / 5.0000000000000002e-05)) * V(st))") !=
          std::string::npos);
    CHECK(lib.find("V(st) - 0.5") == std::string::npos);
    CHECK(lib.find("Clag en 0 {max(tau - 1e-10, 1e-12) / 1e3}") != std::string::npos);
}

TEST_CASE("Raw reader: binary real data by name, truncated files are errors")
{
    const auto dir = std::filesystem::temp_directory_path() / "sehdr_test_raw";
    std::filesystem::create_directories(dir);
    const auto p = dir / "t.raw";
    {
        std::ofstream f(p, std::ios::binary);
        f << "Title: t\nDate: x\nPlotname: Transient Analysis\nFlags: real\nNo. Variables: 3\nNo. Points: 2\n"
             "Variables:\n\t0\ttime\ttime\n\t1\tv(va_0_0)\tvoltage\n\t2\tv(gl)\tvoltage\nBinary:\n";
        const double d[] = {0.0, 1.5, 0.0, 1e-3, 1.25, 1.0};
        f.write(reinterpret_cast<const char*>(d), sizeof d);
    }
    const RawData r = read_raw_file(p);
    REQUIRE(r.points() == 2);
    CHECK(r.at("time")[1] == 1e-3);
    CHECK(r.at("va_0_0")[1] == 1.25);
    CHECK(r.at("V(GL)")[1] == 1.0);
    CHECK_THROWS(r.at("vpx_0_0"));
    std::filesystem::resize_file(p, std::filesystem::file_size(p) - 8);
    CHECK_THROWS_WITH(read_raw_file(p), Catch::Contains("truncated"));
    std::filesystem::remove_all(dir);
}
