// "The tone curve stops being global": a metric for the image-level effect of
// an incomplete charge redistribution (docs/models/switch_network_rc.md §7b). Test
// support: the RC tests (test_rc, test_rc_system) assert with it; no application uses it.
//
// With complete redistribution and no mismatch, a pixel's output depends only
// on its own photocurrent (a global tone curve F(I), docs/design.md §2).  An
// incomplete redistribution leaves every pulse mean partly local, so pixels
// of equal photocurrent in differently lit surroundings end at different
// values.  The metric groups pixels of (nearly) equal photocurrent, within a
// relative tolerance, and measures how far each pixel's value is from its
// group's mean: the residual of the best possible global tone curve (a
// piecewise-constant fit of value against photocurrent).
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>

namespace sehdr::rc::testing {

struct ToneCurveNonglobality {
    double rms = 0.0;          // sqrt(mean over grouped pixels of (value − group mean)²)
    double max_spread = 0.0;   // largest max − min of a group
    double max_abs_dev = 0.0;  // largest |value − group mean|
    std::int64_t groups = 0;   // groups with at least 2 pixels
    std::int64_t pixels = 0;   // pixels in those groups
};

// `values`: codes or Vpx (any unit; the result is in the same unit), H×W.
// `photocurrent_a`: the pixels' photocurrents, H×W, > 0.  Pixels are sorted by
// photocurrent and a group closes when the next one exceeds the group's first
// by more than rel_tol (relative).  Singletons are ignored.  A global tone
// curve (values = F(photocurrent), any F) gives exactly 0 for rel_tol = 0 and
// at most F's variation over rel_tol otherwise.  Throws std::invalid_argument
// for size mismatch, empty planes or rel_tol < 0.
ToneCurveNonglobality tone_curve_nonglobality(const cv::Mat_<double>& values, const cv::Mat_<double>& photocurrent_a,
                                              double rel_tol = 1e-9);

}  // namespace sehdr::rc::testing
