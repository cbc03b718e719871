// Pixel-area estimate of an architecture (docs/models/pixel_architectures.md,
// "Area"): what sharing the small photodiode, its buffer and its switches
// between k x k pixels gives back to the large photodiodes.  Areas in m².
#pragma once

namespace sehdr::pixel {

struct AreaInputs {
    double pitch_m = 19.6e-6;   // pixel.pitch
    double fill_factor = 0.25;  // pixel.fill_factor: large photodiode / pixel area, paper's pixel
    double m = 1.0;             // pixel.m: small photodiode area = large area / m
    double buffer_m2 = 20e-12;  // pixel.area.buffer: one buffer (comparator inverter + its n-well share)
    double switch_m2 = 2e-12;   // pixel.area.switch: one GL_EN switch (2 per node: 4 neighbours, each shared)
    int va_share = 1;           // pixel.va_share: k
};

struct AreaEstimate {
    double pixel_m2;              // pitch²
    double large_pd_m2;           // fill_factor · pitch² (paper's pixel)
    double small_pd_m2;           // large / m
    double per_node_m2;           // small photodiode + buffer + 2 switches
    double freed_per_pixel_m2;    // per_node · (1 − 1/k²): area a shared node gives back per pixel
    double fill_factor_unshared;  // the paper's pixel
    double fill_factor_shared;    // the freed area added to each large photodiode, same pitch
};

// Throws std::invalid_argument when the paper's pixel does not fit its pitch
// (large + small photodiode + buffer + switches > pitch²).
AreaEstimate estimate_area(const AreaInputs& in);

}  // namespace sehdr::pixel
