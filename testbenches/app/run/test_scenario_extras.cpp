// The default scenario's extras are keys of their own: shown by --check, and a
// scene swap cannot inherit the window light of builtin:room unnoticed.
#include "cli_support.hpp"
#include "csv_reader.hpp"
#include "sc_test_support.hpp"

#include <catch2/catch.hpp>
#include <opencv2/imgcodecs.hpp>

using namespace sehdr::testing;

TEST_CASE("default scenario extras: --check shows them, a swapped scene is refused until they are set", "[cli]")
{
    auto r = run_cli("run --check");
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    CHECK_THAT(r.output, Catch::Contains("scenario.dim_frame = 20"));
    CHECK_THAT(r.output, Catch::Contains("scenario.window_light = true"));

    const auto dir = scratch_dir("scenario-extras");
    cv::Mat_<float> img(24, 32, 1.0f);
    img(3, 4) = 50.0f;
    const auto scene = (dir / "flat.exr").string();
    REQUIRE(cv::imwrite(scene, img));
    r = run_cli("run --check --set scene.file=" + scene);
    INFO(r.output);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.output, Catch::Contains("scenario.window_light=false"));
    CHECK_THAT(r.output, Catch::Contains("scenario.dim_frame=0"));

    r = run_cli("run --check --set scene.file=" + scene +
                " --set scenario.window_light=false --set scenario.dim_frame=0");
    INFO(r.output);
    CHECK(r.exit_code == 0);
    CHECK_THAT(r.output, Catch::Contains("scenario extras: none"));

    // The extras and an explicit illumination sequence are one or the other.
    write_text(dir / "both.yaml", "scenario: {dim_frame: 5, dim_factor: 0.5}\n"
                                  "sequence: {illumination: {interpolation: step, keys: [[0, 1.0], [5, 2.0]]}}\n");
    r = run_cli("run --check --config " + (dir / "both.yaml").string());
    INFO(r.output);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.output, Catch::Contains("scenario.dim_frame"));
}
