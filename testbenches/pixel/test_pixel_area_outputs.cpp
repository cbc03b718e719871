// What `sehdr run` and `sehdr sweep` write about the pixel architecture: the
// analog dumps of the shared-Va pixel on the pixel grid (each pixel shows its
// block's Va and integration time), and the area figure (summary.json
// pixel_area, sweep columns) for the paper's pixel (k = 1) and for k > 1.
#include "cli_support.hpp"
#include "csv_reader.hpp"
#include "sc_test_support.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cstdlib>
#include <fstream>
#include <sstream>

using namespace sehdr::testing;
namespace fs = std::filesystem;

namespace {

nlohmann::json read_json(const fs::path& p)
{
    std::ifstream in(p);
    return nlohmann::json::parse(in);
}

// A documented figure, written out here again: FF_k = FF + A_node (1 - 1/k^2) / pitch^2 with
// A_node = FF pitch^2 / m + A_buffer + 2 A_switch (defaults: pitch 19.6 um, FF 0.25, m 1,
// 20 um^2 buffer, 2 um^2 switch).
double fill_factor_k(int k)
{
    const double pitch2 = 19.6e-6 * 19.6e-6, node = 0.25 * pitch2 + 20e-12 + 2 * 2e-12;
    return 0.25 + node * (1.0 - 1.0 / (double(k) * k)) / pitch2;
}

}  // namespace

TEST_CASE("shared Va k = 3: analog dumps on the pixel grid, Va and integration time constant over each block, "
          "pixel_area in summary.json",
          "[pixel][shared_va][outputs]")
{
    setenv("OPENCV_IO_ENABLE_OPENEXR", "1", 1);
    const auto dir = scratch_dir("shared-va-dumps");
    // 40 x 31 pixels, k = 3: 14 x 11 nodes, the last column and the last row of blocks partial.
    write_text(dir / "c.yaml", "array: {width: 40, height: 31}\npixel: {va_share: 3}\n"
                               "sequencer: {t_adj: 2.4e-3}\ntuner: {policy: fixed}\nrun: {frames: 1}\n"
                               "output: {plots: false, dump_analog: true, vcd: run.vcd}\n");
    const auto r = run_cli("run --quiet --config " + (dir / "c.yaml").string() + " --out " + (dir / "out").string());
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    const auto a = dir / "out" / "analog";
    const cv::Mat vpx = cv::imread((a / "frame_0000_vpx.exr").string(), cv::IMREAD_UNCHANGED);
    const cv::Mat va = cv::imread((a / "frame_0000_va.exr").string(), cv::IMREAD_UNCHANGED);
    const cv::Mat tint = cv::imread((a / "frame_0000_tint.exr").string(), cv::IMREAD_UNCHANGED);
    for (const cv::Mat* m : {&vpx, &va, &tint}) {
        REQUIRE_FALSE(m->empty());
        CHECK(m->cols == 40);
        CHECK(m->rows == 31);
    }
    int vpx_varies = 0, tint_varies_between_blocks = 0;
    for (int y = 0; y < 31; ++y)
        for (int x = 0; x < 40; ++x) {
            const int x0 = x / 3 * 3, y0 = y / 3 * 3;
            REQUIRE(tint.at<float>(y, x) == tint.at<float>(y0, x0));
            REQUIRE(va.at<float>(y, x) == va.at<float>(y0, x0));
            vpx_varies += vpx.at<float>(y, x) != vpx.at<float>(y0, x0);
            tint_varies_between_blocks += x0 > 0 && tint.at<float>(y0, x0) != tint.at<float>(y0, x0 - 3);
        }
    CHECK(vpx_varies > 0);  // each large photodiode keeps its own light
    CHECK(tint_varies_between_blocks > 0);
    const auto j = read_json(dir / "out" / "summary.json");
    REQUIRE(j.contains("pixel_area"));
    const auto& pa = j["pixel_area"];
    CHECK(pa["architecture"] == "shared_va");
    CHECK(pa["va_share"] == 3);
    CHECK(pa["nodes"] == 14 * 11);
    CHECK(pa["fill_factor_unshared"].get<double>() == Approx(0.25).epsilon(1e-12));
    CHECK(pa["fill_factor_shared"].get<double>() == Approx(fill_factor_k(3)).epsilon(1e-12));
    // The probes' traces are in the VCD, Va of their block.
    std::ifstream vcd(dir / "out" / "run.vcd");
    std::stringstream ss;
    ss << vcd.rdbuf();
    CHECK(ss.str().find("$scope module dark $end") != std::string::npos);
}

TEST_CASE("the paper's pixel (k = 1) reports its area figure too: no area freed, fill factor as configured",
          "[pixel][outputs][area]")
{
    const auto dir = scratch_dir("paper-area");
    const std::string base = "run --quiet --set array.width=24 --set array.height=16 --set run.frames=1 "
                             "--set tuner.policy=fixed --set output.plots=false --set output.png_every=0 ";
    auto r = run_cli(base + "--out " + (dir / "k1").string());
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    auto j = read_json(dir / "k1" / "summary.json");
    REQUIRE(j.contains("pixel_area"));
    CHECK(j["pixel_area"]["architecture"] == "paper");
    CHECK(j["pixel_area"]["va_share"] == 1);
    CHECK(j["pixel_area"]["nodes"] == 24 * 16);
    CHECK(j["pixel_area"]["fill_factor_unshared"] == 0.25);
    CHECK(j["pixel_area"]["fill_factor_shared"] == 0.25);
    CHECK(j["pixel_area"]["freed_per_pixel_m2"] == 0.0);
    CHECK(j["pixel_area"]["per_node_m2"].get<double>() == Approx(0.25 * 19.6e-6 * 19.6e-6 + 24e-12).epsilon(1e-12));

    // A paper's pixel whose estimates do not fit its pitch still runs (the estimate is a figure,
    // not the model): its block says why nothing else is given.
    r = run_cli(base + "--set pixel.fill_factor=0.95 --out " + (dir / "big").string());
    REQUIRE(r.exit_code == 0);
    j = read_json(dir / "big" / "summary.json");
    CHECK(j["pixel_area"]["fill_factor_shared"] == 0.95);
    CHECK(j["pixel_area"].contains("note"));
    CHECK_FALSE(j["pixel_area"].contains("freed_per_pixel_m2"));
    // Sharing such a pixel has no figure to report: refused before anything is written.
    r = run_cli(base + "--set pixel.fill_factor=0.95 --set pixel.va_share=2 --out " + (dir / "big2").string());
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.output, Catch::Contains("pixel.va_share") && Catch::Contains("pixel.fill_factor"));
    CHECK_FALSE(fs::exists(dir / "big2" / "summary.json"));
}

TEST_CASE("sweep over pixel.va_share: the area figure is a column for every point, k = 1 included",
          "[pixel][outputs][sweep]")
{
    const auto dir = scratch_dir("va-share-sweep");
    write_text(dir / "spec.yaml", "set: {run.frames: 1, array.width: 24, array.height: 16, tuner.policy: fixed}\n"
                                  "grid: {pixel.va_share: [1, 2, 3]}\n");
    const auto r = run_cli("sweep --quiet --no-plots --spec spec.yaml --out out", dir.string());
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    const auto rows = read_csv((dir / "out" / "sweep.csv").string());
    REQUIRE(rows.size() == 3);
    for (int i = 0; i < 3; ++i) {
        const int k = i + 1;
        INFO("k = " << k);
        REQUIRE(rows[i].count("pixel_area_fill_factor_shared"));
        CHECK(std::stod(rows[i].at("pixel_area_fill_factor_shared")) == Approx(fill_factor_k(k)).epsilon(1e-9));
        CHECK(std::stod(rows[i].at("pixel_area_fill_factor_unshared")) == Approx(0.25).epsilon(1e-12));
        CHECK(std::stoi(rows[i].at("pixel_area_nodes")) == ((24 + k - 1) / k) * ((16 + k - 1) / k));
    }
}
