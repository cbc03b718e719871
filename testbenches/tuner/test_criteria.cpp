// Criteria on histograms whose values are worked out by hand.
#include "config/param_registry.hpp"
#include "tuner/cdf_criteria.hpp"
#include "tuner/criterion.hpp"
#include "tuner/histogram_math.hpp"
#include "tuner/literal_criteria.hpp"
#include "tuner_test_support.hpp"

#include <catch2/catch.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <limits>

using namespace sehdr::tuner;
using Catch::Matchers::Contains;
using sehdr::tuner::test::hist_one_bin;
using sehdr::tuner::test::hist_row;

namespace {
// Pearson correlation of the pinned CDF with the ideal, in double, from scratch.
double pinned_corr_by_hand(const std::vector<double>& h)
{
    const int b = static_cast<int>(h.size());
    double total = 0;
    for (double x : h) total += x;
    std::vector<double> x(b + 1, 0.0), y(b + 1, 0.0);
    for (int j = 0; j < b; ++j) x[j + 1] = x[j] + h[j] / total, y[j + 1] = (j + 1.0) / b;
    double mx = 0, my = 0;
    for (int j = 0; j <= b; ++j) mx += x[j], my += y[j];
    mx /= b + 1, my /= b + 1;
    double sxy = 0, sxx = 0, syy = 0;
    for (int j = 0; j <= b; ++j)
        sxy += (x[j] - mx) * (y[j] - my), sxx += (x[j] - mx) * (x[j] - mx), syy += (y[j] - my) * (y[j] - my);
    return sxy / std::sqrt(sxx * syy);
}

cv::Mat hist_of(const cv::Mat& img8)
{
    cv::Mat h;
    const int ch[] = {0}, sz[] = {256};
    const float r[] = {0, 256};
    const float* rs[] = {r};
    cv::calcHist(&img8, 1, ch, cv::noArray(), h, 1, sz, rs);
    return h;
}
}  // namespace

TEST_CASE("corr: a flat histogram scores exactly 1", "[tuner][criterion]")
{
    PinnedCdfCorrelation c;
    CHECK(c.evaluate(hist_row({5, 5, 5, 5})) == Approx(1.0).margin(1e-12));
    CHECK(c.evaluate(cv::Mat(256, 1, CV_32F, cv::Scalar(300))) == Approx(1.0).margin(1e-12));
}

TEST_CASE("corr: all pixels in one bin, worked by hand (B = 4)", "[tuner][criterion]")
{
    PinnedCdfCorrelation c;
    // x = (0,1,1,1,1), y = (0,.25,.5,.75,1): cov .5, var_x .8, var_y .625 -> 1/sqrt(2)
    CHECK(c.evaluate(hist_one_bin(4, 0, 100)) == Approx(1.0 / std::sqrt(2.0)).epsilon(1e-6));
    // x = (0,0,0,1,1): cov .75, var_x 1.2 -> sqrt(3)/2
    CHECK(c.evaluate(hist_one_bin(4, 2, 100)) == Approx(std::sqrt(3.0) / 2).epsilon(1e-6));
    // All saturated, x = (0,0,0,0,1): cov .5, var_x .8 -> 1/sqrt(2), like bin 0 (symmetry)
    CHECK(c.evaluate(hist_one_bin(4, 3, 100)) == Approx(1.0 / std::sqrt(2.0)).epsilon(1e-6));
}

TEST_CASE("corr: two spikes at the ends, worked by hand (B = 4)", "[tuner][criterion]")
{
    PinnedCdfCorrelation c;
    // x = (0,.5,.5,.5,1): cov .5, var_x .5 -> .5/sqrt(.5*.625) = 2/sqrt(5)
    CHECK(c.evaluate(hist_row({50, 0, 0, 50})) == Approx(2.0 / std::sqrt(5.0)).epsilon(1e-6));
}

TEST_CASE("corr: equals the Pearson correlation of the pinned CDF computed from scratch", "[tuner][criterion]")
{
    cv::RNG rng(7);
    std::vector<double> h(256);
    cv::Mat m(1, 256, CV_32F);
    for (int j = 0; j < 256; ++j) m.at<float>(j) = static_cast<float>(h[j] = rng.uniform(0, 900));
    PinnedCdfCorrelation c;
    CHECK(c.evaluate(m) == Approx(pinned_corr_by_hand(h)).epsilon(1e-6));
    // One bin at code 0 at B = 256: the pinned origin keeps it defined (no 0/0).
    std::vector<double> one(256, 0.0);
    one[0] = 76800;
    const double v = c.evaluate(hist_one_bin(256, 0, 76800));
    CHECK(v == Approx(pinned_corr_by_hand(one)).epsilon(1e-6));
    CHECK(v == Approx(0.107833).epsilon(1e-4));  // far below any real image
}

TEST_CASE("corr: a 1xB row and a Bx1 column give the same value", "[tuner][criterion]")
{
    PinnedCdfCorrelation c;
    const cv::Mat row = hist_row({1, 7, 3, 0, 9, 2, 2, 4});
    CHECK(c.evaluate(row) == c.evaluate(row.t()));
}

TEST_CASE("emd: Q = 1 - 2*W1 on hand-computed histograms", "[tuner][criterion]")
{
    EarthMoverQuality q;
    CHECK(q.evaluate(hist_row({3, 3, 3, 3})) == Approx(1.0).margin(1e-12));
    // All in bin 0: W1 = (0.75 + 0.5 + 0.25 + 0)/4 = 3/8 -> Q = 1/4 (= 1/B)
    CHECK(q.evaluate(hist_one_bin(4, 0, 10)) == Approx(0.25).margin(1e-12));
    CHECK(q.evaluate(hist_one_bin(4, 3, 10)) == Approx(0.25).margin(1e-12));
    // All in bin 2: |0-.25| + |0-.5| + |1-.75| + 0 = 1 -> W1 = 1/4 -> Q = 1/2
    CHECK(q.evaluate(hist_one_bin(4, 2, 10)) == Approx(0.5).margin(1e-12));
    // Two end spikes: .25 + 0 + .25 + 0 = .5 -> W1 = 1/8 -> Q = 3/4
    CHECK(q.evaluate(hist_row({5, 0, 0, 5})) == Approx(0.75).margin(1e-12));
    // B = 256: everything in the middle bin 128 -> W1 = 1/4; in bin 0 -> Q = 1/256
    CHECK(q.evaluate(hist_one_bin(256, 128, 76800)) == Approx(0.5).margin(1e-12));
    CHECK(q.evaluate(hist_one_bin(256, 0, 76800)) == Approx(1.0 / 256).margin(1e-12));
}

TEST_CASE("ks: 1 - max|C - R| on hand-computed histograms", "[tuner][criterion]")
{
    KolmogorovSmirnovQuality k;
    CHECK(k.evaluate(hist_row({3, 3, 3, 3})) == Approx(1.0).margin(1e-12));
    CHECK(k.evaluate(hist_one_bin(4, 0, 10)) == Approx(0.25).margin(1e-12));  // D = .75
    CHECK(k.evaluate(hist_one_bin(4, 2, 10)) == Approx(0.5).margin(1e-12));   // D = .5
    CHECK(k.evaluate(hist_row({5, 0, 0, 5})) == Approx(0.75).margin(1e-12));  // D = .25
}

TEST_CASE("flat (literal): compareHist with a flat histogram is 1.0 whatever the image",
          "[tuner][criterion][degenerate]")
{
    LiteralFlatCorrelation f;
    cv::RNG rng(3);
    cv::Mat noise(256, 1, CV_32F);
    rng.fill(noise, cv::RNG::UNIFORM, 0, 600);
    noise *= 76800.0 / cv::sum(noise)[0];             // any image of QVGA size...
    cv::Mat all_sat = hist_one_bin(256, 255, 76800);  // ...fully saturated,
    cv::Mat black = hist_one_bin(256, 0, 76800);      // ...black,
    cv::Mat spikes = cv::Mat::zeros(256, 1, CV_32F);  // ...two spikes,
    spikes.at<float>(0) = spikes.at<float>(255) = 38400;
    cv::Mat flat(256, 1, CV_32F, cv::Scalar(300));  // ...or the ideal itself
    // The flat ideal has zero variance; OpenCV returns 1.0 when the variance
    // product is below DBL_EPSILON: the criterion cannot tell images apart.
    CHECK(f.evaluate(all_sat) == 1.0);
    CHECK(f.evaluate(black) == 1.0);
    CHECK(f.evaluate(spikes) == 1.0);
    CHECK(f.evaluate(flat) == 1.0);
    CHECK(f.evaluate(hist_one_bin(1024, 1023, 76800)) == 1.0);  // 10-bit, too
    // A total not divisible by B (321x241 frame: N/B = 302.19... inexact) too.
    CHECK(f.evaluate(hist_one_bin(256, 17, 321 * 241)) == 1.0);
    cv::Mat odd = noise * (321.0 * 241.0 / 76800.0);
    CHECK(f.evaluate(odd) == 1.0);
}

TEST_CASE("flat and equalize_hist (literal): 1.0 on every histogram of the B = 4 table",
          "[tuner][criterion][degenerate]")
{
    LiteralFlatCorrelation f;
    LiteralEqualizeHistCorrelation e;
    for (const cv::Mat& h :
         {hist_row({5, 5, 5, 5}), hist_one_bin(4, 0, 20), hist_one_bin(4, 2, 20), hist_row({10, 0, 0, 10})}) {
        CHECK(f.evaluate(h) == 1.0);
        CHECK(e.evaluate(h) == Approx(1.0).margin(1e-12));
    }
}

TEST_CASE("equalized_histogram reproduces cv::equalizeHist", "[tuner][criterion]")
{
    cv::RNG rng(11);
    cv::Mat img(240, 320, CV_8U);
    rng.fill(img, cv::RNG::NORMAL, 90, 25);     // a dim, narrow histogram
    img(cv::Rect(200, 40, 80, 60)).setTo(255);  // and a saturated window
    cv::Mat eq;
    cv::equalizeHist(img, eq);
    const cv::Mat h = hist_of(img), expected = hist_of(eq);
    cv::Mat got(256, 1, CV_32F);
    equalized_histogram(h.ptr<float>(), 256, got.ptr<float>());
    CHECK(cv::norm(got, expected, cv::NORM_INF) == 0.0);
    // A single-valued image is left unchanged by equalizeHist.
    cv::Mat flat_img(10, 10, CV_8U, cv::Scalar(77)), flat_eq;
    cv::equalizeHist(flat_img, flat_eq);
    equalized_histogram(hist_of(flat_img).ptr<float>(), 256, got.ptr<float>());
    CHECK(cv::norm(got, hist_of(flat_eq), cv::NORM_INF) == 0.0);
    CHECK(got.at<float>(77) == 100.0f);
}

TEST_CASE("equalize_hist (literal): the worst images score the maximum 1.0", "[tuner][criterion][degenerate]")
{
    LiteralEqualizeHistCorrelation e;
    // A constant image is its own equalization.
    CHECK(e.evaluate(hist_one_bin(256, 200, 76800)) == Approx(1.0).margin(1e-12));
    CHECK(e.evaluate(hist_one_bin(256, 255, 76800)) == Approx(1.0).margin(1e-12));
    // Black and saturated halves: equalizeHist maps 0 -> 0 and 255 -> 255.
    cv::Mat spikes = cv::Mat::zeros(256, 1, CV_32F);
    spikes.at<float>(0) = spikes.at<float>(255) = 38400;
    CHECK(e.evaluate(spikes) == Approx(1.0).margin(1e-12));
    // A well spread, nearly flat image scores lower than those.
    cv::RNG rng(5);
    cv::Mat spread(256, 1, CV_32F);
    rng.fill(spread, cv::RNG::UNIFORM, 250, 350);
    spread.convertTo(spread, CV_32S);
    spread.convertTo(spread, CV_32F);
    CHECK(e.evaluate(spread) < 0.5);
}

TEST_CASE("make_criterion: every name builds its criterion, an unknown one names the key", "[tuner][criterion]")
{
    for (const char* n : {"corr", "emd", "ks", "flat", "equalize_hist"}) CHECK(make_criterion(n)->name() == n);
    CHECK_THROWS_WITH(make_criterion("chisq"), Contains("tuner.criterion") && Contains("chisq"));
    CHECK_THROWS_AS(make_criterion("chisq"), sehdr::config::ConfigError);
}

TEST_CASE("criteria refuse malformed histograms", "[tuner][criterion]")
{
    PinnedCdfCorrelation c;
    CHECK_THROWS_AS(c.evaluate(cv::Mat::zeros(4, 1, CV_32F)), std::invalid_argument);  // empty
    CHECK_THROWS_AS(c.evaluate(cv::Mat::ones(4, 1, CV_64F)), std::invalid_argument);   // type
    CHECK_THROWS_AS(c.evaluate(cv::Mat::ones(4, 4, CV_32F)), std::invalid_argument);   // 2-D
    CHECK_THROWS_AS(c.evaluate(cv::Mat::ones(1, 1, CV_32F)), std::invalid_argument);   // B < 2
    CHECK_THROWS_AS(c.evaluate(hist_row({1, -1, 3})), std::invalid_argument);          // < 0
}
