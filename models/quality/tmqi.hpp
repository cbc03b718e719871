// Tone-Mapped image Quality Index (TMQI) of Yeganeh and Wang, "Objective
// Quality Assessment of Tone-Mapped Images", IEEE Trans. Image Processing
// 22(2), 2013, with the published constants and the authors' reference
// procedure (version 1.0 of their code), written anew in C++ with OpenCV.
//
//   Q = a·S^α + (1 − a)·N^β,  a = 0.8012, α = 0.3046, β = 0.7088
//
// S, the structural fidelity, is the weighted product over five scales of the
// mean local fidelity of the 8-bit image against the HDR luminance (11×11
// Gaussian window, σ = 1.5 px, local standard deviations mapped through a
// normal CDF centred on the Mannos-Sakrison CSF threshold of each scale);
// N, the statistical naturalness, multiplies a Gaussian brightness likelihood
// (mean 115.94, sd 27.99 codes) and a Beta contrast likelihood (a = 4.4,
// b = 10.1 on the mean 11×11-block standard deviation / 64.29), each divided
// by its mode.  Details and the points where the reference code's behaviour
// is pinned down (block padding, negative fidelity) in docs/models/quality.md.
#pragma once

#include <opencv2/core.hpp>

#include <array>

namespace sehdr::quality {

struct TmqiResult {
    double q = 0;                     // TMQI in [0, 1]
    double s = 0;                     // structural fidelity
    double n = 0;                     // statistical naturalness
    std::array<double, 5> s_local{};  // mean local fidelity per scale (finest first)
};

namespace tmqi_constants {
constexpr double a = 0.8012, alpha = 0.3046, beta = 0.7088;
constexpr std::array<double, 5> scale_weight{0.0448, 0.2856, 0.3001, 0.2363, 0.1333};
constexpr double c1 = 0.01, c2 = 10.0;
constexpr double brightness_mean = 115.94, brightness_sd = 27.99;
constexpr double contrast_a = 4.4, contrast_b = 10.1, contrast_norm = 64.29;
constexpr int window = 11;
constexpr double window_sigma = 1.5;
constexpr int block = 11;
}  // namespace tmqi_constants

// Smallest side accepted: the coarsest of the five scales must still hold one
// 11×11 window (161 px halves to 81, 41, 21, 11).
constexpr int kTmqiMinSide = 161;

// hdr_luminance: one channel, any depth, finite and non-negative, not constant;
// ldr_image: one channel, 8-bit codes (CV_8U) or values in [0, 255] (CV_64F/CV_32F),
// same size.  std::invalid_argument (naming the problem) otherwise.
TmqiResult tmqi(const cv::Mat& hdr_luminance, const cv::Mat& ldr_image);

// The two factors, exposed for tests and for the comparison's columns.
double tmqi_naturalness(const cv::Mat& ldr);
// Mean local structural fidelity at one scale of spatial frequency sf
// (cycles/degree, 16 at the finest scale, halving per scale); inputs CV_64F.
double tmqi_local_fidelity(const cv::Mat& hdr_scaled, const cv::Mat& ldr, double sf);
// The CSF threshold of a scale: u = 128 / (1.4 · CSF(sf)) (Mannos-Sakrison).
double tmqi_sigma_threshold(double sf);

}  // namespace sehdr::quality
