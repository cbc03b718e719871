// Column ADC transfer (docs/design.md §1, §3, §7): Vpx -> code.
#pragma once

#include "kernels/adc_params.hpp"

#include <opencv2/core.hpp>

namespace sehdr::kernels {

// Mid-tread quantiser: code = clamp(round((v_dark - V) / LSB), 0, top).  Any
// Vpx at or below v_sat + LSB/2 reads as the top code, which the tuner counts
// as saturated.  Output CV_8U for bits <= 8, CV_16U otherwise.
void convert(const cv::Mat_<double>& vpx_v, const AdcParams& adc, cv::Mat& codes);

// One sample, for probes and tests.
int convert_one(double vpx_v, const AdcParams& adc);

}  // namespace sehdr::kernels
