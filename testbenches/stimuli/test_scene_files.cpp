// Scene files: every format round-trips through cv::imwrite / make_stimulus,
// colour becomes Rec. 709 luminance, and every kind of bad file is refused
// with a message naming the key and the file.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include <opencv2/imgcodecs.hpp>

#include "config/param_registry.hpp"
#include "sc_test_support.hpp"
#include "stimuli/scene_file.hpp"
#include "stimuli/stimulus.hpp"
#include "test_support.hpp"

using namespace sehdr::stimuli;
using Catch::Matchers::Contains;
namespace fs = std::filesystem;

namespace {

// A 6x4 mono test pattern of exactly representable values (integers and
// binary fractions survive float, half and 16-bit storage).
cv::Mat pattern(int depth, double scale)
{
    cv::Mat_<double> m(4, 6);
    for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 6; ++x) m(y, x) = (1 + x + 6 * y) * scale;
    cv::Mat out;
    m.convertTo(out, depth);
    return out;
}

// Loads `path` through make_stimulus in photocurrent units, fit exact.
cv::Mat_<double> via_stimulus(const fs::path& path, int w, int h, double scale = 1.0)
{
    SceneConfig cfg;
    cfg.file = path.string();
    cfg.units = sehdr::stimuli::SceneUnits::photocurrent;
    cfg.fit = sehdr::stimuli::SceneFit::exact;
    cfg.scale = scale;
    return make_stimulus(cfg, w, h)->frame(0, 0.1).photocurrent_a;
}

void check_pattern(const cv::Mat_<double>& got, double scale)
{
    REQUIRE(got.rows == 4);
    REQUIRE(got.cols == 6);
    for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 6; ++x) CHECK(got(y, x) == Approx((1 + x + 6 * y) * scale).epsilon(1e-15));
}

// Colour pixel (B, G, R) and its luminance.
const cv::Vec3d kBGR{4.0, 2.0, 1.0};
const double kY = 0.0722 * 4.0 + 0.7152 * 2.0 + 0.2126 * 1.0;

cv::Mat colour(int depth, double scale)
{
    cv::Mat_<cv::Vec3d> m(3, 5, kBGR * scale);
    cv::Mat out;
    m.convertTo(out, CV_MAKETYPE(depth, 3));
    return out;
}

}  // namespace

TEST_CASE("mono 32-bit float OpenEXR round-trips exactly", "[stimuli][files]")
{
    const auto dir = sehdr::testing::scratch_dir("stim-exr-mono");
    REQUIRE(cv::imwrite((dir / "m.exr").string(), pattern(CV_32F, 0.25)));
    check_pattern(via_stimulus(dir / "m.exr", 6, 4, 1e-12), 0.25e-12);
}

TEST_CASE("colour OpenEXR becomes Rec. 709 luminance of its BGR channels", "[stimuli][files]")
{
    const auto dir = sehdr::testing::scratch_dir("stim-exr-colour");
    REQUIRE(cv::imwrite((dir / "c.exr").string(), colour(CV_32F, 1.0)));
    const auto got = via_stimulus(dir / "c.exr", 5, 3);
    CHECK(got(1, 2) == Approx(kY).epsilon(1e-15));
    CHECK(kY == Approx(1.9318).epsilon(1e-12));  // 0.2888 + 1.4304 + 0.2126
}

TEST_CASE("Radiance .hdr round-trips exactly for RGBE-representable values", "[stimuli][files]")
{
    const auto dir = sehdr::testing::scratch_dir("stim-hdr");
    REQUIRE(cv::imwrite((dir / "c.hdr").string(), colour(CV_32F, 8.0)));  // 32, 16, 8: 8-bit mantissas
    const auto got = via_stimulus(dir / "c.hdr", 5, 3);
    CHECK(got(2, 4) == Approx(8.0 * kY).epsilon(1e-15));
}

TEST_CASE("linear 16-bit PNG round-trips, mono and colour", "[stimuli][files]")
{
    const auto dir = sehdr::testing::scratch_dir("stim-png16");
    REQUIRE(cv::imwrite((dir / "m.png").string(), pattern(CV_16U, 1000.0)));
    check_pattern(via_stimulus(dir / "m.png", 6, 4, 1e-15), 1e-12);  // 1 code = 1 fA
    REQUIRE(cv::imwrite((dir / "c.png").string(), colour(CV_16U, 1000.0)));
    CHECK(via_stimulus(dir / "c.png", 5, 3)(0, 0) == Approx(1000.0 * kY).epsilon(1e-15));
}

TEST_CASE("linear 16-bit TIFF round-trips", "[stimuli][files]")
{
    const auto dir = sehdr::testing::scratch_dir("stim-tiff16");
    REQUIRE(cv::imwrite((dir / "m.tiff").string(), pattern(CV_16U, 2000.0)));
    check_pattern(via_stimulus(dir / "m.tiff", 6, 4), 2000.0);
}

TEST_CASE("32-bit float TIFF round-trips, mono and uncompressed colour", "[stimuli][files]")
{
    const auto dir = sehdr::testing::scratch_dir("stim-tiff32");
    REQUIRE(cv::imwrite((dir / "m.tif").string(), pattern(CV_32F, 0.125)));
    check_pattern(via_stimulus(dir / "m.tif", 6, 4), 0.125);
    // OpenCV writes 3-channel float TIFF as lossy SGILOG unless told otherwise.
    REQUIRE(cv::imwrite((dir / "c.tif").string(), colour(CV_32F, 1.0), {cv::IMWRITE_TIFF_COMPRESSION, 1}));
    CHECK(via_stimulus(dir / "c.tif", 5, 3)(1, 1) == Approx(kY).epsilon(1e-15));
}

TEST_CASE("64-bit float TIFF round-trips bit-exactly", "[stimuli][files]")
{
    const auto dir = sehdr::testing::scratch_dir("stim-tiff64");
    cv::Mat_<double> m(2, 3);
    m << 1.0 / 3.0, 1e-15, 2.5e-12, 7.0, 0.0, 1e30;
    REQUIRE(cv::imwrite((dir / "d.tif").string(), m));
    const auto got = via_stimulus(dir / "d.tif", 3, 2);
    CHECK(stimuli_test::identical(got, m));
}

TEST_CASE("8-bit images are refused as not linear, naming key and file", "[stimuli][files][errors]")
{
    const auto dir = sehdr::testing::scratch_dir("stim-8bit");
    const auto p = (dir / "g.png").string();
    REQUIRE(cv::imwrite(p, cv::Mat(4, 6, CV_8UC1, cv::Scalar(100))));
    CHECK_THROWS_WITH(via_stimulus(p, 6, 4),
                      Contains("scene.file") && Contains(p) && Contains("8-bit") && Contains("not linear"));
}

TEST_CASE("signed 16-bit images are refused", "[stimuli][files][errors]")
{
    const auto dir = sehdr::testing::scratch_dir("stim-16s");
    const auto p = (dir / "s.tiff").string();
    REQUIRE(cv::imwrite(p, cv::Mat(4, 6, CV_16SC1, cv::Scalar(-5))));
    CHECK_THROWS_WITH(via_stimulus(p, 6, 4), Contains(p) && Contains("16-bit signed"));
}

TEST_CASE("4-channel (alpha) images are refused rather than silently dropped", "[stimuli][files][errors]")
{
    const auto dir = sehdr::testing::scratch_dir("stim-4ch");
    const auto p = (dir / "a.png").string();
    REQUIRE(cv::imwrite(p, cv::Mat(4, 6, CV_16UC4, cv::Scalar(1, 2, 3, 65535))));
    CHECK_THROWS_WITH(via_stimulus(p, 6, 4), Contains(p) && Contains("4 channels") && Contains("alpha"));
}

TEST_CASE("2-channel and empty images are refused", "[stimuli][files][errors]")
{
    CHECK_THROWS_WITH(luminance_from_image(cv::Mat(2, 2, CV_32FC2, cv::Scalar(1, 1)), "scene.file = 'x'"),
                      Contains("scene.file = 'x'") && Contains("2 channels"));
    CHECK_THROWS_WITH(luminance_from_image(cv::Mat(), "scene.file = 'y'"),
                      Contains("scene.file = 'y'") && Contains("empty image (0x0)"));
    CHECK_THROWS_WITH(luminance_from_image(cv::Mat(0, 5, CV_32F), "scene.file = 'z'"), Contains("empty image"));
}

TEST_CASE("NaN and Inf samples are counted and the first is located", "[stimuli][files][errors]")
{
    const auto dir = sehdr::testing::scratch_dir("stim-nan");
    const auto p = (dir / "n.exr").string();
    cv::Mat_<float> m(4, 6, 1.0f);
    m(1, 3) = std::numeric_limits<float>::quiet_NaN();
    m(2, 0) = std::numeric_limits<float>::infinity();
    m(3, 5) = std::numeric_limits<float>::quiet_NaN();
    REQUIRE(cv::imwrite(p, m));
    CHECK_THROWS_WITH(via_stimulus(p, 6, 4), Contains(p) && Contains("3 non-finite") && Contains("0 negative") &&
                                                 Contains("first at x=3, y=1"));
}

TEST_CASE("negative samples are counted and the first is located with its channel", "[stimuli][files][errors]")
{
    const auto dir = sehdr::testing::scratch_dir("stim-neg");
    const auto p = (dir / "n.tif").string();
    cv::Mat_<cv::Vec3f> m(3, 4, cv::Vec3f(1, 1, 1));
    m(2, 1)[2] = -0.5f;  // red of pixel x=1, y=2
    m(2, 3)[0] = -1.0f;
    REQUIRE(cv::imwrite(p, m, {cv::IMWRITE_TIFF_COMPRESSION, 1}));
    CHECK_THROWS_WITH(via_stimulus(p, 4, 3), Contains("0 non-finite") && Contains("2 negative") &&
                                                 Contains("first at x=1, y=2, channel R") && Contains("-0.5"));
}

TEST_CASE("missing, empty and truncated files are refused, naming key and file", "[stimuli][files][errors]")
{
    const auto dir = sehdr::testing::scratch_dir("stim-bad-files");
    CHECK_THROWS_WITH(via_stimulus(dir / "nope.exr", 6, 4),
                      Contains("scene.file") && Contains("nope.exr") && Contains("does not exist"));
    std::ofstream(dir / "empty.hdr").close();
    CHECK_THROWS_WITH(via_stimulus(dir / "empty.hdr", 6, 4), Contains("empty.hdr") && Contains("0 bytes"));
    CHECK_THROWS_WITH(via_stimulus(dir, 6, 4), Contains("not a regular file"));
    cv::Mat_<cv::Vec3f> big(64, 64);
    cv::randu(big, 0.1, 10.0);
    REQUIRE(cv::imwrite((dir / "full.hdr").string(), big));
    REQUIRE(cv::imwrite((dir / "full.exr").string(), big));
    cv::Mat_<unsigned short> big16(64, 64);
    cv::randu(big16, 0, 65535);
    REQUIRE(cv::imwrite((dir / "full.png").string(), big16));
    for (const char* ext : {"hdr", "exr", "png"}) {
        const auto cut = dir / (std::string("cut.") + ext);
        stimuli_test::truncated_copy(dir / (std::string("full.") + ext), cut, 0.9);
        INFO(cut);
        CHECK_THROWS_WITH(via_stimulus(cut, 64, 64),
                          Contains("scene.file") && Contains(cut.string()) && Contains("cannot decode"));
    }
    std::ofstream(dir / "junk.exr") << "this is not an image";
    CHECK_THROWS_WITH(via_stimulus(dir / "junk.exr", 6, 4), Contains("junk.exr") && Contains("cannot decode"));
}

TEST_CASE("fit exact refuses a size mismatch naming both sizes", "[stimuli][files][errors]")
{
    const auto dir = sehdr::testing::scratch_dir("stim-exact");
    const auto p = (dir / "m.exr").string();
    REQUIRE(cv::imwrite(p, pattern(CV_32F, 1.0)));
    CHECK_THROWS_WITH(via_stimulus(p, 8, 4),
                      Contains("scene.fit = exact") && Contains(p) && Contains("6x4") && Contains("8x4"));
}

TEST_CASE("an all-zero scene cannot be scaled in relative units", "[stimuli][files][errors]")
{
    const auto dir = sehdr::testing::scratch_dir("stim-zero");
    const auto p = (dir / "z.exr").string();
    REQUIRE(cv::imwrite(p, cv::Mat(4, 6, CV_32F, cv::Scalar(0.0))));
    SceneConfig cfg;
    cfg.file = p;
    CHECK_THROWS_WITH(make_stimulus(cfg, 6, 4),
                      Contains("scene.units = relative") && Contains(p) && Contains("all zero"));
}
