#include "tone_curve_metric.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <vector>

namespace sehdr::rc::testing {

ToneCurveNonglobality tone_curve_nonglobality(const cv::Mat_<double>& values, const cv::Mat_<double>& photocurrent_a,
                                              double rel_tol)
{
    if (values.empty() || values.size() != photocurrent_a.size())
        throw std::invalid_argument("tone_curve_nonglobality: planes empty or of different sizes");
    if (!(rel_tol >= 0.0)) throw std::invalid_argument("tone_curve_nonglobality: rel_tol must be >= 0");
    const int w = values.cols;
    const std::size_t n = values.total();
    std::vector<std::size_t> idx(n);
    std::iota(idx.begin(), idx.end(), std::size_t(0));
    auto cur = [&](std::size_t i) { return photocurrent_a(int(i / w), int(i % w)); };
    auto val = [&](std::size_t i) { return values(int(i / w), int(i % w)); };
    std::stable_sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return cur(a) < cur(b); });
    ToneCurveNonglobality r;
    double ss = 0.0;
    for (std::size_t b = 0; b < n;) {
        const double i0 = cur(idx[b]);
        std::size_t e = b + 1;
        while (e < n && cur(idx[e]) <= i0 * (1.0 + rel_tol)) ++e;
        if (e - b >= 2) {
            // Deviations from the group's first value, so that a group of equal
            // values gives exactly 0.
            const double ref = val(idx[b]);
            double sum = 0.0, mn = ref, mx = ref;
            for (std::size_t k = b; k < e; ++k) {
                const double v = val(idx[k]);
                sum += v - ref;
                mn = std::min(mn, v);
                mx = std::max(mx, v);
            }
            const double mean = sum / double(e - b);
            for (std::size_t k = b; k < e; ++k) {
                const double d = (val(idx[k]) - ref) - mean;
                ss += d * d;
                r.max_abs_dev = std::max(r.max_abs_dev, std::abs(d));
            }
            r.max_spread = std::max(r.max_spread, mx - mn);
            ++r.groups;
            r.pixels += std::int64_t(e - b);
        }
        b = e;
    }
    r.rms = r.pixels > 0 ? std::sqrt(ss / double(r.pixels)) : 0.0;
    return r;
}

}  // namespace sehdr::rc::testing
