// EMVA 1288 Release 4.0 linear-model evaluation of a photon-transfer series
// taken at one exposure time with the illumination varied: the figures the
// standard defines, computed the way the standard and its reference
// implementation (EMVA1288/emva1288) compute them, so that a report of the
// model can be compared with any camera's datasheet.  The project's own
// quantization-aware estimates live in emva_quantization.hpp, apart from these
// (docs/models/noise_and_characterization.md, section 3).
#pragma once

#include <opencv2/core.hpp>

#include <cstddef>
#include <vector>

namespace sehdr::noise::emva {

// Quantization noise variance the standard subtracts (DN^2): uniform over one LSB.
inline constexpr double kQuantizationVariance_dn2 = 1.0 / 12.0;
// Release 4.0: a temporal dark variance below this (DN^2) is taken as this,
// i.e. sigma_y.dark >= 0.49 DN: below it the dark noise is quantization-limited.
inline constexpr double kDarkVarianceFloor_dn2 = 0.24;

// A temporal pair at one level: mean of both images (DN) and the standard's
// variance estimate 1/2 mean((a-b)^2) - 1/2 (mean a - mean b)^2 (DN^2).
struct PairStats {
    double mean_dn = 0, var_dn2 = 0;
};
PairStats pair_stats(const cv::Mat& a, const cv::Mat& b);

// A spatial series of L >= 2 images at one level.
struct SpatialStats {
    int frames = 0;                     // L
    double mean_dn = 0;                 // mean of the average image
    double measured_var_dn2 = 0;        // spatial variance of the average image (N - 1 normalised)
    double stack_temporal_var_dn2 = 0;  // mean over pixels of each pixel's temporal variance (L - 1)
    double spatial_var_dn2 = 0;         // measured - stack / L: the temporal part removed (may be < 0)
    cv::Mat average;                    // CV_64F average image
};
SpatialStats spatial_stats(const std::vector<cv::Mat>& frames);

// The measured series (points in increasing illumination).
struct Series {
    std::vector<double> photons;    // mu_p per point: mean photons per pixel in the exposure
    std::vector<PairStats> bright;  // one temporal pair per point
    PairStats dark;                 // the dark temporal pair
    SpatialStats spatial_dark, spatial_bright;
};

struct LinearResult {
    std::size_t index_saturation = 0;  // point taken as saturation
    std::size_t index_fit_max = 0;     // last point of the K and R fits (<= 70 % of saturation)
    std::size_t index_linearity_min = 0, index_linearity_max = 0;  // 5 % .. 95 % of saturation
    double K_dn_per_e = 0;              // system gain: zero-offset fit of the photon transfer
    double R_dn_per_photon = 0;         // responsivity: zero-offset fit
    double eta = 0;                     // quantum efficiency R / K (fraction)
    double measured_dark_var_dn2 = 0;   // s2_y.dark as measured
    double sigma_y_dark_dn = 0;         // after the Release 4.0 floor
    bool quantization_limited = false;  // the floor was applied
    double sigma_d_e = 0;               // sqrt(sigma_y.dark^2 - 1/12) / K
    double u_p_min = 0, u_e_min = 0;    // absolute sensitivity threshold (photons, electrons)
    double u_p_sat = 0, u_e_sat = 0;    // saturation capacity
    double snr_max = 0, snr_max_db = 0;
    double dr_db = 0;                // 20 log10(u_p_sat / u_p_min)
    double dsnu_dn = 0, dsnu_e = 0;  // NaN when the spatial dark variance is negative
    double prnu_percent = 0;
    double linearity_slope = 0, linearity_offset = 0;  // mu_y - mu_y.dark = slope mu_p + offset
    double linearity_error_min_percent = 0, linearity_error_max_percent = 0;
    double linearity_error_percent = 0;  // (max - min) / 2
};

// Throws std::invalid_argument when the series cannot be evaluated (fewer
// than two points, no signal, a non-positive gain).
LinearResult evaluate(const Series& s);

// The saturation point: the maximum of the temporal variance, found going down
// from the brightest point and stopping at the first maximum that two
// consecutive darker points stay below (a single noisy dip does not stop it).
std::size_t saturation_index(const std::vector<double>& var_dn2);

}  // namespace sehdr::noise::emva
