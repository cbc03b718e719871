// scripts/plot_run.py reads the VCD in one streaming pass that keeps only the
// windows it plots (frame 0 and the converged frame) and stops after the last
// one: its memory does not grow with the run's length.  Checked on a
// hand-written VCD whose values are known, with text after the last window that
// would fail to parse if it were read.
#include "app/subprocess.hpp"
#include "cli_support.hpp"
#include "sc_test_support.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <string>

using namespace sehdr::testing;

namespace {

// Two signals as SystemC writes them (top scope "SystemC" dropped from the names).
const std::string kHeader = "$timescale 1 ps $end\n"
                            "$scope module SystemC $end\n"
                            "$var wire 1 a RST $end\n"
                            "$scope module chip $end\n$scope module probe $end\n$scope module dark $end\n"
                            "$var real 1 b va $end\n"
                            "$upscope $end\n$upscope $end\n$upscope $end\n$upscope $end\n"
                            "$enddefinitions $end\n";

// Frame 0 starts at 2000 ps (RST falls after a change of va at the same time), frame 1 at 5000 ps.
const std::string kBody = "0a\nr0.5 b\n"  // initial values, before the first timestamp
                          "#1000\n1a\nr1.5 b\n"
                          "#2000\nr1.4 b\n0a\n"
                          "#2500\nr1.0 b\n#3000\nr0.9 b\n#3500\nr0.8 b\n"
                          "#4000\n1a\n#5000\n0a\n#5600\nr0.7 b\n";

// Prints {frame: {signal: window points}} for the given frames and T_max = 1000 ps.
nlohmann::json windows(const std::filesystem::path& dir, const std::string& vcd_text, const std::string& frames)
{
    const auto vcd = dir / "run.vcd";
    write_text(vcd, vcd_text);
    const std::string code = "import json, sys\n"
                             "sys.path.insert(0, sys.argv[1])\n"
                             "import plot_run as p\n"
                             "names, wins = p.read_vcd_windows(sys.argv[2], json.loads(sys.argv[3]), 1000)\n"
                             "print(json.dumps({str(k): {n: p.window((w[0], w[1], w[2]), n) for n in sorted(names)}"
                             " for k, w in wins.items()}))\n";
    sehdr::app::SpawnOptions opt;
    opt.stdout_file = dir / "out.json";
    opt.stderr_file = dir / "err.log";
    const auto r = sehdr::app::run_process(
        {"/usr/bin/python3", "-c", code, std::string(SEHDR_SOURCE_DIR) + "/scripts", vcd.string(), frames}, opt);
    std::ifstream err(dir / "err.log");
    INFO(std::string((std::istreambuf_iterator<char>(err)), {}));
    REQUIRE(r.ok());
    std::ifstream out(dir / "out.json");
    return nlohmann::json::parse(std::string((std::istreambuf_iterator<char>(out)), {}));
}

using Pts = std::vector<std::pair<long long, double>>;
Pts pts(const nlohmann::json& j)
{
    Pts p;
    for (const auto& e : j) p.emplace_back(e[0].get<long long>(), e[1].get<double>());
    return p;
}

}  // namespace

TEST_CASE("plot_run.py: the VCD windows of the plotted frames, held values included, and no read past them",
          "[cli][plots]")
{
    if (!std::filesystem::exists("/usr/bin/python3")) {
        WARN("SKIPPED: /usr/bin/python3 is absent");
        return;
    }
    const auto dir = scratch_dir("plot-vcd-reader");
    // After frame 1's window (5000..6000 ps) a line that would raise if parsed.
    const auto j = windows(dir, kHeader + kBody + "#7000\nrnot-a-number b\n", "[0, 1]");
    // Frame 0: the change at t0 listed before RST's fall belongs to the window; held to t1.
    CHECK(pts(j["0"]["chip.probe.dark.va"]) == Pts{{2000, 1.4}, {2500, 1.0}, {3000, 0.9}, {3000, 0.9}});
    CHECK(pts(j["0"]["RST"]) == Pts{{2000, 0}, {3000, 0}});
    // Frame 1: va is held from before t0 (0.8 V since 3500 ps).
    CHECK(pts(j["1"]["chip.probe.dark.va"]) == Pts{{5000, 0.8}, {5600, 0.7}, {6000, 0.7}});
    CHECK(pts(j["1"]["RST"]) == Pts{{5000, 0}, {6000, 0}});
    // A frame the VCD does not reach: no window, the others as before (the whole file is read).
    const auto k = windows(dir, kHeader + kBody, "[1, 4]");
    CHECK_FALSE(k.contains("4"));
    CHECK_FALSE(k.contains("0"));
    CHECK(pts(k["1"]["chip.probe.dark.va"]) == Pts{{5000, 0.8}, {5600, 0.7}, {6000, 0.7}});
}
