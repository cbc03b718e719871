#include "tuner/metrics_engine.hpp"

#include "config/param_registry.hpp"

#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace sehdr::tuner {

namespace {
// The paper's 8-bit ADC: the grid on which the loop decides at any resolution.
constexpr int k_grid_levels = 256;
}  // namespace

MetricsEngine::MetricsEngine(int adc_bits, int bins, std::unique_ptr<Criterion> criterion, int histogram_threads)
    : bits_(adc_bits), bins_(bins), top_(0), threads_(histogram_threads), calc_bins_(0), criterion_(std::move(criterion))
{
    if (histogram_threads < 0 || histogram_threads > 256)
        throw config::ConfigError("tuner.histogram_threads: must be in [0, 256] (0 = auto), got " +
                                  std::to_string(histogram_threads));
    if (adc_bits < 1 || adc_bits > 16)
        throw std::invalid_argument("MetricsEngine: adc_bits must be in [1, 16], got " + std::to_string(adc_bits));
    const int codes = 1 << adc_bits;
    if (bins == 0) bins_ = std::min(codes, k_grid_levels);
    if (bins_ < 2 || bins_ > codes || (bins_ & (bins_ - 1)) != 0)
        throw config::ConfigError("tuner.histogram_bins: must be 0 (one bin per code) or a "
                                  "power of two in [2, 2^adc.bits = " +
                                  std::to_string(codes) + "], got " + std::to_string(bins));
    if (!criterion_) throw std::invalid_argument("MetricsEngine: null criterion");
    top_ = codes - 1;
    calc_bins_ = bins_;
    if (bins == 0 && codes > k_grid_levels) {
        // Code k stands for the signal interval [k − 1/2, k + 1/2]·(255/top) in
        // 8-bit level units, narrower than one level: it straddles at most one
        // level edge c + 1/2, and its count is split across that edge in
        // proportion to the overlap (the best estimate of where its pixels
        // would have fallen at 8 bits, exact for a locally uniform signal
        // density).  Codes 0 and top lie inside levels 0 and 255 entirely.
        const double g = k_grid_levels - 1;
        const double w = g / top_;  // a code's width in levels, < 1
        fold_.resize(static_cast<std::size_t>(codes));
        fold_frac_.resize(static_cast<std::size_t>(codes));
        sat_code_ = top_;
        for (int k = 0; k < codes; ++k) {
            const double u0 = (k - 0.5) * w, u1 = (k + 0.5) * w;
            int c = static_cast<int>(std::floor(u0 + 0.5));  // level holding u0
            double f = 1.0;                                  // share of level c
            if (k > 0 && k < top_ && u1 > c + 0.5) f = (c + 0.5 - u0) / w;
            if (k == 0) c = 0, f = 1.0;
            if (k == top_) c = k_grid_levels - 1, f = 1.0;
            fold_[static_cast<std::size_t>(k)] = c;
            fold_frac_[static_cast<std::size_t>(k)] = static_cast<float>(f);
            // sat: the codes whose centre re-quantises to the top level,
            // round(255·k/top) = 255 (integers: 2·255·k + top >= 2·255·top).
            if (sat_code_ == top_ && 2LL * (k_grid_levels - 1) * k + top_ >= 2LL * (k_grid_levels - 1) * top_)
                sat_code_ = k;
        }
        calc_bins_ = codes;
        code_hist_.create(codes, 1, CV_32F);
    }
    hist_.create(bins_, 1, CV_32F);
}

int MetricsEngine::bands_for(std::int64_t pixels) const
{
    // Below ~32k pixels per band the wake-up of a worker (a few us) costs more
    // than the band saves (measured: QVGA gains with 2 bands, not with 4).
    constexpr std::int64_t min_pixels_per_band = 32768;
    const int wanted = threads_ > 0 ? threads_ : std::max(1, cv::getNumThreads());
    const auto by_size = static_cast<int>(std::max<std::int64_t>(1, pixels / min_pixels_per_band));
    return threads_ > 0 ? wanted : std::min(wanted, by_size);
}

void MetricsEngine::histogram_of(const cv::Mat& codes)
{
    cv::Mat& hist = fold_.empty() ? hist_ : code_hist_;
    const int bands = std::min(bands_for(static_cast<std::int64_t>(codes.total())), codes.rows);
    if (band_counts_.empty()) band_counts_.emplace_back(bits_, calc_bins_);
    if (bands <= 1) {
        band_counts_[0].clear();
        band_counts_[0].add(codes);
        band_counts_[0].write(hist.ptr<float>());
        fold();
        return;
    }
    // Counting is one pass whose increments serialise when neighbouring pixels
    // share a bin (smooth or saturated areas); independent bands on separate
    // cores halve it.
    while (static_cast<int>(band_counts_.size()) < bands) band_counts_.emplace_back(bits_, calc_bins_);
    cv::parallel_for_(
        cv::Range(0, bands),
        [&](const cv::Range& r) {
            for (int b = r.start; b < r.end; ++b) {
                const cv::Mat band = codes.rowRange(codes.rows * b / bands, codes.rows * (b + 1) / bands);
                band_counts_[static_cast<std::size_t>(b)].clear();
                band_counts_[static_cast<std::size_t>(b)].add(band);
            }
        },
        bands);
    // Integer counts: any band count gives the same histogram.
    for (int b = 1; b < bands; ++b) band_counts_[0].add(band_counts_[static_cast<std::size_t>(b)]);
    band_counts_[0].write(hist.ptr<float>());
    fold();
}

void MetricsEngine::fold()
{
    if (fold_.empty()) return;
    // Integer counts below 2^24 summed in float: exact, whatever the order.
    const float* c = code_hist_.ptr<float>();
    float* h = hist_.ptr<float>();
    std::fill(h, h + bins_, 0.0f);
    // Fixed order: the same histogram bit for bit whatever the band count.
    for (int k = 0; k <= top_; ++k) {
        const auto i = static_cast<std::size_t>(k);
        const int lvl = fold_[i];
        const float f = fold_frac_[i];
        if (f == 1.0f) {
            h[lvl] += c[k];
        } else {
            h[lvl] += f * c[k];
            h[lvl + 1] += c[k] - f * c[k];
        }
    }
}

std::int64_t MetricsEngine::count_saturated(const cv::Mat& codes) const
{
    std::int64_t n = 0;
    for (int y = 0; y < codes.rows; ++y) {
        if (codes.depth() == CV_8U) {
            const auto* p = codes.ptr<std::uint8_t>(y);
            n += std::count(p, p + codes.cols, static_cast<std::uint8_t>(top_));
        } else {
            const auto* p = codes.ptr<std::uint16_t>(y);
            n += std::count(p, p + codes.cols, static_cast<std::uint16_t>(top_));
        }
    }
    return n;
}

void MetricsEngine::measure(const cv::Mat& codes, FrameMetrics& out)
{
    if (codes.empty()) throw std::invalid_argument("MetricsEngine: empty frame");
    if (codes.type() == CV_8UC1) {
        if (bits_ > 8)
            throw std::invalid_argument("MetricsEngine: CV_8UC1 frame for a " + std::to_string(bits_) + "-bit ADC");
    } else if (codes.type() != CV_16UC1) {
        throw std::invalid_argument("MetricsEngine: frame must be CV_8UC1 or CV_16UC1");
    }
    histogram_of(codes);

    // The count check on the integer per-code histogram (the folded one holds
    // fractions).
    const cv::Mat& counted = fold_.empty() ? hist_ : code_hist_;
    const float* hc = counted.ptr<float>();
    double total = 0.0;
    for (int j = 0; j < counted.rows * counted.cols; ++j) total += hc[j];
    const float* h = hist_.ptr<float>();
    // Codes above the top are not counted (as calcHist drops values outside its
    // range); refuse them instead.
    if (total != static_cast<double>(codes.total()))
        throw std::out_of_range("MetricsEngine: " + std::to_string(static_cast<double>(codes.total()) - total) +
                                " pixel(s) above the top code " + std::to_string(top_));

    // One bin per code: the top bin is the saturated count; on the 8-bit grid
    // the codes from sat_code_ up; otherwise count the top code.
    if (!fold_.empty()) {
        double n = 0.0;
        for (int k = sat_code_; k <= top_; ++k) n += hc[k];
        out.sat_pixels = static_cast<std::int64_t>(n);
    } else {
        out.sat_pixels = bins_ == top_ + 1 ? static_cast<std::int64_t>(h[bins_ - 1]) : count_saturated(codes);
    }
    out.corr = criterion_->evaluate(hist_);
    out.histogram.assign(h, h + bins_);
}

FrameMetrics MetricsEngine::measure(const cv::Mat& codes)
{
    FrameMetrics m;
    measure(codes, m);
    return m;
}

}  // namespace sehdr::tuner
