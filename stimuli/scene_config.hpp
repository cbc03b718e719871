// Every stimulus parameter, as plain members (defaults here equal the
// registered ones, so a default-constructed SceneConfig is the default scene).
#pragma once

#include <cstdint>
#include <string>

#include "stimuli/scene_variants.hpp"
#include "stimuli/sequence_spec.hpp"

namespace sehdr::stimuli {

// Parameters of the procedural scenes (scene.builtin.*).
struct BuiltinParams {
    double span_db = 100.0;         // gradient, step_wedge: exact span; bimodal: mode ratio
    int steps = 11;                 // step_wedge patches
    double log_sigma = 1.5;         // lognormal: std dev of ln(value)
    double correlation_px = 2.0;    // lognormal, bimodal: Gaussian correlation length (px)
    double bright_fraction = 0.25;  // bimodal: fraction of bright pixels
    double texture_sigma = 0.2;     // bimodal: std dev of ln texture on each mode
};

// Radiometric chain from scene units to large-photodiode photocurrent.
struct Radiometry {
    double pitch_m = 19.6e-6;         // pixel.pitch
    double fill_factor = 0.25;        // pixel.fill_factor (large photodiode)
    double quantum_efficiency = 0.5;  // pixel.quantum_efficiency at 555 nm
    double f_number = 2.0;            // optics.f_number
    double transmission = 0.9;        // optics.transmission
    // optics.photon_flux_per_lux (1/(s·m²·lx)): photons per second per m² per
    // lux for monochromatic 555 nm light, λ / (683 lm/W · h · c) = 4.0906e15.
    double photon_flux_per_lux = 555e-9 / (683.0 * 6.62607015e-34 * 299792458.0);
};

struct SceneConfig {
    std::string file = "builtin:room";        // path or builtin:NAME
    SceneUnits units = SceneUnits::relative;  // scene.units
    SceneFit fit = SceneFit::resize;          // scene.fit
    int crop_x = 0, crop_y = 0;               // crop window top-left (scene pixels)
    double mean_photocurrent_a = 1.5e-12;
    double scale = 1.0;  // file value × scale = quantity in scene.units
    std::uint64_t seed = 1;
    BuiltinParams builtin;
    Radiometry radiometry;
    SequenceSpec sequence;
};

}  // namespace sehdr::stimuli
