// Column ADC transfer (docs/design.md §1, §3, §7): Vpx -> code.
#pragma once

#include "kernels/adc_params.hpp"

#include <opencv2/core.hpp>

#include <cstdint>

namespace sehdr::kernels {

// Mid-tread quantiser: code = clamp(round((v_dark - V) / LSB), 0, top).  Any
// Vpx at or below v_sat + LSB/2 reads as the top code, which the tuner counts
// as saturated.  Output CV_8U for bits <= 8, CV_16U otherwise.
void convert(const cv::Mat_<double>& vpx_v, const AdcParams& adc, cv::Mat& codes);

// One sample, for probes and tests.
int convert_one(double vpx_v, const AdcParams& adc);

// The row converters behind `convert`, one per instruction set (plain
// functions, the same dispatch under GCC and clang).  `convert` uses
// adc_isa_selected(): AVX2 where the CPU has it.  Exposed so that a test can
// check that every instruction set gives the same codes bit for bit.  An
// instruction set the CPU lacks falls back to the baseline.
enum class AdcIsa { baseline, avx2 };
bool adc_isa_available(AdcIsa isa);
AdcIsa adc_isa_selected();
void convert_row(const double* vpx_v, std::uint8_t* codes, int n, const AdcParams& adc, AdcIsa isa);
void convert_row(const double* vpx_v, std::uint16_t* codes, int n, const AdcParams& adc, AdcIsa isa);

}  // namespace sehdr::kernels
