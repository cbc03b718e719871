// Scene units to large-photodiode photocurrent.
//
//   photocurrent:  I = value · scale                                  [A]
//   illuminance:   I = q · QE · FF · p² · K · E,  E = value · scale    [lx at the sensor plane]
//   luminance:     E = π · L · T / (4 N²),        L = value · scale    [cd/m² in the scene]
//   relative:      I = value · mean_photocurrent / mean(frame 0)
// q elementary charge, QE quantum efficiency, FF fill factor of the large
// photodiode, p pixel pitch, K photons per second per m² per lux, T lens
// transmission, N f-number (object at infinity, on axis: no cos⁴ fall-off).
#pragma once

#include <string>

#include "stimuli/scene_config.hpp"

namespace sehdr::stimuli {

constexpr double kElementaryCharge_C = 1.602176634e-19;

// Photocurrent per lux at the sensor plane (A/lx).
double amperes_per_lux(const Radiometry& r);
// Sensor-plane illuminance per scene luminance (lx per cd/m²): π·T/(4·N²).
double lux_per_luminance(const Radiometry& r);
// Factor from a file value to amperes for absolute units (photocurrent,
// illuminance, luminance); throws for `relative`, which depends on the scene.
double amperes_per_unit(SceneUnits units, const Radiometry& r, double scale);

// Range checks of the radiometric keys (ConfigError naming the key).
void validate_radiometry(const Radiometry& r);

}  // namespace sehdr::stimuli
