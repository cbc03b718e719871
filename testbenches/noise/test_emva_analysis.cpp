// The EMVA 1288 evaluation and the quantization-aware photon-transfer fit on
// synthetic series with known answers (no simulation): Gaussian pixels of a
// given gain, dark noise and non-uniformity, rounded to integer codes.
#include "noise/emva_analysis.hpp"
#include "noise/emva_quantization.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <random>

using namespace sehdr::noise;

namespace {

struct Truth {
    double K = 2e-3;  // DN/e-
    double eta = 0.12;
    double sigma0_dn = 3.0;  // temporal dark noise before quantization (DN)
    double dark_dn = 20.3;   // dark level (DN)
    double prnu = 0.01, dsnu_dn = 0.5;
    double sat_dn = 3000;  // the signal clips at dark + sat_dn (top code)
    int w = 160, h = 120, points = 60, L = 16;
};

// One frame: pixel levels gain_i * signal + offset_i, temporal noise
// sigma0^2 + K * signal, rounded and clipped at the top code.
cv::Mat frame(const Truth& t, const cv::Mat& gain, const cv::Mat& offset, double signal_dn, std::mt19937_64& rng)
{
    std::normal_distribution<double> n01;
    cv::Mat out(t.h, t.w, CV_16U);
    const double top = t.dark_dn + t.sat_dn;
    for (int y = 0; y < t.h; ++y)
        for (int x = 0; x < t.w; ++x) {
            const double s = gain.at<double>(y, x) * signal_dn;
            const double sd = std::sqrt(t.sigma0_dn * t.sigma0_dn + t.K * s);
            const double v = std::min(offset.at<double>(y, x) + s + sd * n01(rng), top);
            out.at<std::uint16_t>(y, x) = std::uint16_t(std::clamp(std::round(v), 0.0, 65535.0));
        }
    return out;
}

emva::Series synthetic(const Truth& t, std::uint64_t seed)
{
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> n01;
    cv::Mat gain(t.h, t.w, CV_64F), offset(t.h, t.w, CV_64F);
    for (int y = 0; y < t.h; ++y)
        for (int x = 0; x < t.w; ++x) {
            gain.at<double>(y, x) = 1 + t.prnu * n01(rng);
            offset.at<double>(y, x) = t.dark_dn + t.dsnu_dn * n01(rng);
        }
    emva::Series s;
    s.dark = emva::pair_stats(frame(t, gain, offset, 0, rng), frame(t, gain, offset, 0, rng));
    for (int k = 1; k <= t.points; ++k) {
        const double sig = 1.1 * t.sat_dn * k / t.points;  // up to 10 % beyond saturation
        s.photons.push_back(sig / (t.K * t.eta));
        s.bright.push_back(emva::pair_stats(frame(t, gain, offset, sig, rng), frame(t, gain, offset, sig, rng)));
    }
    std::vector<cv::Mat> d, b;
    for (int i = 0; i < t.L; ++i) {
        d.push_back(frame(t, gain, offset, 0, rng));
        b.push_back(frame(t, gain, offset, 0.5 * t.sat_dn, rng));
    }
    s.spatial_dark = emva::spatial_stats(d);
    s.spatial_bright = emva::spatial_stats(b);
    return s;
}

}  // namespace

TEST_CASE("emva saturation index: the variance maximum, not fooled by one noisy dip", "[noise][emva][analysis]")
{
    CHECK(emva::saturation_index({1, 2, 3, 4, 5, 1, 0.1, 0}) == 4);
    CHECK(emva::saturation_index({1, 2, 3, 2.9, 5, 4.8, 0.1}) == 4);  // one dip below the peak: kept going
    CHECK(emva::saturation_index({1, 2, 3, 4, 5}) == 4);              // never saturated: the last point
    CHECK(emva::saturation_index({5, 4, 3}) == 0);
    CHECK(emva::saturation_index({1.0, 1.5, 1.8, 1.0, 0.5}) == 2);  // stops above two darker points
    CHECK(emva::saturation_index({2, 1.5, 1.8, 1.0, 0.5}) == 0);    // a darker point at the candidate's level: goes on
}

TEST_CASE("emva evaluate: a 16-bit-like series gives back the true gain, QE, dark noise, DSNU, PRNU",
          "[noise][emva][analysis]")
{
    const Truth t;
    const auto s = synthetic(t, 11);
    const auto r = emva::evaluate(s);
    // sigma0 = 3 DN: far above the quantization limit, Sheppard's 1/12 is exact.
    CHECK_FALSE(r.quantization_limited);
    CHECK(r.K_dn_per_e == Approx(t.K).epsilon(0.02));
    CHECK(r.eta == Approx(t.eta).epsilon(0.02));
    CHECK(r.sigma_d_e == Approx(std::sqrt(t.sigma0_dn * t.sigma0_dn) / t.K).epsilon(0.03));
    // Saturation: the variance collapses at the top code; the first point past
    // it (signal 1.1 sat k/points) that clips most pixels is at 3000 DN.
    const double sat_signal = s.bright[r.index_saturation].mean_dn - s.dark.mean_dn;
    CHECK(sat_signal == Approx(t.sat_dn).epsilon(0.04));
    CHECK(r.u_e_sat == Approx(r.eta * s.photons[r.index_saturation]));
    CHECK(r.dsnu_dn == Approx(t.dsnu_dn).epsilon(0.05));
    CHECK(r.prnu_percent == Approx(100 * t.prnu).epsilon(0.05));
    CHECK(std::fabs(r.linearity_error_percent) < 0.3);
    // SNR = 1 threshold from the exact equation and the DR from it.
    const double se = r.sigma_y_dark_dn / r.K_dn_per_e;
    CHECK(r.u_e_min == Approx(0.5 + std::sqrt(se * se + 0.25)));
    CHECK(r.dr_db == Approx(20 * std::log10(r.u_p_sat / r.u_p_min)));
}

TEST_CASE("emva evaluate: below 0.49 DN the dark noise is the standard's quantization limit", "[noise][emva][analysis]")
{
    Truth t;
    t.sigma0_dn = 0.1;
    t.dsnu_dn = 0.05;
    t.sat_dn = 250;
    t.K = 1.7e-3;
    const auto s = synthetic(t, 12);
    const auto r = emva::evaluate(s);
    CHECK(r.quantization_limited);
    CHECK(r.measured_dark_var_dn2 < emva::kDarkVarianceFloor_dn2);
    CHECK(r.sigma_y_dark_dn == Approx(std::sqrt(0.24)));
    CHECK(r.sigma_d_e == Approx(std::sqrt(0.24 - 1.0 / 12) / r.K_dn_per_e));
}

TEST_CASE("quantized variance: Sheppard's limit, the noiseless limits and a Monte Carlo cross-check",
          "[noise][emva][analysis]")
{
    CHECK(emva::quantized_variance(4.0, 10.3, 0.0) == Approx(4.0 + 1.0 / 12).epsilon(1e-6));
    // Computed from the CDF below 1.5 LSB (Sheppard above): continuous at the switch.
    CHECK(emva::quantized_variance(1.0, 10.3, 0.0) == Approx(1.0 + 1.0 / 12).epsilon(1e-6));
    CHECK(std::fabs(emva::quantized_variance(1.4999 * 1.4999, 3.5, 0.0) - (1.4999 * 1.4999 + 1.0 / 12)) < 1e-9);
    CHECK(emva::quantized_variance(0.0, 5.0, 0.0) == 0.0);
    CHECK(emva::quantized_variance(1e-8, 5.5, 0.0) == Approx(0.25).epsilon(1e-3));  // 5 or 6, half each
    // A small noise with levels spread over many LSB: phase-averaged, the mean
    // variance is NOT sigma^2 + 1/12 (that holds only for sigma >~ 0.5 LSB).
    const double wide = emva::quantized_variance(0.01, 7.0, 3.0);
    CHECK(wide < 0.01 + 1.0 / 12 - 0.02);
    // Monte Carlo: sigma 0.3 DN, levels N(3.2, 0.2^2): pixel temporal variances averaged.
    std::mt19937_64 rng(5);
    std::normal_distribution<double> n01;
    double acc = 0;
    const int pixels = 10000, frames = 200;
    for (int p = 0; p < pixels; ++p) {
        const double mu = 3.2 + 0.2 * n01(rng);
        double s1 = 0, s2 = 0;
        for (int f = 0; f < frames; ++f) {
            const double q = std::round(mu + 0.3 * n01(rng));
            s1 += q, s2 += q * q;
        }
        acc += (s2 - s1 * s1 / frames) / (frames - 1);
    }
    CHECK(emva::quantized_variance(0.09, 3.2, 0.2) == Approx(acc / pixels).epsilon(0.01));
}

TEST_CASE("quantization-aware fit recovers K and the dark noise where the standard's K is biased",
          "[noise][emva][analysis]")
{
    // The 8-bit prototype's regime: shot noise below 0.7 DN up to saturation,
    // dark noise 0.13 DN (a sixth of an LSB).
    Truth t;
    t.K = 1.66e-3;
    t.sigma0_dn = 0.135;
    t.dark_dn = 6.6;
    t.dsnu_dn = 0.08;
    t.sat_dn = 247;
    t.points = 100;
    t.w = 320;
    t.h = 240;
    const auto s = synthetic(t, 13);
    const auto r = emva::evaluate(s);
    const auto q = emva::fit_quantized_ptc(s, r);
    INFO("standard K " << r.K_dn_per_e << ", corrected " << q.K_dn_per_e << ", sigma0 " << std::sqrt(q.sigma0_dn2));
    REQUIRE(q.ok);
    CHECK(r.quantization_limited);
    CHECK(std::fabs(r.K_dn_per_e / t.K - 1) > 0.05);   // the standard's treatment is biased here...
    CHECK(q.K_dn_per_e == Approx(t.K).epsilon(0.03));  // ...the exact quantizer model is not
    CHECK(std::sqrt(q.sigma0_dn2) == Approx(t.sigma0_dn).epsilon(0.15));
    CHECK(q.rms_relative_residual < 0.1);
}
