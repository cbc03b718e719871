// Pearson correlation of two histograms, bit for bit as OpenCV 4.6's
// cv::compareHist(h1, h2, HISTCMP_CORREL) computes it on x86-64.
//
// Why not call OpenCV: compareHist lives in libopencv_imgproc, whose static
// initialiser (interpolation tables) is about a quarter of a bare `sehdr`
// process's start-up; the tuner evaluates its criterion every frame, so every
// sweep point would load imgproc for this one loop.  The tuner's decisions
// depend on corr, so the value must not move by one ulp: the summation order
// below is OpenCV's (see the .cpp), and testbenches/tuner/test_hist_kernels.cpp
// compares it with cv::compareHist on many histograms.
#pragma once

namespace sehdr::tuner {

// h1, h2: n >= 1 floats each.  Returns
//   (S12 − S1·S2/n) / sqrt((S11 − S1²/n)(S22 − S2²/n)),
// or 1 when the product under the root is within DBL_EPSILON of 0 (a flat
// input), the sums taken in double in OpenCV's order.
double correl_like_opencv(const float* h1, const float* h2, int n);

}  // namespace sehdr::tuner
