// Scene span (dynamic range) measures.
#include <algorithm>
#include <cmath>
#include <vector>

#include "stimuli/stimulus.hpp"

namespace sehdr::stimuli {

double span_db(const cv::Mat_<double>& plane)
{
    double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
    for (int y = 0; y < plane.rows; ++y) {  // row pointers: a Mat iterator seeks per element
        const double* row = plane[y];
        for (int x = 0; x < plane.cols; ++x) {
            const double v = row[x];
            if (!(v > 0.0) || !std::isfinite(v)) continue;
            lo = std::min(lo, v);
            hi = std::max(hi, v);
        }
    }
    return hi > 0.0 ? 20.0 * std::log10(hi / lo) : 0.0;
}

double span_db_quantile(const cv::Mat_<double>& plane, double lo_fraction, double hi_fraction)
{
    std::vector<double> v;
    v.reserve(plane.total());
    for (auto it = plane.begin(); it != plane.end(); ++it)
        if (*it > 0.0 && std::isfinite(*it)) v.push_back(*it);
    if (v.empty()) return 0.0;
    const auto rank = [&](double f) {
        const double c = std::clamp(f, 0.0, 1.0) * double(v.size() - 1);
        return static_cast<std::size_t>(std::llround(c));
    };
    const std::size_t ilo = rank(lo_fraction), ihi = rank(hi_fraction);
    std::nth_element(v.begin(), v.begin() + ilo, v.end());
    const double qlo = v[ilo];
    std::nth_element(v.begin(), v.begin() + ihi, v.end());
    const double qhi = v[ihi];
    return 20.0 * std::log10(qhi / qlo);
}

}  // namespace sehdr::stimuli
