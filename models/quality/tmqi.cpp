#include "quality/tmqi.hpp"

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <stdexcept>
#include <string>

namespace sehdr::quality {

namespace k = tmqi_constants;

namespace {

double normcdf(double x, double mu, double sd) { return 0.5 * std::erfc(-(x - mu) / (sd * std::sqrt(2.0))); }

double betapdf(double x, double a, double b)
{
    if (!(x >= 0.0 && x <= 1.0)) return 0.0;
    const double log_beta = std::lgamma(a) + std::lgamma(b) - std::lgamma(a + b);
    return std::exp((a - 1) * std::log(x) + (b - 1) * std::log1p(-x) - log_beta);
}

cv::Mat to_double(const cv::Mat& m, const char* what)
{
    if (m.empty()) throw std::invalid_argument(std::string("tmqi: ") + what + " is empty");
    if (m.channels() != 1) throw std::invalid_argument(std::string("tmqi: ") + what + " must have one channel");
    cv::Mat d;
    m.convertTo(d, CV_64F);
    if (!cv::checkRange(d)) throw std::invalid_argument(std::string("tmqi: ") + what + " holds NaN or infinity");
    return d;
}

// The 2×2 mean filter of the reference ('symmetric' border, the filter's
// origin at its top-left) followed by taking every other sample: the mean of
// each 2×2 block, the last row/column repeated when the side is odd.
cv::Mat downsample(const cv::Mat& m)
{
    const int H = m.rows, W = m.cols, h = (H + 1) / 2, w = (W + 1) / 2;
    cv::Mat out(h, w, CV_64F);
    for (int y = 0; y < h; ++y) {
        const double* r0 = m.ptr<double>(2 * y);
        const double* r1 = m.ptr<double>(std::min(2 * y + 1, H - 1));
        double* o = out.ptr<double>(y);
        for (int x = 0; x < w; ++x) {
            const int x1 = std::min(2 * x + 1, W - 1);
            o[x] = 0.25 * (r0[2 * x] + r0[x1] + r1[2 * x] + r1[x1]);
        }
    }
    return out;
}

// 'valid' part of the normalised Gaussian window filter.
cv::Mat filter_valid(const cv::Mat& m, const cv::Mat& g1)
{
    cv::Mat f;
    cv::sepFilter2D(m, f, CV_64F, g1, g1, cv::Point(-1, -1), 0.0, cv::BORDER_REFLECT);
    const int r = k::window / 2;
    return f(cv::Rect(r, r, m.cols - 2 * r, m.rows - 2 * r)).clone();
}

cv::Mat gaussian_1d()
{
    // fspecial('gaussian', 11, 1.5) is the outer product of this normalised
    // 1-D kernel with itself (its normalisation factorises).
    cv::Mat g(k::window, 1, CV_64F);
    double s = 0;
    const int centre = k::window / 2;  // odd window: the middle tap
    for (int i = 0; i < k::window; ++i) {
        const double x = i - centre;
        g.at<double>(i) = std::exp(-x * x / (2 * k::window_sigma * k::window_sigma));
        s += g.at<double>(i);
    }
    return g / s;
}

}  // namespace

double tmqi_sigma_threshold(double sf)
{
    const double csf = 100.0 * 2.6 * (0.0192 + 0.114 * sf) * std::exp(-std::pow(0.114 * sf, 1.1));
    return 128.0 / (1.4 * csf);
}

double tmqi_local_fidelity(const cv::Mat& hdr_scaled, const cv::Mat& ldr, double sf)
{
    static const cv::Mat g1 = gaussian_1d();
    // Local (co)variances do not change when a constant is subtracted; doing
    // so first keeps E[x²] − E[x]² from cancelling catastrophically on the
    // 32-bit-stretched scene (flat regions then give 0, not rounding noise).
    const cv::Mat img1 = hdr_scaled - cv::mean(hdr_scaled)[0], img2 = ldr - cv::mean(ldr)[0];
    const cv::Mat mu1 = filter_valid(img1, g1), mu2 = filter_valid(img2, g1);
    const cv::Mat s11 = filter_valid(img1.mul(img1), g1), s22 = filter_valid(img2.mul(img2), g1);
    const cv::Mat s12 = filter_valid(img1.mul(img2), g1);
    const double u = tmqi_sigma_threshold(sf), sd = u / 3.0;
    double sum = 0;
    const int n = mu1.rows * mu1.cols;
    for (int y = 0; y < mu1.rows; ++y)
        for (int x = 0; x < mu1.cols; ++x) {
            const double m1 = mu1.at<double>(y, x), m2 = mu2.at<double>(y, x);
            const double sig1 = std::sqrt(std::max(0.0, s11.at<double>(y, x) - m1 * m1));
            const double sig2 = std::sqrt(std::max(0.0, s22.at<double>(y, x) - m2 * m2));
            const double sig12 = s12.at<double>(y, x) - m1 * m2;
            const double p1 = normcdf(sig1, u, sd), p2 = normcdf(sig2, u, sd);
            sum += ((2 * p1 * p2 + k::c1) / (p1 * p1 + p2 * p2 + k::c1)) * ((sig12 + k::c2) / (sig1 * sig2 + k::c2));
        }
    return sum / n;
}

double tmqi_naturalness(const cv::Mat& ldr_in)
{
    const cv::Mat L = to_double(ldr_in, "8-bit image");
    const double u = cv::mean(L)[0];
    // Standard deviation (n − 1) of each 11×11 block; edge blocks are padded
    // with zeros to full size, as the reference's block processing does, and
    // each block counts with the pixels it covers in the image.
    const int B = k::block;
    double weighted = 0;
    for (int by = 0; by < L.rows; by += B)
        for (int bx = 0; bx < L.cols; bx += B) {
            const int h = std::min(B, L.rows - by), w = std::min(B, L.cols - bx);
            double s = 0, ss = 0;
            for (int y = by; y < by + h; ++y)
                for (int x = bx; x < bx + w; ++x) {
                    const double v = L.at<double>(y, x);
                    s += v;
                    ss += v * v;
                }
            const double n = double(B * B), mean = s / n;
            const double var = std::max(0.0, (ss - n * mean * mean) / (n - 1));
            weighted += std::sqrt(var) * double(h * w);
        }
    const double sig = weighted / double(L.rows * L.cols);
    const double mode = (k::contrast_a - 1) / (k::contrast_a + k::contrast_b - 2);
    const double pc =
        betapdf(sig / k::contrast_norm, k::contrast_a, k::contrast_b) / betapdf(mode, k::contrast_a, k::contrast_b);
    const double z = (u - k::brightness_mean) / k::brightness_sd;
    const double pb = std::exp(-0.5 * z * z);
    return pb * pc;
}

TmqiResult tmqi(const cv::Mat& hdr_luminance, const cv::Mat& ldr_image)
{
    cv::Mat hdr = to_double(hdr_luminance, "scene luminance");
    cv::Mat ldr = to_double(ldr_image, "8-bit image");
    if (hdr.size() != ldr.size()) throw std::invalid_argument("tmqi: the image and the scene luminance differ in size");
    if (hdr.rows < kTmqiMinSide || hdr.cols < kTmqiMinSide)
        throw std::invalid_argument("tmqi: images must be at least " + std::to_string(kTmqiMinSide) +
                                    " px on each side (five scales of an 11x11 window)");
    double lmin, lmax, dmin, dmax;
    cv::minMaxLoc(hdr, &lmin, &lmax);
    cv::minMaxLoc(ldr, &dmin, &dmax);
    if (lmin < 0) throw std::invalid_argument("tmqi: scene luminance is negative");
    if (dmin < 0 || dmax > 255) throw std::invalid_argument("tmqi: 8-bit image values outside [0, 255]");
    if (!(lmax > lmin)) throw std::invalid_argument("tmqi: scene luminance is constant");
    // The reference stretches the HDR luminance to 32 bits (its factor rounded).
    hdr = (hdr - lmin) * std::round(4294967295.0 / (lmax - lmin));

    TmqiResult r;
    r.s = 1.0;
    double sf = 32;
    cv::Mat h = hdr, l = ldr;
    for (int lv = 0; lv < 5; ++lv) {
        sf /= 2;
        r.s_local[lv] = tmqi_local_fidelity(h, l, sf);
        // A negative mean fidelity (contrast inverted at that scale) has no
        // real power; it counts as no fidelity.
        r.s *= std::pow(std::max(r.s_local[lv], 0.0), k::scale_weight[lv]);
        if (lv < 4) {
            h = downsample(h);
            l = downsample(l);
        }
    }
    r.n = tmqi_naturalness(ldr);
    r.q = k::a * std::pow(r.s, k::alpha) + (1 - k::a) * std::pow(r.n, k::beta);
    return r;
}

}  // namespace sehdr::quality
