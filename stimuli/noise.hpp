// Integer-seeded random numbers and noise fields for the procedural scenes.
//
// Every value is a pure function of (seed, layer, coordinates): no generator
// state is carried between pixels, so planes are identical whatever the
// thread count or evaluation order.  The bits come from the project's
// counter-based generator (kernels/rng.hpp, keyed schedule with the layer as
// stream); only integer mixing and IEEE + - * / sqrt are used for the
// uniform/value-noise parts, which are therefore bit-identical across
// platforms; the Gaussian variates use its Box-Muller sampler (std::log/std::cos).
#pragma once

#include "kernels/rng.hpp"

#include <cstdint>

#include <opencv2/core.hpp>

namespace sehdr::stimuli::noise {

using rng::mix64;
using rng::to_unit;  // 53 random bits to [0, 1): exact, no rounding, platform independent

// 64 random bits of item (a, b) of a layer.
constexpr std::uint64_t hash(std::uint64_t seed, std::uint64_t layer, std::uint64_t a = 0, std::uint64_t b = 0)
{
    return rng::CounterRng::keyed(seed, layer).bits(a, b);
}

// Uniform [0, 1) for one lattice point / one item of a layer.
constexpr double uniform(std::uint64_t seed, std::uint64_t layer, std::int64_t a, std::int64_t b = 0)
{
    return to_unit(hash(seed, layer, static_cast<std::uint64_t>(a), static_cast<std::uint64_t>(b)));
}

// Standard normal variate for item (a, b) of a layer (Box-Muller, one of the pair).
double normal(std::uint64_t seed, std::uint64_t layer, std::int64_t a, std::int64_t b = 0);

// Value noise on the integer lattice, quintic-smoothed, range [-1, 1).
double value_noise(std::uint64_t seed, std::uint64_t layer, double x, double y);

// Fractal sum of `octaves` value-noise octaves (frequency x2, amplitude x0.5),
// normalised by the total amplitude so the range stays within [-1, 1).
double fbm(std::uint64_t seed, std::uint64_t layer, double x, double y, int octaves);

// Octaves of fbm whose finest period stays above 2 pixels, for a base
// frequency `base_per_px` (cycles per pixel): keeps coarse structure identical
// across resolutions and avoids aliasing at small ones.
int octaves_for(double base_per_px, int max_octaves);

// Separable Gaussian blur with reflecting borders (plain loops, fixed order:
// deterministic, unlike SIMD paths whose rounding may vary by CPU).
void gaussian_blur(cv::Mat_<double>& plane, double sigma_px);

// White Gaussian noise smoothed to correlation length `corr_px` (Gaussian
// sigma, 0 = white), then standardised to exactly mean 0 and std 1 over the plane.
cv::Mat_<double> gaussian_field(int width, int height, std::uint64_t seed, std::uint64_t layer, double corr_px);

}  // namespace sehdr::stimuli::noise
