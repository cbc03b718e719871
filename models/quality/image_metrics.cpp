#include "quality/image_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numeric>
#include <stdexcept>
#include <vector>

namespace sehdr::quality {

double histogram_entropy_bits(const cv::Mat& hist)
{
    cv::Mat h;
    hist.convertTo(h, CV_64F);
    const double n = cv::sum(h)[0];
    if (!(n > 0)) return 0.0;
    double e = 0;
    for (int i = 0; i < int(h.total()); ++i) {
        const double p = h.at<double>(i) / n;
        if (p > 0) e -= p * std::log2(p);
    }
    return e;
}

ImageFigures image_figures(const cv::Mat& img, const cv::Mat& luminance)
{
    if (img.empty() || img.type() != CV_8UC1) throw std::invalid_argument("image_figures: image must be CV_8UC1");
    if (luminance.size() != img.size() || luminance.channels() != 1)
        throw std::invalid_argument("image_figures: luminance must be one channel of the image's size");
    ImageFigures f;
    cv::Mat hist = cv::Mat::zeros(256, 1, CV_64F);
    double sum = 0;
    for (int y = 0; y < img.rows; ++y) {
        const std::uint8_t* p = img.ptr<std::uint8_t>(y);
        for (int x = 0; x < img.cols; ++x) {
            hist.at<double>(p[x]) += 1;
            sum += p[x];
        }
    }
    const double n = double(img.total());
    f.mean_code = sum / n;
    for (int c = 0; c < 256; ++c)
        if (hist.at<double>(c) > 0) {
            ++f.codes_used;
            f.top_code = c;
        }
    f.top_pixels = std::int64_t(hist.at<double>(f.top_code));
    cv::Mat lum;
    luminance.convertTo(lum, CV_64F);
    const cv::Mat flat = img.isContinuous() ? img : img.clone();
    const std::uint8_t* I = flat.ptr<std::uint8_t>(0);
    const double* L = lum.ptr<double>(0);
    auto flattens_detail = [&](int code) {
        std::vector<double> v;
        for (std::size_t i = 0; i < img.total(); ++i)
            if (I[i] == code) v.push_back(L[i]);
        const auto at = [&](double p) {
            auto it = v.begin() + std::ptrdiff_t(p * double(v.size() - 1));
            std::nth_element(v.begin(), it, v.end());
            return *it;
        };
        const double lo = at(0.05), hi = at(0.95);
        return lo > 0 ? hi / lo >= kCeilingClipLuminanceSpan : hi > 0;
    };
    int low = 0;
    while (hist.at<double>(low) == 0) ++low;
    const double from = f.top_code - kCeilingClipRange * (f.top_code - low);
    for (int c = f.top_code; c > low && c >= from; --c) {
        const double h = hist.at<double>(c);
        double below = 0;
        int nb = 0;
        for (int b = c - 1; b >= std::max(c - 8, 0); --b, ++nb) below += hist.at<double>(b);
        const bool spike = h >= kCeilingClipFraction * n && h >= kCeilingClipSpike * below / std::max(nb, 1);
        if (spike && std::int64_t(h) > f.ceiling_clip && flattens_detail(c)) {
            f.ceiling_clip = std::int64_t(h);
            f.clip_code = c;
        }
    }
    f.entropy_bits = histogram_entropy_bits(hist);

    std::vector<int> idx(img.total());
    std::iota(idx.begin(), idx.end(), 0);
    const std::size_t q = idx.size() / 4;
    std::nth_element(idx.begin(), idx.begin() + std::ptrdiff_t(q), idx.end(),
                     [&](int a, int b) { return L[a] < L[b] || (L[a] == L[b] && a < b); });
    double s = 0, ss = 0;
    for (std::size_t i = 0; i < q; ++i) {
        const double v = I[idx[i]] / 255.0;
        s += v;
        ss += v * v;
    }
    if (q > 1) {
        const double m = s / double(q);
        f.dark_rms_contrast = std::sqrt(std::max(0.0, ss / double(q) - m * m));
    }
    return f;
}

}  // namespace sehdr::quality
