// Figures of an 8-bit image that a sensor designer reads beside TMQI: how
// many codes it uses, its histogram entropy, the ceiling clip the tuner's
// `sat` misses, and the contrast left in the scene's darkest quarter.
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>

namespace sehdr::quality {

struct ImageFigures {
    int codes_used = 0;             // distinct codes present
    int top_code = 0;               // highest code present
    std::int64_t top_pixels = 0;    // pixels on that code
    std::int64_t ceiling_clip = 0;  // pixels of the flat clip at the top of the used range (see below), else 0
    int clip_code = -1;             // its code (-1: none)
    double entropy_bits = 0;        // Shannon entropy of the 256-bin histogram
    double mean_code = 0;
    double dark_rms_contrast = 0;  // sd of code/255 over the scene's darkest quarter
};

// A flat clip: among the codes in the top 10 % of the used range [lowest,
// highest code present], the most populated code that is a spike: at least
// 0.1 % of the frame (77 pixels at QVGA) and at least 4 times the mean of the
// 8 codes below it.  The ceiling Σ D_k of a pulse train (a few stray pixels may
// sit above it), an ADC top code and a tone map's white point all show up
// this way; a smooth histogram top does not.  And the spike must have
// flattened scene detail: the scene luminance of its pixels spans at least
// 1.5× between its 5th and 95th percentiles (a uniformly lit patch mapped to
// one code is not a clip).
constexpr double kCeilingClipFraction = 1e-3;
constexpr double kCeilingClipLuminanceSpan = 1.5;
constexpr double kCeilingClipRange = 0.1;
constexpr double kCeilingClipSpike = 4.0;

// img: CV_8UC1.  luminance: the scene (one channel, same size) whose lowest
// 25 % of pixels by value form the dark quarter (ties broken by position, so
// the set always holds floor(N/4) pixels).
ImageFigures image_figures(const cv::Mat& img, const cv::Mat& luminance);

// Entropy (bits) of a histogram of counts.
double histogram_entropy_bits(const cv::Mat& hist);

}  // namespace sehdr::quality
