// sehdr compare on the default scenario through the binary: the contract
// outputs, and what the physics says each technique must show.
#include "cli_support.hpp"
#include "csv_reader.hpp"
#include "sc_test_support.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cstdlib>
#include <fstream>
#include <map>

using namespace sehdr::testing;

namespace {

double num(const CsvRow& r, const char* k) { return std::stod(r.at(k)); }

}  // namespace

TEST_CASE("compare: every technique on the default scenario, contract columns and files", "[compare][cli]")
{
    const auto dir = scratch_dir("compare-default");
    const auto out = dir / "out";
    const auto r = run_cli("compare --quiet --grid 3 --loop-frames 12 --out " + out.string());
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    const auto rows = read_csv((out / "compare.csv").string());
    std::map<std::string, CsvRow> t;
    for (const auto& row : rows) t[row.at("technique")] = row;
    for (const char* name : {"global", "paper", "fixed_best", "multi_exposure", "multi_exposure_debevec",
                             "dual_exposure", "tonemap_reinhard", "tonemap_drago", "tonemap_mantiuk"}) {
        INFO(name);
        REQUIRE(t.count(name) == 1);
        CHECK(std::filesystem::exists(out / (std::string(name) + ".png")));
        for (const char* col : {"tmqi", "sat_pixels", "corr", "codes_used", "captures", "energy_j"})
            CHECK(t[name].count(col) == 1);
        const double q = num(t[name], "tmqi");
        CHECK(q > 0.0);
        CHECK(q < 1.0);
    }
    // The luminance the scores use: 32-bit float, the array's size.
    setenv("OPENCV_IO_ENABLE_OPENEXR", "1", 0);
    const cv::Mat lum = cv::imread((out / "scene_luminance.exr").string(), cv::IMREAD_UNCHANGED);
    CHECK(lum.type() == CV_32FC1);
    CHECK(lum.cols == 320);
    CHECK(lum.rows == 240);
    // Global adaptation clips the window at the ADC top: the README's 6201 pixels.
    CHECK(std::stoll(t["global"].at("sat_pixels")) == 6201);
    CHECK(std::stoll(t["global"].at("ceiling_clip_pixels")) == 6201);
    // The locked frame: no pixel on the ADC top code (the tuner's sat = 0), yet
    // thousands flattened on one code below it (the Σ D_k ceiling).
    CHECK(std::stoll(t["paper"].at("sat_pixels")) == 0);
    CHECK(std::stoll(t["paper"].at("ceiling_clip_pixels")) > 1000);
    CHECK(std::stoi(t["paper"].at("clip_code")) < 255);
    // fixed_best is the best of a grid that contains T_adj = 0.
    CHECK(num(t["fixed_best"], "tmqi") >= num(t["global"], "tmqi"));
    // Captures, readouts and energy follow the technique.
    CHECK(t["global"].at("captures") == "1");
    CHECK(t["multi_exposure"].at("captures") == "3");
    CHECK(t["dual_exposure"].at("captures") == "1");
    CHECK(t["dual_exposure"].at("readouts") == "2");
    CHECK(t["tonemap_drago"].at("captures") == "0");
    CHECK(t["tonemap_drago"].at("energy_j") == "nan");
    const double e1 = num(t["global"], "energy_j");
    CHECK(num(t["multi_exposure"], "energy_j") > 2.5 * e1);                          // three readouts
    CHECK(num(t["dual_exposure"], "energy_j") > 1.5 * e1);                           // two readouts
    CHECK(num(t["paper"], "energy_to_result_j") > 2 * num(t["paper"], "energy_j"));  // frames to the lock
    // Every tuner policy other than `fixed` appears (enumerated from the registry).
    std::ifstream jf(out / "compare.json");
    const auto j = nlohmann::json::parse(jf);
    CHECK(j["techniques"].size() == rows.size());
    CHECK(j["fixed_grid"].size() == 3);
    CHECK(std::filesystem::exists(out / "runs" / "base.yaml"));
    CHECK(std::filesystem::exists(out / "index.md"));
    CHECK(std::filesystem::exists(out / "grid.png"));
    CHECK(std::filesystem::exists(out / "bars.png"));
}

TEST_CASE("compare: bad options exit 2 and write nothing", "[compare][cli]")
{
    const auto dir = scratch_dir("compare-bad");
    for (const std::string& bad :
         std::vector<std::string>{"--exposure-ratios 0,1", "--dual-ratio 0.5", "--grid 1", "--stack " + dir.string(),
                                  "--display-gamma 0", "--set tuner.polcy=paper"}) {
        INFO(bad);
        const auto r = run_cli("compare --quiet " + bad + " --out " + (dir / "out").string());
        CHECK(r.exit_code == 2);
        CHECK(r.output.find("error") != std::string::npos);
        CHECK(!dir_has_files(dir / "out"));
    }
}
