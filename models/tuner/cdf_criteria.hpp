// Criteria that compare the cumulative histogram C with the ideal (uniform)
// CDF R[j] = (j+1)/B: the meaningful readings of the paper's "correlation with
// a perfectly equalized histogram".  All give 1.0 exactly for a flat histogram
// and less for anything else.
#pragma once

#include "tuner/criterion.hpp"

namespace sehdr::tuner {

// Default `corr`: cv::compareHist(HISTCMP_CORREL) (computed bit for bit by
// correl_like_opencv, tuner/hist_correlation.hpp) of the origin-pinned CDF
// (B+1 points: C[-1] = 0, C[0..B-1]) with the ideal (0, 1/B, ..., 1).  The
// pinned origin keeps the image CDF's variance non-zero even when all pixels
// fall in bin 0 (otherwise correlation would be 0/0 there).  Range [0, 1]:
// both sequences are non-decreasing, so their covariance is never negative.
class PinnedCdfCorrelation final : public Criterion {
public:
    std::string name() const override { return "corr"; }
    double evaluate(const cv::Mat& hist) const override;

private:
    // Scratch (1×(B+1), CV_32F) reused from frame to frame.
    mutable cv::Mat cdf_, ideal_;
};

// Earth-mover quality Q = 1 − 2·W1, with W1 = (1/B)·Σ_j |C[j] − R[j]| the
// Wasserstein-1 distance to the uniform distribution over the code range
// (normalised to [0, 1], bin masses at bin centres).  Mass piled at either end
// (clipping, crushed blacks) is punished in proportion to how far it sits from
// where the uniform histogram would put it.  Q = 1/B for all pixels in one end
// bin, 0.5 for all in the middle bin.
class EarthMoverQuality final : public Criterion {
public:
    std::string name() const override { return "emd"; }
    double evaluate(const cv::Mat& hist) const override;
};

// 1 − D with D = max_j |C[j] − R[j]| (Kolmogorov–Smirnov distance).
class KolmogorovSmirnovQuality final : public Criterion {
public:
    std::string name() const override { return "ks"; }
    double evaluate(const cv::Mat& hist) const override;
};

}  // namespace sehdr::tuner
