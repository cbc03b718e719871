// TMQI: hand-computed cases, limits and properties of the published index.
#include "quality/tmqi.hpp"

#include <catch2/catch.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>

using namespace sehdr::quality;
namespace k = sehdr::quality::tmqi_constants;

namespace {

double phi(double z) { return 0.5 * std::erfc(-z / std::sqrt(2.0)); }

// A smooth HDR gradient over `decades` decades of luminance, left to right,
// with a gentle vertical ripple so every scale has structure.
cv::Mat hdr_ramp(int w, int h, double decades)
{
    cv::Mat m(h, w, CV_64F);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            m.at<double>(y, x) = std::pow(10.0, decades * x / (w - 1)) * (1.0 + 0.3 * std::sin(y * 0.35));
    return m;
}

cv::Mat to8(const cv::Mat& v)
{
    cv::Mat o;
    v.convertTo(o, CV_8U);  // saturating, rounding
    return o;
}

}  // namespace

TEST_CASE("Q combines S and N with the published constants", "[tmqi]")
{
    CHECK(k::a + (1 - k::a) == 1.0);
    CHECK(k::scale_weight[0] + k::scale_weight[1] + k::scale_weight[2] + k::scale_weight[3] + k::scale_weight[4] ==
          Approx(1.0001).epsilon(1e-12));  // as published (rounded to 4 digits)
    // Mannos-Sakrison CSF threshold of the finest scale (sf = 16), by hand:
    const double csf = 260.0 * (0.0192 + 0.114 * 16) * std::exp(-std::pow(0.114 * 16, 1.1));
    CHECK(tmqi_sigma_threshold(16) == Approx(128 / (1.4 * csf)).epsilon(1e-14));
    // Thresholds grow towards the coarse scales, where the eye is less sensitive.
    CHECK(tmqi_sigma_threshold(1) > tmqi_sigma_threshold(2));
}

TEST_CASE("Naturalness of a flat image is zero (no contrast)", "[tmqi]")
{
    CHECK(tmqi_naturalness(cv::Mat(176, 176, CV_8U, cv::Scalar(116))) == 0.0);
}

TEST_CASE("Naturalness of an aligned two-level pattern equals the hand-computed value", "[tmqi]")
{
    // 176 = 16 blocks of 11: every block a checkerboard of lo/hi, 61 of one
    // value and 60 of the other, so its sample sd is known in closed form.
    const double lo = 90, hi = 141;
    cv::Mat m(176, 176, CV_64F);
    for (int y = 0; y < 176; ++y)
        for (int x = 0; x < 176; ++x) m.at<double>(y, x) = ((x % 11 + y % 11) % 2 == 0) ? lo : hi;
    const double n_lo = 61, n_hi = 60, n = 121;
    const double mean_block = (n_lo * lo + n_hi * hi) / n;
    const double var =
        (n_lo * (lo - mean_block) * (lo - mean_block) + n_hi * (hi - mean_block) * (hi - mean_block)) / (n - 1);
    const double sig = std::sqrt(var);
    const auto beta = [](double x) { return std::pow(x, 3.4) * std::pow(1 - x, 9.1); };  // the constant cancels
    const double mode = 3.4 / 12.5;
    const double pc = beta(sig / 64.29) / beta(mode);
    const double z = (mean_block - 115.94) / 27.99;
    const double expected = std::exp(-0.5 * z * z) * pc;
    CHECK(tmqi_naturalness(m) == Approx(expected).epsilon(1e-12));
    REQUIRE(expected > 0.1);
}

TEST_CASE("Brightness likelihood peaks at the natural mean: shifting the image away lowers N", "[tmqi]")
{
    cv::Mat base(176, 176, CV_64F);
    cv::randu(base, -40, 40);
    const double n0 = tmqi_naturalness(base + 115.94);
    CHECK(tmqi_naturalness(base + 60) < n0);
    CHECK(tmqi_naturalness(base + 200) < n0);
}

TEST_CASE("Structural fidelity: a flat image against a fine checkerboard scene, by hand", "[tmqi]")
{
    // Scene: a one-pixel checkerboard.  Level 1: its local sd (32-bit scaled)
    // is far above the threshold (p1 = 1); the flat image has sd 0, so
    // p2 = Φ(−3) and sigma12 = 0.  Levels 2-5: the 2×2 means are flat on both
    // sides, p1 = p2 = Φ(−3), and the fidelity is exactly 1.
    const int W = 176;  // 16 blocks of 11: no zero-padded edge block, so N = 0 exactly
    cv::Mat hdr(W, W, CV_64F);
    for (int y = 0; y < W; ++y)
        for (int x = 0; x < W; ++x) hdr.at<double>(y, x) = ((x + y) % 2) ? 1000.0 : 1.0;
    const cv::Mat ldr(W, W, CV_8U, cv::Scalar(128));
    const auto r = tmqi(hdr, ldr);
    const double p2 = phi(-3.0);
    const double s1 = (2 * p2 + k::c1) / (1 + p2 * p2 + k::c1);
    CHECK(r.s_local[0] == Approx(s1).epsilon(1e-9));
    for (int l = 1; l < 5; ++l) CHECK(r.s_local[l] == Approx(1.0).epsilon(1e-12));
    CHECK(r.s == Approx(std::pow(s1, 0.0448)).epsilon(1e-9));
    CHECK(r.n == 0.0);
    CHECK(r.q == Approx(k::a * std::pow(r.s, k::alpha)).epsilon(1e-12));
}

TEST_CASE("TMQI is in [0, 1] and does not depend on the scene's absolute scale", "[tmqi]")
{
    const cv::Mat hdr = hdr_ramp(240, 180, 4);
    cv::Mat lg;
    cv::log(hdr, lg);
    cv::normalize(lg, lg, 10, 245, cv::NORM_MINMAX);
    const cv::Mat ldr = to8(lg);
    const auto a = tmqi(hdr, ldr);
    const auto b = tmqi(hdr * 1e-9, ldr);
    CHECK(a.q >= 0.0);
    CHECK(a.q <= 1.0);
    CHECK(b.q == Approx(a.q).epsilon(1e-6));
    CHECK(b.s == Approx(a.s).epsilon(1e-6));
}

TEST_CASE("A log tone map of a 4-decade scene beats a linear clip and a contrast inversion", "[tmqi]")
{
    const cv::Mat hdr = hdr_ramp(240, 180, 4);
    cv::Mat lg;
    cv::log(hdr, lg);
    cv::normalize(lg, lg, 10, 245, cv::NORM_MINMAX);
    const cv::Mat log_map = to8(lg);
    // Linear, exposed for the dark end: the bright three decades clip flat.
    cv::Mat lin = hdr * (200.0 / 10.0);
    const cv::Mat linear_clip = to8(lin);
    cv::Mat inv = 255.0 - lg;
    const cv::Mat inverted = to8(inv);
    const auto q_log = tmqi(hdr, log_map), q_lin = tmqi(hdr, linear_clip), q_inv = tmqi(hdr, inverted);
    CHECK(q_log.s > q_lin.s);
    CHECK(q_log.s > q_inv.s);
    CHECK(q_log.q > q_lin.q);
    CHECK(q_log.q > q_inv.q);
}

TEST_CASE("Identical structure on both sides gives full fidelity at every scale", "[tmqi]")
{
    // Smooth scene whose local sds stay far above every threshold on both
    // sides, the image an increasing affine map of it: sigma12 = sigma1·sigma2
    // and p1 = p2 = 1 at every window, so every s_local is 1 to rounding.
    cv::Mat hdr(200, 200, CV_64F);
    for (int y = 0; y < 200; ++y)
        for (int x = 0; x < 200; ++x) hdr.at<double>(y, x) = ((x / 2 + y / 2) % 2) ? 255.0 : 0.0;
    const auto r = tmqi(hdr, hdr);
    // Level 1 and 2 see the 2-px checkerboard at full contrast; coarser
    // levels average it flat on both sides (s = 1 again).
    for (int l = 0; l < 5; ++l) CHECK(r.s_local[l] == Approx(1.0).margin(1e-9));
    CHECK(r.s == Approx(1.0).margin(1e-9));
}

TEST_CASE("Bad inputs are refused with a message", "[tmqi]")
{
    const cv::Mat ok(200, 200, CV_8U, cv::Scalar(100));
    cv::Mat hdr(200, 200, CV_64F, cv::Scalar(1.0));
    CHECK_THROWS_WITH(tmqi(hdr, ok), Catch::Contains("constant"));
    hdr.at<double>(3, 3) = 2.0;
    CHECK_THROWS_WITH(tmqi(hdr(cv::Rect(0, 0, 100, 200)), ok(cv::Rect(0, 0, 100, 200))), Catch::Contains("161"));
    CHECK_THROWS_WITH(tmqi(hdr, cv::Mat(199, 200, CV_8U, cv::Scalar(1))), Catch::Contains("size"));
    hdr.at<double>(5, 5) = std::nan("");
    CHECK_THROWS_WITH(tmqi(hdr, ok), Catch::Contains("NaN"));
    hdr.at<double>(5, 5) = -1;
    CHECK_THROWS_WITH(tmqi(hdr, ok), Catch::Contains("negative"));
}
