#include "tuner/code_histogram.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace sehdr::tuner {

namespace {
int log2_exact(int v)
{
    int s = 0;
    while ((1 << s) < v) ++s;
    return s;
}

// Neighbouring pixels usually share a bin (smooth or saturated areas): one
// counter per bin would serialise on its own increments, so consecutive pixels
// go to `lanes` separate copies of the histogram, summed at the end.
template <class T, int Lanes>
void count_row(const T* p, int n, int shift, std::uint32_t limit, std::uint32_t* c, int bins)
{
    int x = 0;
    for (; x + Lanes <= n; x += Lanes) {
        for (int l = 0; l < Lanes; ++l) {
            const std::uint32_t v = p[x + l];
            if (v < limit) ++c[l * bins + static_cast<int>(v >> shift)];
        }
    }
    for (; x < n; ++x) {
        const std::uint32_t v = p[x];
        if (v < limit) ++c[static_cast<int>(v >> shift)];
    }
}

template <class T>
void count_mat(const cv::Mat& m, int lanes, int shift, std::uint32_t limit, std::uint32_t* c, int bins)
{
    for (int y = 0; y < m.rows; ++y) {
        const T* p = m.ptr<T>(y);
        if (lanes == 4)
            count_row<T, 4>(p, m.cols, shift, limit, c, bins);
        else
            count_row<T, 1>(p, m.cols, shift, limit, c, bins);
    }
}
}  // namespace

CodeHistogram::CodeHistogram(int bits, int bins) : bits_(bits), bins_(bins), shift_(0), lanes_(1)
{
    if (bits < 1 || bits > 16)
        throw std::invalid_argument("CodeHistogram: bits must be in [1, 16], got " + std::to_string(bits));
    if (bins < 1 || bins > (1 << bits) || (bins & (bins - 1)) != 0)
        throw std::invalid_argument("CodeHistogram: bins must be a power of two in [1, 2^bits], got " +
                                    std::to_string(bins));
    shift_ = bits - log2_exact(bins);
    // Four copies while they stay in the L1/L2 cache (up to 4096 bins: 64 kB).
    lanes_ = bins <= 4096 ? 4 : 1;
    counts_.assign(static_cast<std::size_t>(lanes_) * static_cast<std::size_t>(bins_), 0u);
}

void CodeHistogram::clear() { std::fill(counts_.begin(), counts_.end(), 0u); }

void CodeHistogram::add(const cv::Mat& codes)
{
    const std::uint32_t limit = 1u << bits_;
    if (codes.type() == CV_8UC1)
        count_mat<std::uint8_t>(codes, lanes_, shift_, limit, counts_.data(), bins_);
    else if (codes.type() == CV_16UC1)
        count_mat<std::uint16_t>(codes, lanes_, shift_, limit, counts_.data(), bins_);
    else
        throw std::invalid_argument("CodeHistogram: codes must be CV_8UC1 or CV_16UC1");
}

void CodeHistogram::add(const CodeHistogram& other)
{
    if (other.bits_ != bits_ || other.bins_ != bins_ || other.lanes_ != lanes_)
        throw std::invalid_argument("CodeHistogram: adding a histogram of another shape");
    for (std::size_t i = 0; i < counts_.size(); ++i) counts_[i] += other.counts_[i];
}

void CodeHistogram::write(float* out) const
{
    for (int b = 0; b < bins_; ++b) {
        std::uint64_t n = 0;
        for (int l = 0; l < lanes_; ++l) n += counts_[static_cast<std::size_t>(l) * bins_ + b];
        // calcHist counts in int and converts with a plain cast; the same rounding.
        out[b] = static_cast<float>(static_cast<std::int64_t>(n));
    }
}

}  // namespace sehdr::tuner
