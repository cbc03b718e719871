#include "tuner/histogram_math.hpp"

#include <opencv2/core/saturate.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace sehdr::tuner {

HistView hist_view(const cv::Mat& hist)
{
    if (hist.type() != CV_32FC1) throw std::invalid_argument("criterion: histogram must be CV_32FC1");
    if (hist.dims != 2 || (hist.rows != 1 && hist.cols != 1) || !hist.isContinuous())
        throw std::invalid_argument("criterion: histogram must be a continuous 1xB or Bx1 array");
    HistView v;
    v.h = hist.ptr<float>();
    v.bins = static_cast<int>(hist.total());
    if (v.bins < 2) throw std::invalid_argument("criterion: histogram needs at least 2 bins");
    for (int j = 0; j < v.bins; ++j) {
        if (!(v.h[j] >= 0.0f)) throw std::invalid_argument("criterion: negative or NaN count");
        v.total += v.h[j];
    }
    if (!(v.total > 0.0)) throw std::invalid_argument("criterion: histogram is empty");
    return v;
}

void equalized_histogram(const float* h, int bins, float* out)
{
    std::fill(out, out + bins, 0.0f);
    int first = 0;
    while (first < bins && h[first] <= 0.0f) ++first;
    if (first == bins) return;
    // OpenCV works on integer counts; calcHist counts are integers stored as float.
    const long long total = std::llround([&] {
        double t = 0;
        for (int j = 0; j < bins; ++j) t += h[j];
        return t;
    }());
    const long long h_first = std::llround(h[first]);
    if (h_first == total) {  // single-valued image: equalizeHist leaves it unchanged
        out[first] = h[first];
        return;
    }
    // Same arithmetic as cv::equalizeHist: float scale, int running sum, the
    // float product rounded by saturate_cast (round to nearest even, clamp).
    const float scale = (static_cast<float>(bins) - 1.f) / static_cast<float>(total - h_first);
    out[0] += h[first];  // the first occupied level maps to 0
    long long sum = 0;
    for (int j = first + 1; j < bins; ++j) {
        const long long c = std::llround(h[j]);
        sum += c;
        const int level = std::clamp(cvRound(static_cast<float>(sum) * scale), 0, bins - 1);
        out[level] += static_cast<float>(c);
    }
}

}  // namespace sehdr::tuner
