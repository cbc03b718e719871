// `sehdr spice` against ngspice, as a user runs it.  Every case uses short
// frames (1-2 ms, a few pulses) so that all of them together stay within a few
// minutes of ngspice on a loaded 2-core machine; they are skipped, saying so,
// when ngspice is not installed.
#include "cli_support.hpp"
#include "sc_test_support.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

namespace fs = std::filesystem;
using sehdr::testing::run_cli;

namespace {

bool have_ngspice()
{
    const char* path = std::getenv("PATH");
    std::stringstream ss(path ? path : "");
    for (std::string d; std::getline(ss, d, ':');)
        if (!d.empty() && fs::exists(fs::path(d) / "ngspice")) return true;
    return false;
}

#define REQUIRE_NGSPICE()                                                                                              \
    do {                                                                                                               \
        if (!have_ngspice()) {                                                                                         \
            WARN("ngspice is not installed (Debian package ngspice): SPICE case skipped");                             \
            return;                                                                                                    \
        }                                                                                                              \
    } while (0)

fs::path fresh_dir(const std::string& name)
{
    // Per process: several checkouts may run these cases on one machine at once.
    fs::path d = fs::temp_directory_path() / ("sehdr_spice_" + name + "_" + std::to_string(::getpid()));
    fs::remove_all(d);
    return sehdr::testing::remove_on_success(d);
}

// The embedded default scenario (room with a bright window) on short frames:
// the window at x >= 184, y >= 32 is about 1000x brighter than the room there.
std::string num(double v)
{
    std::ostringstream o;
    o.precision(12);
    o << v;
    return o.str();
}

// Short frames keep ngspice fast.  The configured sensor's timeline must still read all its rows
// within the frame period (t_row = 1 us); the host link is checked on the simulated window only,
// so its default (1 ms latency, 35 MB/s) stays.
std::string fast(double t_max, double t_adj, double pulse)
{
    return "--quiet --set tuner.policy=fixed --set scene.mean_photocurrent=5e-11 --set sequencer.t_row=1e-6"
           " --set sequencer.t_max=" +
           num(t_max) + " --set sequencer.frame_period=" + num(t_max + 1e-3) + " --set sequencer.t_adj=" + num(t_adj) +
           " --set switches.pulse_width=" + num(pulse);
}

nlohmann::json read_json(const fs::path& p)
{
    std::ifstream f(p);
    REQUIRE(f);
    return nlohmann::json::parse(f);
}

struct Final {
    int x, y;
    double vpx, va, t_int;
};

std::vector<Final> read_final(const fs::path& p)
{
    std::ifstream f(p);
    std::string line;
    REQUIRE(std::getline(f, line));
    CHECK(line.rfind("x,y,vpx,va", 0) == 0);
    std::vector<Final> out;
    while (std::getline(f, line)) {
        Final r{};
        char c;
        std::istringstream in(line);
        in >> r.x >> c >> r.y >> c >> r.vpx >> c >> r.va >> c >> r.t_int;
        out.push_back(r);
    }
    return out;
}

std::string read_text(const fs::path& p)
{
    std::ifstream f(p);
    return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

int rising_edges(const std::string& pwl)
{
    std::istringstream in(pwl);
    double t, v, prev = -1;
    int n = 0;
    while (in >> t >> v) {
        if (prev == 0 && v == 1) ++n;
        prev = v;
    }
    return n;
}

std::string pwl_of(const std::string& net, const std::string& src)
{
    std::smatch m;
    REQUIRE(std::regex_search(net, m, std::regex(src + R"( \S+ 0 PWL\(([^)]*)\))")));
    return m[1].str();
}

// The checks every comparison must pass.
void check_agreement(const fs::path& out, int w, int h, double dv_max, double dt_max)
{
    const auto j = read_json(out / "spice_compare.json");
    INFO(j.dump(1));
    CHECK(j["pixels"].get<int>() == w * h);
    CHECK(j["max_abs_dvpx_v"].get<double>() < dv_max);
    CHECK(j["max_abs_dva_v"].get<double>() < dv_max);
    CHECK(j["max_abs_dt_int_s"].get<double>() < dt_max);
    // Buffer transitions event by event: the same sequence in both, each within dt_max.
    const auto& ev = j["buffer_events"];
    if (ev["compared"].get<bool>()) {
        CHECK(ev["pixels_with_different_transitions"].get<int>() == 0);
        CHECK(ev["model_transitions"].get<int>() == ev["spice_transitions"].get<int>());
        CHECK(ev["paired_transitions"].get<int>() == ev["model_transitions"].get<int>());
        CHECK(ev["max_abs_dt_s"].get<double>() < dt_max);
        CHECK(fs::exists(out / "buffer_events.csv"));
    }
    CHECK(j["ngspice_wall_s"].get<double>() > 0);
    CHECK(j["model_wall_s"].get<double>() > 0);
    CHECK(read_final(out / "spice_final.csv").size() == std::size_t(w * h));
    CHECK(read_final(out / "model_final.csv").size() == std::size_t(w * h));
    std::ifstream f(out / "window_i_px.csv");
    int lines = 0;
    for (std::string line; std::getline(f, line); ++lines) CHECK(std::count(line.begin(), line.end(), ',') == w - 1);
    CHECK(lines == h);
    CHECK(fs::exists(out / "array.cir"));
    CHECK(fs::exists(out / "sehdr_cells.lib"));
    CHECK(fs::exists(out / "spice_probes.csv"));
    CHECK(fs::exists(out / "model_probes.csv"));
}

}  // namespace

TEST_CASE("spice: ideal switches on an 8x8 HDR window agree within 0.1 mV")
{
    REQUIRE_NGSPICE();
    const fs::path out = fresh_dir("ideal8");
    const auto r = run_cli("spice --window 180,28,8,8 --out " + out.string() + " " + fast(2e-3, 5e-4, 10e-6));
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    check_agreement(out, 8, 8, 1e-4, 2e-6);
    // The window exercises the physics: bright pixels clip their Va at the rail and stop early,
    // dark ones lose little.
    const auto m = read_final(out / "model_final.csv");
    int clipped = 0, dark = 0;
    for (const auto& p : m) {
        clipped += p.va < 1e-6;
        dark += p.vpx > 1.3;
    }
    CHECK(clipped >= 8);
    CHECK(dark >= 8);
    // GL_EN: the sequencer's three pulses (0.5, 1.0, 1.5 ms), RST from the timeline.
    const std::string net = read_text(out / "array.cir");
    CHECK(rising_edges(pwl_of(net, "Vgl")) == 3);
    CHECK(pwl_of(net, "Vrst").rfind("0 1 ", 0) == 0);
    const auto j = read_json(out / "spice_compare.json");
    CHECK(j["switches"]["model"] == "ideal");
    CHECK(j["switches"]["residual_after_pulse"].get<double>() < 1e-12);
    CHECK(j["buffer_events"]["model_transitions"].get<int>() >= 16);  // at least the window pixels' falls
}

TEST_CASE("spice: ideal switches on a 16x16 HDR window agree within 0.1 mV")
{
    REQUIRE_NGSPICE();
    const fs::path out = fresh_dir("ideal16");
    // 4 bright pixels in the corner: ngspice's cost grows with the number of distinct events
    // (66 s of ngspice CPU; 158 s with 16 bright pixels).
    const auto r = run_cli("spice --window 170,18,16,16 --out " + out.string() + " " + fast(3e-4, 1e-4, 10e-6));
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    check_agreement(out, 16, 16, 1e-4, 2e-6);
}

TEST_CASE("spice: finite R_on, pulses too short for full redistribution: the exact RC solution against ngspice")
{
    REQUIRE_NGSPICE();
    const fs::path out = fresh_dir("rc");
    // R_on C_a = 20 ns: the slowest mode of 8x8 (131 ns) survives a 200 ns pulse by about e^-1.5.
    // A room window (25-250 V/s, Va spread ~0.2 V before each pulse) with no node at the rail:
    // the model's RC solution is exact there; see docs/models/spice.md for clipped nodes.
    const auto r = run_cli("spice --window 170,20,8,8 --out " + out.string() + " " + fast(1e-3, 2.5e-4, 200e-9) +
                           " --set switches.model=rc --set switches.r_on=1e6");
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    const auto j = read_json(out / "spice_compare.json");
    CHECK(j["switches"]["model"] == "rc");
    CHECK(j["switches"]["r_on_ohm"].get<double>() == 1e6);
    CHECK(j["switches"]["residual_after_pulse"].get<double>() > 0.1);
    // Measured: Vpx within 0.1 uV, Va within 1.5 uV (0.22 mV before ngspice had breakpoints inside
    // the pulses: its step control let the redistribution transients go under-resolved).
    check_agreement(out, 8, 8, 1e-5, 2e-6);
    CHECK(j["numerics"]["breakpoints_per_pulse"].get<int>() == 50);
    // Not a trivial case: the window's Va differ at the end.
    const auto m = read_final(out / "model_final.csv");
    double lo = 9, hi = -9;
    for (const auto& p : m) lo = std::min(lo, p.va), hi = std::max(hi, p.va);
    CHECK(hi - lo > 0.01);
}

TEST_CASE("spice: finite R_off: the off-leakage solver between pulses against ngspice")
{
    REQUIRE_NGSPICE();
    const fs::path out = fresh_dir("roff");
    // A 6x6 HDR window with R_off*C_a = 0.1 ms against T_adj = 0.25 ms: between pulses every dark
    // node leaks into its brighter neighbours; ngspice moves Vpx by 106 mV against R_off = inf here.
    const auto r = run_cli("spice --window 182,30,6,6 --out " + out.string() + " " + fast(1e-3, 2.5e-4, 10e-6) +
                           " --set switches.r_off=5e9");
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    const auto j = read_json(out / "spice_compare.json");
    INFO(j.dump(1));
    CHECK(j["r_off"]["r_off_ohm"].get<double>() == 5e9);
    CHECK(read_text(out / "array.cir").find("g_off=2.0000000000000001e-10") != std::string::npos);  // 1/R_off
    // The figure of docs/models/switch_off_leakage.md (section 5): Vpx and Va within 0.5 mV, integration
    // times and every buffer transition within 1 us (measured 0.17 mV, 1e-4 mV, 10 ns, 10 ns).  Between
    // pulses the probes follow the solver's own trajectory (section 4), so their buffer edges are compared.
    CHECK(j["pixels"].get<int>() == 36);
    check_agreement(out, 6, 6, 0.5e-3, 1e-6);
    const auto& ev = j["buffer_events"];
    REQUIRE(ev["compared"].get<bool>());
    CHECK(ev["paired_transitions"].get<int>() >= 36);  // every pixel's buffer falls at least once
    // Most of them between pulses, where the leakage moves them (the first pulse is at 0.25 ms).
    std::ifstream f(out / "buffer_events.csv");
    std::string line;
    std::getline(f, line);
    int between = 0;
    const double t_reset = 1e-6, t_adj = 2.5e-4, pw = 10e-6;
    while (std::getline(f, line)) {
        std::istringstream ls(line);
        std::string cell;
        for (int c = 0; c < 5; ++c) std::getline(ls, cell, ',');
        const double ph = std::fmod(std::stod(cell) - t_reset, t_adj);
        between += ph > pw + 1e-9 && ph < t_adj - 1e-9;
    }
    CHECK(between >= 20);
}

TEST_CASE("spice: buffer offset and delay")
{
    REQUIRE_NGSPICE();
    const fs::path out = fresh_dir("buffers");
    const auto r = run_cli("spice --window 180,28,8,8 --out " + out.string() + " " + fast(1e-3, 2.5e-4, 10e-6) +
                           " --set buffers.offset=0.02 --set buffers.delay=1e-6");
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    const std::string net = read_text(out / "array.cir");
    CHECK(net.find(" vth=1.02 hys=0 tau=9.9999999999999995e-07 ") != std::string::npos);
    check_agreement(out, 8, 8, 1e-4, 2e-6);
    // With a delay the probes' buffer outputs are not the delayed crossings: not compared, and said so.
    const auto ev = read_json(out / "spice_compare.json")["buffer_events"];
    CHECK_FALSE(ev["compared"].get<bool>());
    CHECK(ev["reason"].get<std::string>().find("buffers.delay") != std::string::npos);
}

TEST_CASE("spice: buffer hysteresis with re-arming at the pulses")
{
    REQUIRE_NGSPICE();
    const fs::path out = fresh_dir("hysteresis");
    // Thresholds 0.975 / 1.025 V.  The bright pixels (25-30 000 V/s) fall below 0.975 V within 21 us,
    // clip at the Va rail, and the first pulse's mean (1.07 V) re-arms them; the common node then
    // stays inside the band through the pulse, so every buffer must hold its state there.
    const auto r = run_cli("spice --window 180,28,8,8 --out " + out.string() + " " + fast(2e-3, 5e-4, 10e-6) +
                           " --set buffers.hysteresis=0.05");
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    CHECK(read_text(out / "array.cir").find(" vth=1 hys=0.050000000000000003 ") != std::string::npos);
    // Measured: 52 uV / 12 uV / 35 ns (a latch that leaked or flipped inside the band gave 62 mV).
    check_agreement(out, 8, 8, 1e-4, 2e-7);
    // Every buffer falls once before the first pulse; the re-armed ones fall again.
    CHECK(read_json(out / "spice_compare.json")["buffer_events"]["model_transitions"].get<int>() > 64 + 8);
    // The re-arming is exercised: a bright pixel integrates for its first fall (0.525 V at its own
    // slew) plus the whole pulse, and more.
    std::ifstream f(out / "window_i_px.csv");
    std::vector<double> ipx;
    for (std::string cell; std::getline(f, cell, (ipx.size() % 8 == 7) ? '\n' : ',');) ipx.push_back(std::stod(cell));
    REQUIRE(ipx.size() == 64);
    int rearmed = 0;
    for (const auto& p : read_final(out / "model_final.csv")) {
        const double slew = ipx[std::size_t(p.y) * 8 + std::size_t(p.x)] / 20e-15;
        if (slew > 1e4) rearmed += p.t_int > 0.525 / slew + 10e-6;
    }
    CHECK(rearmed >= 8);
}

TEST_CASE("spice: T_adj = 0 holds GL_EN high through the frame (two frames)")
{
    REQUIRE_NGSPICE();
    const fs::path out = fresh_dir("global");
    const auto r = run_cli("spice --window 180,28,8,8 --frames 2 --out " + out.string() + " " + fast(1e-3, 0, 10e-6));
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    const std::string net = read_text(out / "array.cir");
    // One rising edge per frame, at the end of RST; two RST pulses.
    CHECK(rising_edges(pwl_of(net, "Vgl")) == 2);
    CHECK(rising_edges(pwl_of(net, "Vrst")) == 1);  // the first is the initial level
    const auto j = read_json(out / "spice_compare.json");
    CHECK(j["frames"].get<int>() == 2);
    CHECK(j["t_stop_s"].get<double>() == Approx(2e-3 + 1e-6 + 1e-3).epsilon(1e-9));
    check_agreement(out, 8, 8, 1e-4, 2e-6);
    // Global adaptation: every pixel of the window stopped when the common Va crossed the threshold.
    const auto m = read_final(out / "model_final.csv");
    std::set<double> tints;
    for (const auto& p : m) tints.insert(std::round(p.t_int * 1e9));
    CHECK(tints.size() == 1);
}

TEST_CASE("spice: noise and mismatch: dark currents, per-pixel thresholds and C_a, temporal noise off")
{
    REQUIRE_NGSPICE();
    const fs::path out = fresh_dir("noise");
    const auto r = run_cli("spice --window 182,30,6,6 --out " + out.string() + " " + fast(1e-3, 2.5e-4, 10e-6) +
                           " --set noise.enabled=true --set mismatch.enabled=true --set mismatch.threshold_sigma=0.01");
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    const auto j = read_json(out / "spice_compare.json");
    REQUIRE(j["notes"].size() == 1);
    CHECK(j["notes"][0].get<std::string>().find("temporal noise") != std::string::npos);
    const std::string net = read_text(out / "array.cir");
    std::set<std::string> vths, cas;
    const std::regex re(R"(Xp_\S+ [^\n]* ca=(\S+) vth=(\S+))");
    for (auto it = std::sregex_iterator(net.begin(), net.end(), re); it != std::sregex_iterator(); ++it) {
        cas.insert((*it)[1].str());
        vths.insert((*it)[2].str());
    }
    CHECK(vths.size() == 36);
    CHECK(cas.size() == 36);
    check_agreement(out, 6, 6, 1e-4, 2e-6);
}

TEST_CASE("spice: the .include hook runs the same comparison on a replaced cell")
{
    REQUIRE_NGSPICE();
    const fs::path base = fresh_dir("cells_base"), mod = fresh_dir("cells_mod");
    const std::string opts = fast(1e-3, 2.5e-4, 10e-6);
    auto r = run_cli("spice --window 176,24,4,4 --out " + base.string() + " " + opts);
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    // A designer's pixel with twice the large-node capacitance: Vpx falls half as far.
    std::string lib = read_text(base / "sehdr_cells.lib");
    const std::string from = "Cpx vpx 0 {cpx}";
    REQUIRE(lib.find(from) != std::string::npos);
    lib.replace(lib.find(from), from.size(), "Cpx vpx 0 {2 * cpx}");
    const fs::path cells =
        fs::temp_directory_path() / ("sehdr_spice_double_cpx_" + std::to_string(::getpid()) + ".lib");
    sehdr::testing::remove_on_success(cells);
    sehdr::testing::write_text(cells, lib);
    r = run_cli("spice --window 176,24,4,4 --cells " + cells.string() + " --out " + mod.string() + " " + opts);
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    CHECK(read_json(mod / "spice_compare.json")["cells"] == cells.string());
    const auto a = read_final(base / "spice_final.csv"), b = read_final(mod / "spice_final.csv");
    REQUIRE(a.size() == b.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
        CHECK(b[i].va == Approx(a[i].va).margin(1e-6));  // the small node does not see C_px
        CHECK(1.5 - b[i].vpx == Approx(0.5 * (1.5 - a[i].vpx)).margin(2e-6));
    }
    CHECK(read_json(mod / "spice_compare.json")["max_abs_dvpx_v"].get<double>() > 1e-3);
    fs::remove(cells);
}

TEST_CASE("spice: bad input is exit 2 with one message and nothing written")
{
    const fs::path out = fresh_dir("bad");
    struct Case {
        std::string args, message;
    } cases[] = {
        {"--window 316,0,8,8", "does not fit"},
        {"--window 1,2,3", "expected X,Y,W,H"},
        {"--window 0,0,0,4", "W and H >= 1"},
        {"--window 0,0,65,65", "at most 4096"},
        {"--window 0,0,4,4 --frames 0", "--frames 0"},
        {"--window 0,0,4,4 --set switches.charge_injection.enabled=true", "charge injection"},
        {"--window 0,0,4,4 --cells /nonexistent/cells.lib", "--cells /nonexistent/cells.lib"},
        {"--window 0,0,4,4 --set pixel.v_mdi=1", "pixel.v_mdi"},
        // The host link is checked on what is simulated: the window's 32-byte frames at 100 B/s.
        {"--window 0,0,4,4 --set host_link.bandwidth=100", "the simulated 4x4 window: host_link.bandwidth"},
    };
    for (const auto& c : cases) {
        const auto r = run_cli("spice --quiet --out " + out.string() + " " + c.args);
        INFO(c.args << "\n" << r.output);
        CHECK(r.exit_code == 2);
        CHECK(r.output.find(c.message) != std::string::npos);
        CHECK(!fs::exists(out));
    }
}
