#include "tuner/hist_correlation.hpp"

#include <cfloat>
#include <cmath>

namespace sehdr::tuner {

double correl_like_opencv(const float* h1, const float* h2, int n)
{
    // OpenCV 4.6 (modules/imgproc/src/histogram.cpp) vectorises the sums with
    // its universal intrinsics at the library's baseline, SSE on x86-64: four
    // floats per step, widened to two pairs of doubles, accumulated in two
    // double lanes (lane k takes elements 4i+k and 4i+2+k, in that order;
    // multiply then add, no fused multiply-add at that baseline), the lanes
    // added (lane 0 + lane 1) into a zero, then the tail, element by element.
    // Built with -ffp-contract=off (top-level CMakeLists.txt), the compiler
    // keeps every product and sum rounded as written.
    double l1[2] = {0, 0}, l2[2] = {0, 0}, l11[2] = {0, 0}, l12[2] = {0, 0}, l22[2] = {0, 0};
    int j = 0;
    for (; j <= n - 4; j += 4) {
        for (int half = 0; half < 2; ++half) {
            for (int k = 0; k < 2; ++k) {
                const double a = h1[j + 2 * half + k];
                const double b = h2[j + 2 * half + k];
                l12[k] = l12[k] + a * b;
                l11[k] = l11[k] + a * a;
                l22[k] = l22[k] + b * b;
                l1[k] = l1[k] + a;
                l2[k] = l2[k] + b;
            }
        }
    }
    double s12 = 0.0 + (l12[0] + l12[1]);
    double s11 = 0.0 + (l11[0] + l11[1]);
    double s22 = 0.0 + (l22[0] + l22[1]);
    double s1 = 0.0 + (l1[0] + l1[1]);
    double s2 = 0.0 + (l2[0] + l2[1]);
    for (; j < n; ++j) {
        const double a = h1[j];
        const double b = h2[j];
        s12 += a * b;
        s1 += a;
        s11 += a * a;
        s2 += b;
        s22 += b * b;
    }
    const double scale = 1.0 / static_cast<double>(n);
    const double num = s12 - s1 * s2 * scale;
    const double denom2 = (s11 - s1 * s1 * scale) * (s22 - s2 * s2 * scale);
    return std::abs(denom2) > DBL_EPSILON ? num / std::sqrt(denom2) : 1.0;
}

}  // namespace sehdr::tuner
