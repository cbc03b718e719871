// The literal readings of the paper's corr, kept to show why they cannot drive
// the flowchart (docs/models/tuner.md, "Why the literal readings fail").
// cv::compareHist below names the value; it is computed by correl_like_opencv
// (tuner/hist_correlation.hpp), bit for bit the same.
#pragma once

#include "tuner/criterion.hpp"

namespace sehdr::tuner {

// cv::compareHist(hist, flat, HISTCMP_CORREL) with the flat "perfectly equalized"
// histogram of the same total.  The flat histogram has zero variance, and
// OpenCV returns 1.0 whenever the variance product is below DBL_EPSILON: the
// result is 1.0 for every image (observed with OpenCV 4.6 for totals divisible
// by B or not).  Were the flat array's variance to round to non-zero, the value
// would be a ratio of round-off residues: no information either way.
class LiteralFlatCorrelation final : public Criterion {
public:
    std::string name() const override { return "flat"; }
    double evaluate(const cv::Mat& hist) const override;

private:
    mutable cv::Mat flat_;
};

// cv::compareHist(hist, equalized, HISTCMP_CORREL) where `equalized` is the
// histogram of cv::equalizeHist applied to the image (computed from the
// histogram by the same look-up table, see equalized_histogram()).  The target
// depends on the image: equalizeHist only moves whole bins, so a single-valued
// image (its own equalization) and an image of two spikes at the first and
// last code both score the maximum 1.0.
class LiteralEqualizeHistCorrelation final : public Criterion {
public:
    std::string name() const override { return "equalize_hist"; }
    double evaluate(const cv::Mat& hist) const override;

private:
    mutable cv::Mat equalized_;
};

}  // namespace sehdr::tuner
