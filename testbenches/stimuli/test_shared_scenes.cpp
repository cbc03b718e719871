// The real scenes in ../shared/scenes (absent on a fresh clone: skipped).
#include <catch2/catch.hpp>

#include <opencv2/imgcodecs.hpp>

#include "sc_test_support.hpp"
#include "stimuli/scene_file.hpp"
#include "stimuli/stimulus.hpp"
#include "test_support.hpp"

using namespace sehdr::stimuli;
using Catch::Matchers::Contains;

TEST_CASE("shared .hdr scenes load and span about what their README says", "[stimuli][shared]")
{
    SKIP_WITHOUT_SHARED();
    const auto dir = sehdr::testing::shared_dir() / "scenes" / "hdr";
    // README: memorial ~110 dB, bottles ~95 dB (luminance, min>0 to max).
    for (auto [name, w, h, lo, hi] :
         {std::tuple{"memorial_o876.hdr", 512, 768, 100.0, 125.0}, std::tuple{"bottles.hdr", 912, 684, 85.0, 110.0}}) {
        INFO(name);
        const auto l = load_scene_file((dir / name).string(), "scene.file");
        CHECK(l.cols == w);
        CHECK(l.rows == h);
        const double s = span_db(l);
        WARN(name << ": span " << s << " dB (min>0..max), " << span_db_quantile(l, 0.001, 0.999)
                  << " dB (0.1%..99.9%), zeros " << (l.total() - cv::countNonZero(l)));
        CHECK(s > lo);
        CHECK(s < hi);
    }
}

TEST_CASE("shared scene resized to QVGA keeps its mean and most of its span", "[stimuli][shared]")
{
    SKIP_WITHOUT_SHARED();
    const auto path = (sehdr::testing::shared_dir() / "scenes" / "hdr" / "memorial_o876.hdr").string();
    SceneConfig c;
    c.file = path;
    c.units = sehdr::stimuli::SceneUnits::photocurrent;
    c.scale = 1e-12;
    const auto full = load_scene_file(path, "scene.file");
    const auto f = make_stimulus(c, 320, 240)->frame(0, 0.1).photocurrent_a;
    // Mean per pixel is conserved by the area resampling (aspect stretched).
    CHECK(cv::mean(f)[0] == Approx(1e-12 * cv::mean(full)[0]).epsilon(1e-9));
    CHECK(span_db(f) > 80.0);
    // With relative units the QVGA mean is the configured one.
    c.units = sehdr::stimuli::SceneUnits::relative;
    CHECK(cv::mean(make_stimulus(c, 320, 240)->frame(0, 0.1).photocurrent_a)[0] == Approx(1.5e-12).epsilon(1e-12));
}

TEST_CASE("truncated copy of a shared scene is refused", "[stimuli][shared][errors]")
{
    SKIP_WITHOUT_SHARED();
    const auto src = sehdr::testing::shared_dir() / "scenes" / "hdr" / "bottles.hdr";
    const auto dir = sehdr::testing::scratch_dir("stim-shared-trunc");
    stimuli_test::truncated_copy(src, dir / "bottles.hdr", 0.6);
    CHECK_THROWS_WITH(load_scene_file((dir / "bottles.hdr").string(), "scene.file"),
                      Contains("bottles.hdr") && Contains("cannot decode"));
}

TEST_CASE("8-bit JPEG exposures of the shared stack are refused as not linear", "[stimuli][shared][errors]")
{
    SKIP_WITHOUT_SHARED();
    const auto p = (sehdr::testing::shared_dir() / "scenes" / "exposure_stack_room" / "stack_room_exp_3.jpg").string();
    CHECK_THROWS_WITH(load_scene_file(p, "scene.file"), Contains("8-bit") && Contains("not linear"));
}
