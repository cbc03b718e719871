#include "tuner/cdf_criteria.hpp"

#include "tuner/hist_correlation.hpp"
#include "tuner/histogram_math.hpp"

#include <algorithm>
#include <cmath>

namespace sehdr::tuner {

double PinnedCdfCorrelation::evaluate(const cv::Mat& hist) const
{
    const HistView v = hist_view(hist);
    const int n = v.bins + 1;
    if (ideal_.cols != n) {  // first frame or a new bin count: (re)build the ideal
        ideal_.create(1, n, CV_32F);
        float* r = ideal_.ptr<float>();
        for (int j = 0; j < n; ++j) r[j] = static_cast<float>(static_cast<double>(j) / v.bins);
    }
    cdf_.create(1, n, CV_32F);  // no-op after the first frame
    float* c = cdf_.ptr<float>();
    c[0] = 0.0f;  // the pinned origin C[-1]
    double cum = 0.0;
    for (int j = 0; j < v.bins; ++j) {
        cum += v.h[j];
        c[j + 1] = static_cast<float>(cum / v.total);
    }
    // The paper's tool: OpenCV's correlation (the same value, without
    // libopencv_imgproc), on the CDF instead of the histogram.
    return correl_like_opencv(c, ideal_.ptr<float>(), n);
}

namespace {
// Σ|C − R| and max|C − R| over j = 0..B-1, in double.
struct CdfDistance {
    double sum_abs = 0.0, max_abs = 0.0;
};
CdfDistance cdf_distance(const HistView& v)
{
    CdfDistance d;
    double cum = 0.0;
    for (int j = 0; j < v.bins; ++j) {
        cum += v.h[j];
        const double diff = std::abs(cum / v.total - static_cast<double>(j + 1) / v.bins);
        d.sum_abs += diff;
        d.max_abs = std::max(d.max_abs, diff);
    }
    return d;
}
}  // namespace

double EarthMoverQuality::evaluate(const cv::Mat& hist) const
{
    const HistView v = hist_view(hist);
    const double w1 = cdf_distance(v).sum_abs / v.bins;  // in units of the full code range
    return 1.0 - 2.0 * w1;
}

double KolmogorovSmirnovQuality::evaluate(const cv::Mat& hist) const
{
    return 1.0 - cdf_distance(hist_view(hist)).max_abs;
}

}  // namespace sehdr::tuner
