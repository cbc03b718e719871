// Histogram of ADC codes, the counts cv::calcHist gives for a uniform
// [0, 2^bits) range with a power-of-two bin count.
//
// Why not call OpenCV: calcHist lives in libopencv_imgproc, whose static
// initialiser is about a quarter of a bare `sehdr` process's start-up, and the
// tuner histograms every frame.  With a power-of-two bin count calcHist's bin
// index floor(code·bins/2^bits) is exact (a power-of-two scale), i.e.
// code >> shift; its counts are integers, converted to float at the end; codes
// outside the range are not counted.  The same here, compared with calcHist in
// testbenches/tuner/test_hist_kernels.cpp.
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <vector>

namespace sehdr::tuner {

class CodeHistogram {
public:
    // bits in [1, 16]; bins a power of two in [1, 2^bits] (std::invalid_argument otherwise).
    CodeHistogram(int bits, int bins);

    // Adds the codes of `codes` (CV_8UC1 or CV_16UC1, any step) to the integer
    // counts; codes >= 2^bits are skipped.
    void add(const cv::Mat& codes);
    // Adds another histogram's counts (same bits and bins).
    void add(const CodeHistogram& other);
    void clear();
    // The counts as float, rounded to nearest as int → float (exact below 2^24),
    // into out[0..bins).
    void write(float* out) const;

    int bins() const { return bins_; }

private:
    int bits_, bins_, shift_;
    int lanes_;                          // interleaved sub-histograms (independent increments)
    std::vector<std::uint32_t> counts_;  // lanes_ × bins_
};

}  // namespace sehdr::tuner
