// Per-frame host metrics: histogram (the counts of cv::calcHist), saturated pixels, corr.
#pragma once

#include "tuner/code_histogram.hpp"
#include "tuner/criterion.hpp"

#include <opencv2/core.hpp>

#include <cstdint>
#include <memory>
#include <vector>

namespace sehdr::tuner {

struct FrameMetrics {
    // Pixels at the top level of the decision grid: the top ADC code 2^bits − 1
    // up to 8 bits; above 8 bits the codes that re-quantise to the top 8-bit
    // level (bins = 0), or the top code itself (explicit bins).
    std::int64_t sat_pixels = 0;
    double corr = 0.0;  // the configured criterion on the histogram
    // B counts: bin j spans codes [j, j+1)·2^bits/B, or on the 8-bit decision
    // grid (bins = 0, adc_bits > 8) level j (fractional counts: see the ctor).
    std::vector<float> histogram;
};

class MetricsEngine {
public:
    // adc_bits in [1, 16]; bins = 0 (the decision grid: one bin per code up to
    // 8 bits; above, the 256 levels of an 8-bit ADC of the same range, each
    // code's count split across the level edge it straddles in proportion to
    // the overlap, and sat = the codes k with round(255·k/top) = 255, so that
    // corr and sat do not depend on the ADC resolution) or a power of two in
    // [2, 2^adc_bits] (config::ConfigError naming tuner.histogram_bins otherwise);
    // criterion not null.  histogram_threads (tuner.histogram_threads): the codes
    // are counted on that many row bands at once (cv::parallel_for_) and the band
    // counts are summed; 1 = one pass over the whole frame; 0 = auto
    // (cv::getNumThreads(), at most one band per 32768 pixels, so that a small
    // frame is not split below the cost of waking a worker).  Counts are
    // integers, so the result does not depend on the band count.
    MetricsEngine(int adc_bits, int bins, std::unique_ptr<Criterion> criterion, int histogram_threads = 0);

    // codes: CV_8UC1 (adc_bits <= 8) or CV_16UC1, non-empty, every value in
    // [0, 2^bits − 1] (a value above the top code is a contract violation:
    // std::out_of_range).  Internal buffers are reused: after the first frame
    // this code allocates nothing but the returned histogram vector.
    FrameMetrics measure(const cv::Mat& codes);
    // Same, into `out`: reuses out.histogram's capacity, so a caller that keeps
    // one FrameMetrics allocates nothing per frame.
    void measure(const cv::Mat& codes, FrameMetrics& out);

    int adc_bits() const { return bits_; }
    int bins() const { return bins_; }
    // True when the codes are re-quantised to the 8-bit grid (bins = 0, > 8 bits).
    bool folded() const { return !fold_.empty(); }
    int top_code() const { return top_; }
    const Criterion& criterion() const { return *criterion_; }
    // The last histogram (B×1 CV_32F, the counts cv::calcHist gives).
    const cv::Mat& histogram() const { return hist_; }
    // Row bands used for a frame of `pixels` pixels.
    int bands_for(std::int64_t pixels) const;

private:
    void histogram_of(const cv::Mat& codes);
    void fold();  // code_hist_ -> hist_ on the 8-bit grid (no-op unless folded)
    std::int64_t count_saturated(const cv::Mat& codes) const;
    int bits_, bins_, top_, threads_, calc_bins_;
    std::unique_ptr<Criterion> criterion_;
    cv::Mat hist_;                            // the criterion's input (B bins)
    cv::Mat code_hist_;                       // one bin per code, when folded
    std::vector<int> fold_;                   // code -> lower 8-bit level it overlaps, when folded
    std::vector<float> fold_frac_;            // share of that level (the rest goes one level up)
    int sat_code_ = 0;                        // first code counted as saturated, when folded
    std::vector<CodeHistogram> band_counts_;  // integer counts per row band, reused (>= 1)
};

}  // namespace sehdr::tuner
