// The tuner's own histogram and correlation against the OpenCV functions they
// replace (cv::calcHist, cv::compareHist HISTCMP_CORREL): equal bit for bit, on
// random data and on real scenes.  The tuner's decisions depend on these
// values, so "close" is not enough.
#include "sc_test_support.hpp"
#include "tuner/cdf_criteria.hpp"
#include "tuner/code_histogram.hpp"
#include "tuner/criterion.hpp"
#include "tuner/hist_correlation.hpp"
#include "tuner/literal_criteria.hpp"
#include "tuner/metrics_engine.hpp"

#include <catch2/catch.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <string>
#include <vector>

using namespace sehdr::tuner;

namespace {

std::uint64_t bits_of(double v)
{
    std::uint64_t u = 0;
    std::memcpy(&u, &v, sizeof u);
    return u;
}
bool same_bits(double a, double b) { return bits_of(a) == bits_of(b); }

cv::Mat calc_hist(const cv::Mat& codes, int bits, int bins)
{
    cv::Mat h;
    const int ch[] = {0}, sz[] = {bins};
    const float r[] = {0.0f, static_cast<float>(1 << bits)};
    const float* rs[] = {r};
    cv::calcHist(&codes, 1, ch, cv::noArray(), h, 1, sz, rs, true, false);
    return h;
}

// Every bin of CodeHistogram equals calcHist's, as float bits.
void check_counts(const cv::Mat& codes, int bits, int bins)
{
    const cv::Mat expected = calc_hist(codes, bits, bins);
    CodeHistogram h(bits, bins);
    h.add(codes);
    std::vector<float> got(static_cast<std::size_t>(bins));
    h.write(got.data());
    REQUIRE(expected.total() == static_cast<std::size_t>(bins));
    INFO("bits " << bits << ", bins " << bins << ", " << codes.cols << "x" << codes.rows);
    CHECK(std::memcmp(got.data(), expected.ptr<float>(), got.size() * sizeof(float)) == 0);
}

// The sums in plain element order: a different rounding, to show the test can fail.
double correl_in_order(const float* a, const float* b, int n)
{
    double s1 = 0, s2 = 0, s11 = 0, s12 = 0, s22 = 0;
    for (int j = 0; j < n; ++j) {
        const double x = a[j], y = b[j];
        s12 += x * y, s1 += x, s11 += x * x, s2 += y, s22 += y * y;
    }
    const double sc = 1.0 / n, num = s12 - s1 * s2 * sc, d2 = (s11 - s1 * s1 * sc) * (s22 - s2 * s2 * sc);
    return std::abs(d2) > DBL_EPSILON ? num / std::sqrt(d2) : 1.0;
}

// The default criterion's input, built as PinnedCdfCorrelation builds it.
void pinned_cdf(const cv::Mat& hist, cv::Mat& cdf, cv::Mat& ideal)
{
    const int b = static_cast<int>(hist.total());
    cdf.create(1, b + 1, CV_32F);
    ideal.create(1, b + 1, CV_32F);
    double total = 0;
    for (int j = 0; j < b; ++j) total += hist.ptr<float>()[j];
    double cum = 0;
    cdf.ptr<float>()[0] = 0.0f;
    for (int j = 0; j < b; ++j) {
        cum += hist.ptr<float>()[j];
        cdf.ptr<float>()[j + 1] = static_cast<float>(cum / total);
    }
    for (int j = 0; j <= b; ++j) ideal.ptr<float>()[j] = static_cast<float>(static_cast<double>(j) / b);
}

// Every criterion that correlates equals compareHist on the same arrays.
void check_criteria_on(const cv::Mat& hist)
{
    cv::Mat cdf, ideal;
    pinned_cdf(hist, cdf, ideal);
    const double want_corr = cv::compareHist(cdf, ideal, cv::HISTCMP_CORREL);
    CHECK(same_bits(PinnedCdfCorrelation().evaluate(hist), want_corr));
    cv::Mat flat(hist.rows, hist.cols, CV_32F, cv::Scalar(cv::sum(hist)[0] / static_cast<double>(hist.total())));
    CHECK(same_bits(LiteralFlatCorrelation().evaluate(hist), cv::compareHist(hist, flat, cv::HISTCMP_CORREL)));
}

cv::Mat random_codes(std::mt19937_64& g, int w, int h, int bits, int kind)
{
    cv::Mat m(h, w, bits <= 8 ? CV_8UC1 : CV_16UC1);
    const double top = (1 << bits) - 1;
    std::normal_distribution<double> n(0.5 * top, 0.02 * top);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
            double v = 0;
            if (kind == 0) v = u(g) * top;                            // flat
            if (kind == 1) v = n(g);                                  // narrow peak: runs of equal bins
            if (kind == 2) v = u(g) < 0.3 ? top : u(g) * u(g) * top;  // saturated area plus a dark slope
            v = std::min(std::max(std::round(v), 0.0), top);
            if (bits <= 8)
                m.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(v);
            else
                m.at<std::uint16_t>(y, x) = static_cast<std::uint16_t>(v);
        }
    }
    return m;
}

}  // namespace

TEST_CASE("code histogram: the same float counts as cv::calcHist, 1 to 16 bits, every power-of-two bin count",
          "[tuner][metrics][opencv]")
{
    std::mt19937_64 g(10);
    for (int bits = 1; bits <= 16; ++bits) {
        for (int kind = 0; kind < 3; ++kind) {
            const cv::Mat codes = random_codes(g, 37 + kind, 23, bits, kind);
            for (int bins = 1; bins <= (1 << bits); bins *= 2)
                if (bins >= 2 || bits == 1) check_counts(codes, bits, bins);
        }
    }
}

TEST_CASE("code histogram: codes above the range are not counted, rows with a step and bands add up",
          "[tuner][metrics][opencv]")
{
    std::mt19937_64 g(11);
    // 16-bit storage, 10-bit range: codes 1024.. are outside, as for calcHist.
    cv::Mat wide = random_codes(g, 64, 40, 12, 0);
    check_counts(wide, 10, 1024);
    check_counts(wide, 10, 64);
    // 8-bit storage, 6-bit range.
    cv::Mat narrow = random_codes(g, 50, 30, 8, 0);
    check_counts(narrow, 6, 64);
    // A window of a larger frame (rows with a step, odd width).
    const cv::Mat big = random_codes(g, 200, 100, 12, 1);
    check_counts(big(cv::Rect(3, 5, 101, 77)), 12, 4096);
    // Bands summed as integers equal one pass.
    CodeHistogram whole(12, 256), a(12, 256), b(12, 256);
    whole.add(big);
    a.add(big.rowRange(0, 37));
    b.add(big.rowRange(37, 100));
    a.add(b);
    std::vector<float> w(256), s(256);
    whole.write(w.data());
    a.write(s.data());
    CHECK(w == s);
    CHECK_THROWS_AS(CodeHistogram(8, 3), std::invalid_argument);
    CHECK_THROWS_AS(CodeHistogram(17, 2), std::invalid_argument);
    CodeHistogram f(8, 256);
    CHECK_THROWS_AS(f.add(cv::Mat(4, 4, CV_32F, cv::Scalar(0))), std::invalid_argument);
}

TEST_CASE("correlation: bit for bit cv::compareHist HISTCMP_CORREL on 20000 random pairs of 1 to 1100 bins",
          "[tuner][criterion][opencv]")
{
    std::mt19937_64 g(12);
    int in_order_differs = 0, mismatches = 0;
    for (int it = 0; it < 20000; ++it) {
        const int n = 1 + static_cast<int>(g() % 1100);
        cv::Mat a(n, 1, CV_32F), b(n, 1, CV_32F);
        std::uniform_real_distribution<float> u(0.0f, 1000.0f);
        const float scale = it % 3 == 0 ? 1e-3f : (it % 3 == 1 ? 1.0f : 1e6f);
        for (int i = 0; i < n; ++i) {
            a.at<float>(i) = it % 7 == 0 ? std::floor(u(g)) : u(g) * scale;  // integer counts or fractions
            b.at<float>(i) = u(g);
        }
        const double want = cv::compareHist(a, b, cv::HISTCMP_CORREL);
        const double got = correl_like_opencv(a.ptr<float>(), b.ptr<float>(), n);
        if (!same_bits(got, want)) {
            ++mismatches;
            if (mismatches <= 5) FAIL_CHECK("n = " << n << ": " << got << " vs compareHist " << want);
        }
        in_order_differs += !same_bits(correl_in_order(a.ptr<float>(), b.ptr<float>(), n), want);
    }
    CHECK(mismatches == 0);
    // The summation order matters: the plain order misses OpenCV's value on most pairs.
    CHECK(in_order_differs > 10000);
    // Flat input: 1 by OpenCV's rule, as compareHist.
    const std::vector<float> flat(10, 3.0f), other{1, 2, 3, 4, 5, 6, 7, 8, 9, 10};
    CHECK(correl_like_opencv(flat.data(), other.data(), 10) == 1.0);
    CHECK(cv::compareHist(cv::Mat(flat), cv::Mat(other), cv::HISTCMP_CORREL) == 1.0);
}

TEST_CASE("criteria: corr and flat equal compareHist on calcHist histograms of random frames",
          "[tuner][criterion][opencv]")
{
    std::mt19937_64 g(13);
    for (int bits : {6, 8, 10, 12}) {
        for (int kind = 0; kind < 3; ++kind) {
            const cv::Mat codes = random_codes(g, 320, 24, bits, kind);
            for (int bins : {16, 64, 256}) check_criteria_on(calc_hist(codes, bits, bins));
        }
    }
}

TEST_CASE("criteria and metrics: the same values as calcHist + compareHist on real scenes (../shared)",
          "[tuner][criterion][opencv]")
{
    SKIP_WITHOUT_SHARED();
    const auto scenes = sehdr::testing::shared_dir() / "scenes";
    int frames = 0;
    // 8-bit captures of a real room at seven exposures (dark to clipped).
    for (int e = 0; e < 7; ++e) {
        const cv::Mat img =
            cv::imread((scenes / "exposure_stack_room" / ("stack_room_exp_" + std::to_string(e) + ".jpg")).string(),
                       cv::IMREAD_GRAYSCALE);
        REQUIRE(!img.empty());
        check_counts(img, 8, 256);
        check_criteria_on(calc_hist(img, 8, 256));
        check_criteria_on(calc_hist(img, 8, 64));
        MetricsEngine m(8, 0, make_criterion("corr"));
        cv::Mat cdf, ideal;
        pinned_cdf(calc_hist(img, 8, 256), cdf, ideal);
        CHECK(same_bits(m.measure(img).corr, cv::compareHist(cdf, ideal, cv::HISTCMP_CORREL)));
        ++frames;
    }
    // HDR radiance maps as 12-bit log-compressed codes (real dynamic range, long tails).
    for (const char* name : {"memorial_o876.hdr", "bottles.hdr"}) {
        const cv::Mat rgb = cv::imread((scenes / "hdr" / name).string(), cv::IMREAD_UNCHANGED);
        REQUIRE(!rgb.empty());
        cv::Mat lum;
        cv::cvtColor(rgb, lum, cv::COLOR_BGR2GRAY);
        cv::Mat logl;
        cv::log(cv::max(lum, 1e-6f), logl);
        double lo = 0, hi = 0;
        cv::minMaxLoc(logl, &lo, &hi);
        for (double gain : {1.0, 2.0, 4.0}) {  // brighter exposures clip more
            cv::Mat codes;
            logl.convertTo(codes, CV_16U, gain * 4095.0 / (hi - lo), -gain * 4095.0 * lo / (hi - lo));
            cv::min(codes, 4095, codes);
            for (int bins : {64, 256, 4096}) {
                check_counts(codes, 12, bins);
                check_criteria_on(calc_hist(codes, 12, bins));
            }
            ++frames;
        }
    }
    CHECK(frames == 13);
}
