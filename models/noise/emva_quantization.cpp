#include "noise/emva_quantization.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <utility>
#include <vector>

namespace sehdr::noise::emva {

namespace {

constexpr double kPi = 3.14159265358979323846;

double normal_cdf(double z) { return 0.5 * std::erfc(-z / std::sqrt(2.0)); }

// Mean and temporal variance of round(mu + sigma n) for one pixel.
QuantizedMoments pixel_moments(double mu, double sigma)
{
    const double c = std::round(mu);  // codes counted from the nearest one: no cancellation
    if (!(sigma > 1e-9)) return {c, 0.0};
    // Sheppard's corrections are exact but for terms ~exp(-2 pi^2 sigma^2):
    // below 1e-19 from 1.5 LSB on (and a 16-bit shot noise spans thousands of codes).
    if (sigma >= 1.5) return {mu, sigma * sigma + kQuantizationVariance_dn2};
    const int lo = int(std::floor(mu - 8.5 * sigma - 1)) - int(c), hi = int(std::ceil(mu + 8.5 * sigma + 1)) - int(c);
    double prev = normal_cdf((c + lo - 0.5 - mu) / sigma), m1 = 0, m2 = 0;
    for (int j = lo; j <= hi; ++j) {
        const double cdf = normal_cdf((c + j + 0.5 - mu) / sigma);
        const double p = cdf - prev;
        prev = cdf;
        m1 += j * p;
        m2 += double(j) * j * p;
    }
    return {c + m1, std::max(m2 - m1 * m1, 0.0)};
}

}  // namespace

QuantizedMoments quantized_moments(double sigma2, double mean_dn, double spread_dn)
{
    const double sigma = std::sqrt(std::max(sigma2, 0.0));
    const double s = std::max(spread_dn, 0.0);
    // Both moments are periodic in the level (the mean up to the level
    // itself): average them over the phase of the levels (a wrapped normal),
    // sampled finely enough for the narrowest feature (width ~ sigma).
    if (sigma >= 1.5) return pixel_moments(mean_dn, sigma);  // phase-independent
    const int nphase = int(std::clamp(std::ceil(12.0 / std::max(sigma, 1e-6)), 64.0, 4096.0));
    if (s * nphase < 1.0) return pixel_moments(mean_dn, sigma);  // all levels within one sample
    const double base = std::floor(mean_dn), f0 = mean_dn - base;
    double wsum = 0, bias = 0, var = 0;
    for (int i = 0; i < nphase; ++i) {
        const double phi = (i + 0.5) / nphase;
        double w = 0;
        if (s < 0.3) {  // images of a narrow normal
            const int J = int(std::ceil(6 * s)) + 1;
            for (int j = -J; j <= J; ++j) {
                const double d = phi + j - f0;
                w += std::exp(-0.5 * d * d / (s * s));
            }
        } else {  // Fourier series of a wide one
            w = 1;
            for (int n = 1; n < 8; ++n) {
                const double a = std::exp(-2 * kPi * kPi * n * n * s * s);
                if (a < 1e-15) break;
                w += 2 * a * std::cos(2 * kPi * n * (phi - f0));
            }
        }
        if (!(w > 0)) continue;
        const auto m = pixel_moments(base + phi, sigma);
        wsum += w;
        bias += w * (m.mean_dn - (base + phi));
        var += w * m.var_dn2;
    }
    if (!(wsum > 0)) return pixel_moments(mean_dn, sigma);
    return {mean_dn + bias / wsum, var / wsum};
}

double quantized_variance(double sigma2, double mean_dn, double spread_dn)
{
    return quantized_moments(sigma2, mean_dn, spread_dn).var_dn2;
}

QuantizedFit fit_quantized_ptc(const Series& s, const LinearResult& lin)
{
    // Parameters: K, sigma0, dark-level spread s_d, responsivity R and the
    // noise-free dark level mu_d.  The level of point k is mu_d + R mu_p,k (the
    // photons are known; the measured means are biased towards integer codes
    // where the levels are not dithered); its spread sqrt(s_d^2 + (PRNU x)^2).
    const double prnu = std::isfinite(lin.prnu_percent) ? lin.prnu_percent / 100.0 : 0.0;
    struct Pt {
        double photons, mean, var;
    };
    std::vector<Pt> pts{{0.0, s.dark.mean_dn, s.dark.var_dn2}};
    for (std::size_t k = 0; k <= lin.index_fit_max && k < s.bright.size(); ++k)
        pts.push_back({s.photons[k], s.bright[k].mean_dn, s.bright[k].var_dn2});
    constexpr int NP = 5;
    using Theta = std::array<double, NP>;
    auto moments = [&](const Pt& p, const Theta& t) {
        const double x = t[3] * p.photons;
        return quantized_moments(t[1] * t[1] + t[0] * x, t[4] + x, std::sqrt(t[2] * t[2] + prnu * prnu * x * x));
    };
    // Variances relative (each pair variance is known to ~sqrt(2/N) of itself);
    // means against 0.01 DN + 0.2 % of the signal (the response is linear to
    // about that).
    auto residuals = [&](const Theta& t, std::vector<double>& r) {
        r.resize(2 * pts.size());
        for (std::size_t i = 0; i < pts.size(); ++i) {
            const auto m = moments(pts[i], t);
            r[2 * i] = (pts[i].var - m.var_dn2) / std::max(pts[i].var, 1e-3);
            r[2 * i + 1] = (pts[i].mean - m.mean_dn) / (0.01 + 0.002 * t[3] * pts[i].photons);
        }
    };
    auto cost = [](const std::vector<double>& r) {
        double c = 0;
        for (double v : r) c += v * v;
        return c;
    };
    QuantizedFit f;
    f.points = pts.size();
    f.prnu_fraction = prnu;
    if (pts.size() < 4 || !(lin.K_dn_per_e > 0) || !(lin.R_dn_per_photon > 0)) return f;
    const double R0 = lin.linearity_slope > 0 ? lin.linearity_slope : lin.R_dn_per_photon;
    Theta t{lin.K_dn_per_e, std::sqrt(std::max(s.dark.var_dn2 - kQuantizationVariance_dn2, 0.01)),
            std::min(std::isfinite(lin.dsnu_dn) ? lin.dsnu_dn : 0.1, 0.2), R0,
            s.dark.mean_dn + (lin.linearity_slope > 0 ? lin.linearity_offset : 0.0)};
    std::vector<double> r, rp;
    residuals(t, r);
    double c = cost(r), lambda = 1e-3;
    for (int it = 0; it < 100; ++it) {
        f.iterations = it + 1;
        // Levenberg-Marquardt with a forward-difference Jacobian.
        std::array<std::vector<double>, NP> J;
        for (int p = 0; p < NP; ++p) {
            Theta tp = t;
            const double h = 1e-6 * std::max(std::abs(t[p]), p == 4 ? 1.0 : (p == 1 || p == 2 ? 1e-2 : 1e-12));
            tp[p] += h;
            residuals(tp, rp);
            J[p].resize(r.size());
            for (std::size_t i = 0; i < r.size(); ++i) J[p][i] = (rp[i] - r[i]) / h;
        }
        double A[NP][NP] = {}, g[NP] = {};
        for (int p = 0; p < NP; ++p) {
            for (std::size_t i = 0; i < r.size(); ++i) g[p] += J[p][i] * r[i];
            for (int q = 0; q < NP; ++q)
                for (std::size_t i = 0; i < r.size(); ++i) A[p][q] += J[p][i] * J[q][i];
        }
        bool improved = false, converged = false;
        for (int tries = 0; tries < 16 && !improved; ++tries) {
            // Solve (A + lambda diag A) d = -g by Gaussian elimination.
            double M[NP][NP + 1];
            for (int p = 0; p < NP; ++p) {
                for (int q = 0; q < NP; ++q) M[p][q] = A[p][q] + (p == q ? lambda * A[p][p] : 0.0);
                M[p][NP] = -g[p];
            }
            bool singular = false;
            for (int col = 0; col < NP && !singular; ++col) {
                int piv = col;
                for (int row = col + 1; row < NP; ++row)
                    if (std::abs(M[row][col]) > std::abs(M[piv][col])) piv = row;
                if (!(std::abs(M[piv][col]) > 0)) {
                    singular = true;
                    break;
                }
                std::swap(M[piv], M[col]);
                for (int row = 0; row < NP; ++row)
                    if (row != col) {
                        const double fct = M[row][col] / M[col][col];
                        for (int q = col; q <= NP; ++q) M[row][q] -= fct * M[col][q];
                    }
            }
            if (singular) {
                lambda *= 10;
                continue;
            }
            Theta t2 = t;
            double rel = 0;
            for (int p = 0; p < NP; ++p) {
                const double d = M[p][NP] / M[p][p];
                t2[p] = t[p] + d;
                rel = std::max(rel, std::abs(d) / std::max(std::abs(t[p]), p == 4 ? 1.0 : 1e-3));
            }
            t2[0] = std::max(t2[0], 0.2 * t[0]);
            t2[1] = std::abs(t2[1]);
            t2[2] = std::abs(t2[2]);
            t2[3] = std::max(t2[3], 0.2 * t[3]);
            std::vector<double> r2;
            residuals(t2, r2);
            const double c2 = cost(r2);
            if (c2 <= c) {
                converged = rel < 1e-7;
                t = t2, r = r2, c = c2, lambda = std::max(lambda / 10, 1e-12);
                improved = true;
            } else {
                lambda *= 10;
            }
        }
        if (!improved || converged) break;  // at the minimum
    }
    f.ok = std::isfinite(c) && t[0] > 0;
    f.K_dn_per_e = t[0];
    f.sigma0_dn2 = t[1] * t[1];
    f.sigma_d_e = t[1] / t[0];
    f.dsnu_dn2 = t[2] * t[2];
    f.R_dn_per_photon = t[3];
    f.dark_level_dn = t[4];
    double rv = 0;
    for (std::size_t i = 0; i < pts.size(); ++i) rv += r[2 * i] * r[2 * i];
    f.rms_relative_residual = std::sqrt(rv / double(pts.size()));
    return f;
}

double fitted_variance(const QuantizedFit& f, double photons)
{
    const double x = f.R_dn_per_photon * photons;
    return quantized_variance(f.sigma0_dn2 + f.K_dn_per_e * x, f.dark_level_dn + x,
                              std::sqrt(f.dsnu_dn2 + f.prnu_fraction * f.prnu_fraction * x * x));
}

}  // namespace sehdr::noise::emva
