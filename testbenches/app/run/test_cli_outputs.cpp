// What `sehdr run` writes, and that it is reproducible whatever the thread count.
#include "cli_support.hpp"
#include "sc_test_support.hpp"

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <vector>

using namespace sehdr::testing;
namespace fs = std::filesystem;

namespace {

std::string slurp(const fs::path& p)
{
    std::ifstream in(p, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), {});
}

const std::string cfg_text = "array: {width: 40, height: 30}\n"
                             "sequencer: {t_adj: 2.4e-3}\n"
                             "tuner: {policy: fixed}\n"
                             "run: {frames: 3}\n"
                             "output: {plots: false, dump_analog: true, vcd: run.vcd}\n";

}  // namespace

TEST_CASE("run writes frames.csv, frame PNGs, summary.json, the VCD and analog EXR planes", "[cli][outputs]")
{
    setenv("OPENCV_IO_ENABLE_OPENEXR", "1", 1);
    const auto dir = scratch_dir("cli-outputs");
    write_text(dir / "c.yaml", cfg_text);
    const auto r = run_cli("run --quiet --config " + (dir / "c.yaml").string() + " --out " + (dir / "out").string());
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    const auto out = dir / "out";
    const std::string csv = slurp(out / "frames.csv");
    CHECK(csv.rfind("frame,t_adj_s,sat_pixels,corr,tuner_phase,mean_code", 0) == 0);
    CHECK(std::count(csv.begin(), csv.end(), '\n') == 4);
    for (int f = 0; f < 3; ++f) {
        char name[64];
        std::snprintf(name, sizeof name, "frame_%04d.png", f);
        const cv::Mat png = cv::imread((out / name).string(), cv::IMREAD_UNCHANGED);
        REQUIRE_FALSE(png.empty());
        CHECK(png.type() == CV_8UC1);
        CHECK(png.cols == 40);
        std::snprintf(name, sizeof name, "analog/frame_%04d_vpx.exr", f);
        const cv::Mat vpx = cv::imread((out / name).string(), cv::IMREAD_UNCHANGED);
        REQUIRE_FALSE(vpx.empty());
        CHECK(vpx.type() == CV_32FC1);
        double lo, hi;
        cv::minMaxLoc(vpx, &lo, &hi);
        CHECK(lo >= 0.0);
        CHECK(hi <= 1.5);
        std::snprintf(name, sizeof name, "analog/frame_%04d_tint.exr", f);
        const cv::Mat tint = cv::imread((out / name).string(), cv::IMREAD_UNCHANGED);
        REQUIRE_FALSE(tint.empty());
        cv::minMaxLoc(tint, &lo, &hi);
        CHECK(hi <= 0.1 + 1e-6);  // never beyond T_max
        std::snprintf(name, sizeof name, "analog/frame_%04d_va.exr", f);
        CHECK(fs::exists(out / name));
        std::snprintf(name, sizeof name, "analog/frame_%04d_vpx_bound.exr", f);
        CHECK_FALSE(fs::exists(out / name));  // switches.r_off = inf: nothing to bound
    }
    const auto j = nlohmann::json::parse(slurp(out / "summary.json"));
    CHECK(j["config"]["array"]["width"] == 40);
    CHECK(j["frames"] == 3);
    CHECK(j.contains("timing"));
    CHECK(j["final_tuner_state"]["phase"] == "fixed");
    const std::string vcd = slurp(out / "run.vcd");
    CHECK(vcd.find("GL_EN") != std::string::npos);
    CHECK(vcd.find("$scope module dark $end") != std::string::npos);  // chip.probe.dark.*
}

TEST_CASE("same config: bit-identical outputs with 1 and 2 threads", "[cli][determinism]")
{
    const auto dir = scratch_dir("cli-determinism");
    write_text(dir / "c.yaml", cfg_text);
    for (int t : {1, 2}) {
        const auto r =
            run_cli("run --quiet --config " + (dir / "c.yaml").string() + " --set run.threads=" + std::to_string(t) +
                    " --out " + (dir / ("t" + std::to_string(t))).string());
        INFO(r.output);
        REQUIRE(r.exit_code == 0);
    }
    int compared = 0;
    for (const auto& e : fs::recursive_directory_iterator(dir / "t1")) {
        if (!e.is_regular_file()) continue;
        const auto rel = fs::relative(e.path(), dir / "t1");
        INFO(rel.string());
        const auto other = dir / "t2" / rel;
        REQUIRE(fs::exists(other));
        if (rel == "summary.json") {
            auto a = nlohmann::json::parse(slurp(e.path())), b = nlohmann::json::parse(slurp(other));
            a.erase("timing");
            b.erase("timing");
            a["config"]["run"].erase("threads");
            b["config"]["run"].erase("threads");
            CHECK(a == b);
        } else {
            CHECK(slurp(e.path()) == slurp(other));
        }
        ++compared;
    }
    CHECK(compared >= 12);
}

TEST_CASE("with noise and mismatch on: bit-identical outputs with 1 and 2 threads, different with another seed",
          "[cli][determinism]")
{
    const auto dir = scratch_dir("cli-determinism-noise");
    const std::string common = " --quiet --frames 3 --set array.width=64 --set array.height=48"
                               " --set noise.enabled=true --set mismatch.enabled=true --set output.plots=false";
    for (const auto& [name, extra] : std::vector<std::pair<std::string, std::string>>{
             {"t1", " --set run.threads=1"}, {"t2", " --set run.threads=2"}, {"seed", " --set noise.seed=99"}}) {
        const auto r = run_cli("run" + common + extra + " --out " + (dir / name).string());
        INFO(r.output);
        REQUIRE(r.exit_code == 0);
    }
    for (const char* f : {"frames.csv", "frame_0000.png", "frame_0002.png", "sehdr.vcd"}) {
        INFO(f);
        CHECK(slurp(dir / "t1" / f) == slurp(dir / "t2" / f));
    }
    CHECK(slurp(dir / "t1" / "frame_0001.png") != slurp(dir / "seed" / "frame_0001.png"));  // temporal noise is seeded
}

TEST_CASE("finite switches.r_off: the per-pixel Vpx bound covers a finer step's change, and summary.json summarises it",
          "[cli][outputs]")
{
    // Both runs bound their distance to the exact network's Vpx, so |coarse - fine| <= b_coarse + b_fine
    // per pixel (docs/models/switch_off_leakage.md, section 3).
    setenv("OPENCV_IO_ENABLE_OPENEXR", "1", 1);
    const auto dir = scratch_dir("cli-vpx-bound");
    write_text(dir / "c.yaml", cfg_text + "switches: {r_off: 1.0e+12}\n");
    for (const int share : {1, 2}) {
        CAPTURE(share);
        const std::string tag = "s" + std::to_string(share);
        for (const char* step : {"0.05", "0.0125"}) {
            const auto r = run_cli(
                "run --quiet --config " + (dir / "c.yaml").string() + " --set pixel.va_share=" + std::to_string(share) +
                " --set switches.r_off_step=" + step + " --out " + (dir / (tag + "-" + step)).string());
            INFO(r.output);
            REQUIRE(r.exit_code == 0);
        }
        const auto coarse = dir / (tag + "-0.05"), fine = dir / (tag + "-0.0125");
        int bounded = 0, changed = 0;
        cv::Mat bound;
        for (int f = 0; f < 3; ++f) {
            auto plane = [&](const fs::path& out, const char* what) {
                char name[64];
                std::snprintf(name, sizeof name, "analog/frame_%04d_%s.exr", f, what);
                cv::Mat m = cv::imread((out / name).string(), cv::IMREAD_UNCHANGED);
                REQUIRE(m.type() == CV_32FC1);
                REQUIRE(m.size() == cv::Size(40, 30));
                m.convertTo(m, CV_64F);
                return cv::Mat_<double>(m);
            };
            const auto va = plane(coarse, "vpx"), vb = plane(fine, "vpx");
            const auto ba = plane(coarse, "vpx_bound"), bb = plane(fine, "vpx_bound");
            for (int y = 0; y < 30; ++y)
                for (int x = 0; x < 40; ++x) {
                    CAPTURE(f, x, y, va(y, x), vb(y, x), ba(y, x), bb(y, x));
                    CHECK(ba(y, x) >= 0.0);
                    // 1e-6 V: the EXR planes are float32.
                    CHECK(std::abs(va(y, x) - vb(y, x)) <= ba(y, x) + bb(y, x) + 1e-6);
                    bounded += ba(y, x) > 0;
                    changed += std::abs(va(y, x) - vb(y, x)) > 1e-6;
                }
            bound = ba;
        }
        // Not vacuous: the step changes some pixels, and the bound is not zero everywhere.
        CHECK(changed > 0);
        CHECK(bounded > 0);
        // summary.json: the last frame's plane, summarised.
        const auto j = nlohmann::json::parse(slurp(coarse / "summary.json"));
        const auto& last = j.at("off_leakage").at("last_integration");
        double hi = 0;
        cv::minMaxLoc(bound, nullptr, &hi);
        CHECK(last.at("max_vpx_bound_v").get<double>() == Approx(hi).epsilon(1e-6));
        const double lsb = last.at("lsb_v").get<double>();
        CHECK(lsb == Approx(1.5 / 255).epsilon(1e-12));
        CHECK(last.at("pixels").get<int>() == 1200);
        const int below = last.at("pixels_below_1_lsb").get<int>();
        CHECK(below >= cv::countNonZero(bound < lsb * (1 - 1e-6)));
        CHECK(below <= cv::countNonZero(bound < lsb * (1 + 1e-6)));
        const auto& p = last.at("vpx_bound_percentiles_v");
        CHECK(p.at("p50").get<double>() <= p.at("p90").get<double>());
        CHECK(p.at("p90").get<double>() <= p.at("p99").get<double>());
        CHECK(p.at("p99").get<double>() <= last.at("max_vpx_bound_v").get<double>());
        // Nearest rank: 1188 of 1200 values (99 %) at or below p99, 12 above it: the 13th largest.
        std::vector<double> v(bound.begin<double>(), bound.end<double>());
        std::sort(v.begin(), v.end());
        CHECK(p.at("p99").get<double>() == Approx(v[1187]).epsilon(1e-6).margin(1e-12));
        CHECK(p.at("p50").get<double>() == Approx(v[599]).epsilon(1e-6).margin(1e-12));
    }
    // Global adaptation (T_adj = 0): no open stretch, nothing leaks; the plane is there, all 0.
    const auto r = run_cli("run --quiet --config " + (dir / "c.yaml").string() + " --set sequencer.t_adj=0 --out " +
                           (dir / "global").string());
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    const cv::Mat b =
        cv::imread((dir / "global" / "analog" / "frame_0000_vpx_bound.exr").string(), cv::IMREAD_UNCHANGED);
    REQUIRE(b.type() == CV_32FC1);
    CHECK(cv::countNonZero(b) == 0);
    const auto j = nlohmann::json::parse(slurp(dir / "global" / "summary.json"));
    const auto& last = j.at("off_leakage").at("last_integration");
    CHECK(last.at("substeps").get<int>() == 0);
    CHECK(last.at("max_vpx_bound_v").get<double>() == 0.0);
    CHECK(last.at("pixels_below_1_lsb").get<int>() == 1200);
}
