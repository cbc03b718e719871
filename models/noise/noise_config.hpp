// Keys of the noise and mismatch models and of the characterization
// testbench (docs/models/noise_and_characterization.md).  The master
// switches noise.enabled and mismatch.enabled are the core's
// (config::EffectsConfig); C_a mismatch is the rc area's
// mismatch.c_a_sigma_rel / mismatch.rc_seed, reused here so that the array
// and the RC solver see the same capacitances.
#pragma once

#include <cstdint>

namespace sehdr::config {
class Registry;
}

namespace sehdr::noise {

struct DarkCurrentConfig {
    double large_a;      // noise.dark_current.large: at the reference temperature (A)
    double small_a;      // noise.dark_current.small (A)
    double reference_k;  // noise.dark_current.reference_temperature (K)
    double doubling_k;   // noise.dark_current.doubling_temperature (K)
};

struct TemporalNoiseConfig {
    std::uint64_t seed;    // noise.seed
    double temperature_k;  // noise.temperature (K): kTC and dark current
    bool photon_shot;      // noise.photon_shot: Poisson on the large photodiode's electrons
    bool va_shot;          // noise.va_shot: Va shot noise as per-frame threshold jitter
    bool reset_ktc;        // noise.reset_ktc: kTC on Vpx and Va at RST
    bool pulse_ktc;        // noise.pulse_ktc: kTC on Va each time the switches open
    double read_sigma_v;   // noise.read_sigma (V rms at the Vpx node)
    DarkCurrentConfig dark;
};

struct MismatchConfig {
    std::uint64_t seed;        // mismatch.seed
    double prnu;               // mismatch.prnu: relative sigma of the photo-response gain
    double ratio_sigma;        // mismatch.ratio_sigma: relative sigma of the small/large ratio
    double threshold_sigma_v;  // mismatch.threshold_sigma: buffer offset sigma (V)
    double dsnu;               // mismatch.dsnu: relative sigma of the dark current (log-normal)
    double hot_fraction;       // mismatch.hot_pixel_fraction
    double hot_scale;          // mismatch.hot_pixel_scale: mean extra dark-current factor of a hot pixel
};

struct CharacterizeConfig {
    int points;           // characterize.points: illuminated points (dark to beyond saturation)
    int spatial_frames;   // characterize.spatial_frames: L frames averaged for DSNU / PRNU
    double overdrive;     // characterize.overdrive: top of the sweep / analytic saturation
    double t_int_min_s;   // characterize.t_int_min: shortest integration the loop can make (s)
    double scene_mean_a;  // characterize.scene_mean: mean photocurrent of the one-frame DR figures (A)
};

struct NoiseConfig {
    TemporalNoiseConfig noise;
    MismatchConfig mismatch;
    CharacterizeConfig characterize;
};

void register_noise_params(config::Registry& reg, NoiseConfig& cfg);
// Throws config::ConfigError naming the key (negative sigmas, rates or
// temperatures below 0 K, for configs built in code as well).
void validate_noise(const NoiseConfig& cfg);

// Dark current at temperature T: I_ref * 2^((T - T_ref) / T_double).
double dark_current_at(double i_ref_a, const DarkCurrentConfig& d, double temperature_k);

constexpr double kBoltzmann_J_per_K = 1.380649e-23;
constexpr double kElementaryCharge_C = 1.602176634e-19;

}  // namespace sehdr::noise
