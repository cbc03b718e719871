// scene.fit: area resampling conserves flux, crop takes the right window,
// sub-pixel windows are exact area means, and misfits are refused.
#include <catch2/catch.hpp>

#include <opencv2/imgcodecs.hpp>

#include "sc_test_support.hpp"
#include "stimuli/fit.hpp"
#include "stimuli/noise.hpp"
#include "stimuli/stimulus.hpp"
#include "test_support.hpp"

using namespace sehdr::stimuli;
using Catch::Matchers::Contains;

namespace {
cv::Mat_<double> random_plane(int w, int h, std::uint64_t seed)
{
    cv::Mat_<double> m(h, w);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) m(y, x) = std::exp(10.0 * noise::uniform(seed, 9, x, y));  // 0 to 86 dB
    return m;
}
}  // namespace

TEST_CASE("resize conserves flux: sum x area ratio to 1e-12, down and up, any ratio", "[stimuli][fit]")
{
    const auto src = random_plane(37, 23, 3);
    const double sum_in = stimuli_test::plane_sum(src);
    for (auto [w, h] : {std::pair{10, 7}, std::pair{17, 11}, std::pair{36, 23}, std::pair{100, 61}, std::pair{1, 1},
                        std::pair{37, 5}}) {
        const auto dst = resize_area(src, w, h);
        REQUIRE(dst.cols == w);
        REQUIRE(dst.rows == h);
        const double ratio = double(src.total()) / double(dst.total());
        INFO(w << "x" << h);
        CHECK(stimuli_test::plane_sum(dst) * ratio == Approx(sum_in).epsilon(1e-12));
    }
}

TEST_CASE("resize by an integer factor is the block mean", "[stimuli][fit]")
{
    cv::Mat_<double> src(2, 4);
    src << 1, 3, 10, 20, 5, 7, 30, 40;
    const auto dst = resize_area(src, 2, 1);
    CHECK(dst(0, 0) == 4.0);   // (1+3+5+7)/4
    CHECK(dst(0, 1) == 25.0);  // (10+20+30+40)/4
    // Up by 2: every source pixel becomes a 2x2 block of the same value.
    const auto up = resize_area(src, 8, 4);
    CHECK(up(3, 7) == 40.0);
    CHECK(up(0, 1) == 1.0);
    CHECK(up(1, 2) == 3.0);
}

TEST_CASE("resize of a non-integer ratio weights partial pixels by area", "[stimuli][fit]")
{
    // 3 -> 2 columns: output 0 = (a + b/2)/1.5, output 1 = (b/2 + c)/1.5.
    cv::Mat_<double> src(1, 3);
    src << 3, 6, 9;
    const auto dst = resize_area(src, 2, 1);
    CHECK(dst(0, 0) == Approx((3.0 + 3.0) / 1.5).epsilon(1e-15));
    CHECK(dst(0, 1) == Approx((3.0 + 9.0) / 1.5).epsilon(1e-15));
}

TEST_CASE("crop takes the window at scene.crop_x, scene.crop_y", "[stimuli][fit]")
{
    const auto dir = sehdr::testing::scratch_dir("stim-crop");
    cv::Mat_<float> m(20, 30);
    for (int y = 0; y < 20; ++y)
        for (int x = 0; x < 30; ++x) m(y, x) = float(100 * y + x);
    const auto p = (dir / "m.exr").string();
    REQUIRE(cv::imwrite(p, m));
    SceneConfig cfg;
    cfg.file = p;
    cfg.units = sehdr::stimuli::SceneUnits::photocurrent;
    cfg.fit = sehdr::stimuli::SceneFit::crop;
    cfg.crop_x = 7;
    cfg.crop_y = 4;
    const auto f = make_stimulus(cfg, 10, 8)->frame(0, 0.1).photocurrent_a;
    CHECK(f(0, 0) == 407.0);
    CHECK(f(7, 9) == 100.0 * 11 + 16);
    // The window may touch the far edges.
    cfg.crop_x = 20;
    cfg.crop_y = 12;
    CHECK(make_stimulus(cfg, 10, 8)->frame(0, 0.1).photocurrent_a(7, 9) == 1929.0);
}

TEST_CASE("crop outside the image is refused naming the offsets and the file", "[stimuli][fit][errors]")
{
    const auto dir = sehdr::testing::scratch_dir("stim-crop-bad");
    const auto p = (dir / "m.exr").string();
    REQUIRE(cv::imwrite(p, cv::Mat(20, 30, CV_32F, cv::Scalar(1.0))));
    SceneConfig cfg;
    cfg.file = p;
    cfg.fit = sehdr::stimuli::SceneFit::crop;
    cfg.crop_x = 21;
    CHECK_THROWS_WITH(make_stimulus(cfg, 10, 8), Contains("scene.crop_x = 21") && Contains(p) && Contains("30x20"));
    cfg.crop_x = 0;
    cfg.crop_y = 0;
    CHECK_THROWS_WITH(make_stimulus(cfg, 31, 8), Contains("scene.fit = crop") && Contains("31x8"));
    cfg.crop_x = -1;
    CHECK_THROWS_WITH(make_stimulus(cfg, 10, 8), Contains("scene.crop_x = -1"));
}

TEST_CASE("sub-pixel window is the exact area mean of the shifted footprint", "[stimuli][fit]")
{
    cv::Mat_<double> src(3, 4);
    src << 0, 4, 8, 12, 16, 20, 24, 28, 32, 36, 40, 44;
    const auto w = window_area(src, 0.25, 0.5, 3, 2);
    // Pixel (0,0) covers x in [0.25, 1.25), y in [0.5, 1.5).
    const double top = 0.75 * 0 + 0.25 * 4, bot = 0.75 * 16 + 0.25 * 20;
    CHECK(w(0, 0) == Approx(0.5 * top + 0.5 * bot).epsilon(1e-15));
    // Integer offsets are plain copies.
    CHECK(
        stimuli_test::identical(window_area(src, 1.0, 1.0, 3, 2), cv::Mat_<double>(src(cv::Rect(1, 1, 3, 2)).clone())));
}

TEST_CASE("fit contain: a portrait keeps its aspect, centred between unlit bars, flux conserved", "[stimuli][fit]")
{
    cv::Mat_<double> src(768, 512);
    for (int y = 0; y < src.rows; ++y)
        for (int x = 0; x < src.cols; ++x) src(y, x) = 1e-13 * (1.0 + x + 3.0 * y);
    const auto out = fit_contain(src, 320, 240);
    REQUIRE(out.cols == 320);
    REQUIRE(out.rows == 240);
    // 512x768 scaled by 240/768 = 0.3125 -> 160x240, bars of 80 columns.
    for (int y = 0; y < 240; ++y) {
        CHECK(out(y, 79) == 0.0);
        CHECK(out(y, 240) == 0.0);
        CHECK(out(y, 80) > 0.0);
        CHECK(out(y, 239) > 0.0);
    }
    const cv::Mat_<double> inner = out(cv::Rect(80, 0, 160, 240));
    CHECK(cv::mean(inner)[0] == Approx(cv::mean(src)[0]).epsilon(1e-12));
    // Same scale in x and y: a landscape of the array's aspect is a plain resize.
    cv::Mat_<double> land(480, 640, 2e-13);
    land(100, 100) = 5e-12;
    const auto same = fit_contain(land, 320, 240);
    CHECK(cv::norm(same, resize_area(land, 320, 240), cv::NORM_INF) == 0.0);
}

TEST_CASE("fit cover: the array is filled at one scale and the centre of the scene is kept", "[stimuli][fit]")
{
    cv::Mat_<double> src(768, 512);
    for (int y = 0; y < src.rows; ++y)
        for (int x = 0; x < src.cols; ++x) src(y, x) = 1e-13 * (1.0 + x + 3.0 * y);
    const auto out = fit_cover(src, 320, 240);
    REQUIRE(out.cols == 320);
    REQUIRE(out.rows == 240);
    // 512x768 scaled by 320/512 = 0.625 -> 320x480; rows 120..359 kept.
    const cv::Mat_<double> full = resize_area(src, 320, 480);
    CHECK(cv::norm(out, full(cv::Rect(0, 120, 320, 240)), cv::NORM_INF) == 0.0);
    CHECK(cv::countNonZero(out == 0.0) == 0);
}
