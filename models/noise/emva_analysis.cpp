#include "noise/emva_analysis.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>

namespace sehdr::noise::emva {

PairStats pair_stats(const cv::Mat& a_in, const cv::Mat& b_in)
{
    cv::Mat a, b;
    a_in.convertTo(a, CV_64F);
    b_in.convertTo(b, CV_64F);
    const double ma = cv::mean(a)[0], mb = cv::mean(b)[0];
    const cv::Mat d = a - b;
    PairStats p;
    p.mean_dn = 0.5 * (ma + mb);
    // Half the mean squared difference, less the part due to a change of the
    // mean level between the two frames (illumination drift).
    p.var_dn2 = 0.5 * cv::mean(d.mul(d))[0] - 0.5 * (ma - mb) * (ma - mb);
    return p;
}

SpatialStats spatial_stats(const std::vector<cv::Mat>& frames)
{
    if (frames.size() < 2) throw std::invalid_argument("EMVA 1288 spatial series: fewer than 2 images");
    const int rows = frames[0].rows, cols = frames[0].cols;
    cv::Mat sum(rows, cols, CV_64F, cv::Scalar(0)), sq(rows, cols, CV_64F, cv::Scalar(0));
    for (const auto& f : frames) {
        cv::Mat d;
        f.convertTo(d, CV_64F);
        sum += d;
        sq += d.mul(d);
    }
    const double L = double(frames.size()), n = double(sum.total());
    SpatialStats s;
    s.frames = int(frames.size());
    s.average = sum / L;
    // Per-pixel temporal variance over the stack, unbiased (L - 1).
    const cv::Mat pixel_var = (sq - sum.mul(sum) / L) / (L - 1);
    s.stack_temporal_var_dn2 = cv::mean(pixel_var)[0];
    cv::Scalar m, sd;
    cv::meanStdDev(s.average, m, sd);
    s.mean_dn = m[0];
    s.measured_var_dn2 = sd[0] * sd[0] * n / (n - 1);
    // The average of L frames still holds 1/L of the temporal variance.
    s.spatial_var_dn2 = s.measured_var_dn2 - s.stack_temporal_var_dn2 / L;
    return s;
}

std::size_t saturation_index(const std::vector<double>& v)
{
    if (v.empty()) return 0;
    // Walking down from the brightest point, the candidate follows each point
    // as long as that point or the next darker one reaches the candidate's
    // variance; it stops where both fall below it.  The same rule as the
    // reference implementation, so both pick the same point on the same data.
    double cand = 0;
    std::size_t icand = 0;
    for (std::size_t k = v.size(); k-- > 0;) {
        const double darker = v[k > 0 ? k - 1 : (v.size() > 1 ? 1 : 0)];
        if (v[k] >= cand || darker >= cand) {
            cand = v[k];
            icand = k;
        } else {
            break;
        }
    }
    return icand;
}

namespace {

// Least-squares slope of y = s x (no offset) over [0, last].
double slope_through_origin(const std::vector<double>& x, const std::vector<double>& y, std::size_t last)
{
    double sxy = 0, sxx = 0;
    for (std::size_t k = 0; k <= last; ++k) {
        sxy += x[k] * y[k];
        sxx += x[k] * x[k];
    }
    return sxx > 0 ? sxy / sxx : 0.0;
}

}  // namespace

LinearResult evaluate(const Series& s)
{
    const std::size_t n = s.bright.size();
    if (n < 2 || s.photons.size() != n)
        throw std::invalid_argument("EMVA 1288 series: fewer than 2 illuminated points");
    std::vector<double> sig(n), dvar(n), var(n);
    for (std::size_t k = 0; k < n; ++k) {
        sig[k] = s.bright[k].mean_dn - s.dark.mean_dn;
        var[k] = s.bright[k].var_dn2;
        dvar[k] = var[k] - s.dark.var_dn2;
    }
    LinearResult r;
    r.index_saturation = saturation_index(var);
    const double sig_sat = sig[r.index_saturation];
    if (!(sig_sat > 0)) throw std::invalid_argument("EMVA 1288 series: no signal above dark at saturation");

    // Sensitivity fits: every point up to the last one at or below 70 % of the
    // saturation signal, fitted through the origin.
    bool any = false;
    for (std::size_t k = 0; k < n; ++k)
        if (sig[k] <= 0.7 * sig_sat) r.index_fit_max = k, any = true;
    if (!any) throw std::invalid_argument("EMVA 1288 series: no point below 70 % of saturation");
    r.K_dn_per_e = slope_through_origin(sig, dvar, r.index_fit_max);
    r.R_dn_per_photon = slope_through_origin(s.photons, sig, r.index_fit_max);
    if (!(r.K_dn_per_e > 0)) throw std::invalid_argument("EMVA 1288 series: the photon transfer has no positive slope");
    r.eta = r.R_dn_per_photon / r.K_dn_per_e;

    // Temporal dark noise, quantization-limited below 0.49 DN.
    r.measured_dark_var_dn2 = s.dark.var_dn2;
    r.quantization_limited = s.dark.var_dn2 < kDarkVarianceFloor_dn2;
    const double s2d = std::max(s.dark.var_dn2, kDarkVarianceFloor_dn2);
    r.sigma_y_dark_dn = std::sqrt(s2d);
    r.sigma_d_e = std::sqrt(s2d - kQuantizationVariance_dn2) / r.K_dn_per_e;

    // Absolute sensitivity threshold: SNR = 1, i.e. mu_e = sqrt(sigma_y.dark^2/K^2 + mu_e)
    // solved exactly (the first-order form sigma_y.dark/K + 1/2 differs by < 1/(8 sigma) e-).
    r.u_e_min = 0.5 + std::sqrt(s2d / (r.K_dn_per_e * r.K_dn_per_e) + 0.25);
    r.u_p_min = r.u_e_min / r.eta;
    r.u_p_sat = s.photons[r.index_saturation];
    r.u_e_sat = r.eta * r.u_p_sat;
    r.snr_max = std::sqrt(r.u_e_sat);
    r.snr_max_db = 20 * std::log10(r.snr_max);
    r.dr_db = 20 * std::log10(r.u_p_sat / r.u_p_min);

    // Non-uniformities from the spatial series (temporal part removed).
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double s2_dark = s.spatial_dark.spatial_var_dn2, s2_bright = s.spatial_bright.spatial_var_dn2;
    r.dsnu_dn = s2_dark >= 0 ? std::sqrt(s2_dark) : nan;
    r.dsnu_e = r.dsnu_dn / r.K_dn_per_e;
    const double dmu = s.spatial_bright.mean_dn - s.spatial_dark.mean_dn;
    r.prnu_percent = (s2_bright >= s2_dark && dmu > 0) ? 100.0 * std::sqrt(s2_bright - s2_dark) / dmu : nan;

    // Linearity: 5 % .. 95 % of the saturation signal, fitted so that the
    // relative deviations are least squares (weights 1/y^2).
    bool lo_found = false;
    for (std::size_t k = 0; k < n; ++k) {
        if (!lo_found && sig[k] >= 0.05 * sig_sat) r.index_linearity_min = k, lo_found = true;
        if (sig[k] <= 0.95 * sig_sat) r.index_linearity_max = k;
    }
    double sw = 0, swx = 0, swy = 0, swxx = 0, swxy = 0;
    for (std::size_t k = r.index_linearity_min; k <= r.index_linearity_max && lo_found; ++k) {
        if (!(sig[k] > 0)) continue;
        const double w = 1.0 / (sig[k] * sig[k]), x = s.photons[k];
        sw += w, swx += w * x, swy += w * sig[k], swxx += w * x * x, swxy += w * x * sig[k];
    }
    const double det = sw * swxx - swx * swx;
    if (det > 0) {
        r.linearity_slope = (sw * swxy - swx * swy) / det;
        r.linearity_offset = (swy - r.linearity_slope * swx) / sw;
        bool first = true;
        for (std::size_t k = r.index_linearity_min; k <= r.index_linearity_max; ++k) {
            const double f = r.linearity_slope * s.photons[k] + r.linearity_offset;
            const double d = 100.0 * (sig[k] - f) / f;
            r.linearity_error_min_percent = first ? d : std::min(r.linearity_error_min_percent, d);
            r.linearity_error_max_percent = first ? d : std::max(r.linearity_error_max_percent, d);
            first = false;
        }
        r.linearity_error_percent = 0.5 * (r.linearity_error_max_percent - r.linearity_error_min_percent);
    }
    return r;
}

}  // namespace sehdr::noise::emva
