// MetricsEngine: calcHist against a hand count, saturated pixels, input checks.
#include "config/param_registry.hpp"
#include "tuner/metrics_engine.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

using namespace sehdr::tuner;
using Catch::Matchers::Contains;

namespace {
// A small frame with known content: code (x + 3y) mod `mod`, plus `sat` top codes.
template <typename T>
cv::Mat pattern(int w, int h, int mod, int type, int top, int sat)
{
    cv::Mat m(h, w, type);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) m.at<T>(y, x) = static_cast<T>((x + 3 * y) % mod);
    for (int i = 0; i < sat; ++i) m.at<T>(i / w, i % w) = static_cast<T>(top);
    return m;
}
}  // namespace

TEST_CASE("8-bit: calcHist equals a hand count, one bin per code", "[tuner][metrics]")
{
    const cv::Mat img = pattern<std::uint8_t>(40, 30, 250, CV_8U, 255, 17);
    std::vector<float> count(256, 0.0f);
    for (int y = 0; y < img.rows; ++y)
        for (int x = 0; x < img.cols; ++x) count[img.at<std::uint8_t>(y, x)] += 1.0f;
    MetricsEngine e(8, 0, make_criterion("corr"));
    const FrameMetrics m = e.measure(img);
    REQUIRE(e.bins() == 256);
    CHECK(m.histogram == count);
    CHECK(m.sat_pixels == 17);
}

TEST_CASE("10-bit: calcHist with 64 bins equals a hand count of code/16", "[tuner][metrics]")
{
    const cv::Mat img = pattern<std::uint16_t>(64, 48, 1000, CV_16U, 1023, 5);
    std::vector<float> count(64, 0.0f);
    for (int y = 0; y < img.rows; ++y)
        for (int x = 0; x < img.cols; ++x) count[img.at<std::uint16_t>(y, x) / 16] += 1.0f;
    MetricsEngine e(10, 64, make_criterion("emd"));
    const FrameMetrics m = e.measure(img);
    CHECK(m.histogram == count);
    CHECK(m.sat_pixels == 5);
}

TEST_CASE("8-bit: saturated pixels are the top code only, with fine and coarse bins", "[tuner][metrics]")
{
    cv::Mat img(24, 32, CV_8U, cv::Scalar(100));
    img(cv::Rect(0, 0, 10, 3)).setTo(255);  // 30 saturated
    img(cv::Rect(0, 5, 7, 1)).setTo(254);   // 7 one code below: not saturated
    MetricsEngine fine(8, 0, make_criterion("corr")), coarse(8, 16, make_criterion("corr"));
    CHECK(fine.measure(img).sat_pixels == 30);
    // With 16 bins codes 240..255 share the top bin: sat is counted on codes.
    const FrameMetrics c = coarse.measure(img);
    CHECK(c.sat_pixels == 30);
    CHECK(c.histogram[15] == 37.0f);
}

TEST_CASE("10-bit: saturated pixels are code 1023, not 1022 nor 255", "[tuner][metrics]")
{
    cv::Mat img(20, 50, CV_16U, cv::Scalar(255));
    img(cv::Rect(0, 0, 50, 2)).setTo(1023);  // 100 saturated
    img(cv::Rect(0, 2, 9, 1)).setTo(1022);
    for (int bins : {1024, 64}) {
        MetricsEngine e(10, bins, make_criterion("ks"));
        CHECK(e.top_code() == 1023);
        CHECK(e.measure(img).sat_pixels == 100);
    }
    // The default decision grid: 1022 re-quantises to the top 8-bit level
    // (round(255·1022/1023) = 255), the saturation an 8-bit ADC would report.
    MetricsEngine grid(10, 0, make_criterion("ks"));
    CHECK(grid.top_code() == 1023);
    CHECK(grid.measure(img).sat_pixels == 109);
    // The same 16-bit frame read as an 8-bit ADC's: 255 is the top code there.
    cv::Mat img8(4, 4, CV_16U, cv::Scalar(255));
    MetricsEngine e8(8, 0, make_criterion("corr"));
    CHECK(e8.measure(img8).sat_pixels == 16);
}

TEST_CASE("measure: corr is the configured criterion on the calcHist histogram", "[tuner][metrics]")
{
    const cv::Mat img = pattern<std::uint8_t>(64, 32, 200, CV_8U, 255, 40);
    MetricsEngine e(8, 0, make_criterion("emd"));
    const FrameMetrics m = e.measure(img);
    const cv::Mat h(1, 256, CV_32F, const_cast<float*>(m.histogram.data()));
    CHECK(m.corr == make_criterion("emd")->evaluate(h));
    CHECK(e.criterion().name() == "emd");
}

TEST_CASE("measure: buffers are reused from frame to frame", "[tuner][metrics]")
{
    const cv::Mat a = pattern<std::uint8_t>(32, 32, 256, CV_8U, 255, 3);
    const cv::Mat b = pattern<std::uint8_t>(32, 32, 100, CV_8U, 255, 9);
    MetricsEngine e(8, 0, make_criterion("corr"));
    FrameMetrics m;
    e.measure(a, m);
    const float* hist_data = e.histogram().ptr<float>();
    const float* out_data = m.histogram.data();
    e.measure(b, m);
    CHECK(e.histogram().ptr<float>() == hist_data);  // calcHist wrote into the same buffer
    CHECK(m.histogram.data() == out_data);           // the caller's vector kept its storage
    CHECK(m.sat_pixels == 9);
}

TEST_CASE("measure: codes above the top code are refused, not dropped", "[tuner][metrics]")
{
    cv::Mat img(8, 8, CV_16U, cv::Scalar(10));
    img.at<std::uint16_t>(3, 3) = 1024;  // not a 10-bit code
    MetricsEngine e(10, 0, make_criterion("corr"));
    CHECK_THROWS_AS(e.measure(img), std::out_of_range);
}

TEST_CASE("measure: wrong frame types are refused", "[tuner][metrics]")
{
    MetricsEngine e10(10, 0, make_criterion("corr"));
    CHECK_THROWS_AS(e10.measure(cv::Mat(4, 4, CV_8U, cv::Scalar(1))), std::invalid_argument);
    CHECK_THROWS_AS(e10.measure(cv::Mat(4, 4, CV_32F, cv::Scalar(1))), std::invalid_argument);
    CHECK_THROWS_AS(e10.measure(cv::Mat(4, 4, CV_16UC3)), std::invalid_argument);
    CHECK_THROWS_AS(e10.measure(cv::Mat()), std::invalid_argument);
}

TEST_CASE("MetricsEngine: bad bin counts name tuner.histogram_bins", "[tuner][metrics]")
{
    CHECK_THROWS_WITH(MetricsEngine(8, 512, make_criterion("corr")),
                      Contains("tuner.histogram_bins") && Contains("512"));
    CHECK_THROWS_WITH(MetricsEngine(8, 100, make_criterion("corr")), Contains("tuner.histogram_bins"));
    CHECK_THROWS_AS(MetricsEngine(8, 1, make_criterion("corr")), sehdr::config::ConfigError);
    CHECK(MetricsEngine(10, 0, make_criterion("corr")).bins() == 256);  // the 8-bit grid
    CHECK(MetricsEngine(10, 1024, make_criterion("corr")).bins() == 1024);
    CHECK(MetricsEngine(6, 0, make_criterion("corr")).bins() == 64);
    CHECK_THROWS_AS(MetricsEngine(17, 0, make_criterion("corr")), std::invalid_argument);
    CHECK_THROWS_AS(MetricsEngine(8, 0, nullptr), std::invalid_argument);
}

TEST_CASE("measure: row bands in parallel give the same histogram as one calcHist call", "[tuner][metrics]")
{
    cv::RNG rng(9);
    cv::Mat img(241, 321, CV_16U);  // odd sizes: bands of unequal height
    rng.fill(img, cv::RNG::UNIFORM, 0, 1024);
    img(cv::Rect(10, 10, 100, 50)).setTo(1023);
    MetricsEngine one(10, 0, make_criterion("corr"), 1);
    const FrameMetrics ref = one.measure(img);
    CHECK(one.bands_for(img.total()) == 1);
    for (int threads : {2, 3, 7, 0}) {
        INFO("histogram_threads " << threads);
        MetricsEngine e(10, 0, make_criterion("corr"), threads);
        const FrameMetrics m = e.measure(img);
        CHECK(m.histogram == ref.histogram);
        CHECK(m.sat_pixels == ref.sat_pixels);
        CHECK(m.corr == ref.corr);
    }
    // Auto: at most one band per 32768 pixels (QVGA: 2), never more than OpenCV's threads.
    MetricsEngine autob(8, 0, make_criterion("corr"), 0);
    CHECK(autob.bands_for(320 * 240) == std::min(2, std::max(1, cv::getNumThreads())));
    CHECK(autob.bands_for(1000) == 1);
    CHECK_THROWS_WITH(MetricsEngine(8, 0, make_criterion("corr"), -1), Contains("tuner.histogram_threads"));
}

namespace {
// Mid-tread code of a normalised signal x in [0, 1] (0 = dark, 1 = saturation
// voltage) for a `bits` ADC: the column ADC's transfer, written here again.
int code_of(double x, int bits)
{
    const int top = (1 << bits) - 1;
    return std::clamp(static_cast<int>(std::lround(x * top)), 0, top);
}
cv::Mat frame_at_bits(const cv::Mat_<double>& x, int bits)
{
    cv::Mat codes(x.size(), bits <= 8 ? CV_8U : CV_16U);
    for (int y = 0; y < x.rows; ++y)
        for (int i = 0; i < x.cols; ++i) {
            const int c = code_of(x(y, i), bits);
            if (bits <= 8)
                codes.at<std::uint8_t>(y, i) = static_cast<std::uint8_t>(c);
            else
                codes.at<std::uint16_t>(y, i) = static_cast<std::uint16_t>(c);
        }
    return codes;
}
}  // namespace

TEST_CASE("decision grid: the same voltages at 8, 10, 12, 14 and 16 bits give the same corr "
          "and sat to within the pixels at 8-bit level boundaries",
          "[tuner][metrics][bits]")
{
    // Smooth log-normal-ish signals plus a clipped area: the situation of a
    // tuned frame.  A fine code is split over the two 8-bit levels it
    // straddles; only pixels in such straddling codes can land elsewhere than
    // at 8 bits, so the histogram differs by at most their count.
    cv::RNG rng(3);
    cv::Mat_<double> x(240, 320);
    for (int y = 0; y < x.rows; ++y)
        for (int i = 0; i < x.cols; ++i) x(y, i) = std::clamp(std::exp(rng.gaussian(0.8) - 1.6), 0.0, 1.0);
    x(cv::Rect(200, 20, 60, 40)).setTo(1.0);  // clipped window
    MetricsEngine e8(8, 0, make_criterion("corr"));
    const FrameMetrics m8 = e8.measure(frame_at_bits(x, 8));
    REQUIRE(m8.sat_pixels >= 2400);
    for (int bits : {10, 12, 14, 16}) {
        INFO(bits << " bits");
        MetricsEngine e(bits, 0, make_criterion("corr"));
        REQUIRE(e.folded());
        REQUIRE(e.bins() == 256);
        const cv::Mat codes = frame_at_bits(x, bits);
        const FrameMetrics m = e.measure(codes);
        // Pixels whose level differs from the 8-bit code, counted independently.
        const int top = (1 << bits) - 1;
        long moved = 0;
        for (int y = 0; y < x.rows; ++y)
            for (int i = 0; i < x.cols; ++i) {
                const int k = code_of(x(y, i), bits);
                const int level = static_cast<int>(std::lround(255.0 * k / top));
                moved += level != code_of(x(y, i), 8);
            }
        // Double rounding moves at most (255/top)/(1/1) of a level per pixel,
        // so only a ~255/top fraction of the pixels, each by one level.
        CHECK(moved <= static_cast<long>(x.total() * 2.0 * 255.0 / top) + 10);
        long diff = 0;
        for (int j = 0; j < 256; ++j) diff += std::lround(std::abs(m.histogram[j] - m8.histogram[j]));
        CHECK(diff <= 2 * moved);
        CHECK(std::abs(m.sat_pixels - m8.sat_pixels) <= moved);
        // A one-level move of a fraction f of the pixels changes corr by O(f/256).
        // (measured: 1.3e-4 at 10 bits; the moved fraction scales as 1/top).
        CHECK(m.corr == Approx(m8.corr).margin(2e-4 * 4095.0 / top + 1e-5));
        // Explicit bins keep the old reading: one bin per code, sat at the top code.
        MetricsEngine raw(bits, 1 << bits, make_criterion("corr"));
        const FrameMetrics r = raw.measure(codes);
        long at_top = 0;
        for (int y = 0; y < x.rows; ++y)
            for (int i = 0; i < x.cols; ++i) at_top += code_of(x(y, i), bits) == top;
        CHECK(r.sat_pixels == at_top);
        CHECK(at_top <= m.sat_pixels);  // the grid's top level holds the top code and more
        CHECK(r.histogram.size() == static_cast<std::size_t>(1) << bits);
    }
}

TEST_CASE("decision grid: each code's count is split over the 8-bit levels it overlaps", "[tuner][metrics][bits]")
{
    // 12 bits, one pixel per code: the code intervals [k − 1/2, k + 1/2]·255/4095
    // tile the signal axis, so every interior 8-bit level receives exactly its
    // width in codes, 4095/255, and the end levels (half width, plus half of the
    // end code's own interval) 1/2 + (1/2)·4095/255.  Conservation: 4096 pixels.
    cv::Mat codes(64, 64, CV_16U);
    for (int k = 0; k < 4096; ++k) codes.at<std::uint16_t>(k / 64, k % 64) = static_cast<std::uint16_t>(k);
    MetricsEngine e(12, 0, make_criterion("corr"));
    const FrameMetrics m = e.measure(codes);
    REQUIRE(m.histogram.size() == 256);
    double sum = 0.0;
    for (int j = 0; j < 256; ++j) {
        INFO("level " << j);
        const double want = (j == 0 || j == 255) ? 0.5 + 0.5 * 4095.0 / 255.0 : 4095.0 / 255.0;
        CHECK(m.histogram[static_cast<std::size_t>(j)] == Approx(want).epsilon(1e-5));
        sum += m.histogram[static_cast<std::size_t>(j)];
    }
    CHECK(sum == Approx(4096.0).epsilon(1e-6));
    // sat: the codes whose centre rounds to the top level, 4087..4095
    // (255·4087/4095 = 254.502, 255·4086/4095 = 254.44).
    CHECK(m.sat_pixels == 9);
}
