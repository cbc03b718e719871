// The project's own photon-transfer estimate beyond the EMVA 1288 linear
// model: the standard subtracts a uniform, independent 1/12 DN^2 of
// quantization noise and floors the dark variance at 0.24 DN^2, which biases K
// and hides the dark noise when the temporal noise is below about half an LSB
// (an 8-bit readout of a ~600 e-/DN pixel).  Here the measured pair variances
// are fitted with the exact mean variance of a rounded Gaussian, so K and the
// dark noise come out unbiased.  Reported in separately named keys
// (docs/models/noise_and_characterization.md, section 3.3).
#pragma once

#include "noise/emva_analysis.hpp"

#include <cstddef>

namespace sehdr::noise::emva {

// Mean temporal variance (DN^2) of codes round(mu + sigma * n), n ~ N(0, 1),
// over pixels whose noise-free levels mu are spread normally with standard
// deviation spread_dn around mean_dn (DN).  Tends to sigma2 + 1/12 when sigma
// or the spread exceeds about an LSB; to 0 for sigma -> 0 with one level.
double quantized_variance(double sigma2_dn2, double mean_dn, double spread_dn);

// Mean code and mean temporal variance of the same population.
struct QuantizedMoments {
    double mean_dn = 0, var_dn2 = 0;
};
QuantizedMoments quantized_moments(double sigma2_dn2, double mean_dn, double spread_dn);

struct QuantizedFit {
    bool ok = false;
    double K_dn_per_e = 0;
    double sigma0_dn2 = 0;   // temporal dark variance before quantization (DN^2)
    double sigma_d_e = 0;    // sqrt(sigma0_dn2) / K
    std::size_t points = 0;  // points fitted (dark + illuminated up to 70 % of saturation)
    double rms_relative_residual = 0;
    int iterations = 0;
    double R_dn_per_photon = 0;  // fitted responsivity
    double dark_level_dn = 0;    // noise-free dark level (the measured mean is biased towards a code)
    double dsnu_dn2 = 0;         // fitted spread of the dark levels (robust to hot pixels)
    double prnu_fraction = 0;    // PRNU used (the standard's, measured at 50 %)
};

// The fitted model's temporal variance (DN^2) at a number of photons.
double fitted_variance(const QuantizedFit& f, double photons);

// Fits the means and pair variances of the dark pair and of the points the
// standard's K fit uses with quantized_moments(sigma0^2 + K x_k, mu_d + x_k,
// sqrt(s_d^2 + (PRNU x_k)^2)), x_k = R mu_p,k: five parameters K, sigma0, s_d,
// R, mu_d (Levenberg-Marquardt from the standard's values).
QuantizedFit fit_quantized_ptc(const Series& s, const LinearResult& lin);

}  // namespace sehdr::noise::emva
