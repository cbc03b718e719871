#include "stimuli/radiometry.hpp"

#include <cmath>

#include <fmt/format.h>

#include "config/param_registry.hpp"

namespace sehdr::stimuli {

double amperes_per_lux(const Radiometry& r)
{
    return kElementaryCharge_C * r.quantum_efficiency * r.fill_factor * r.pitch_m * r.pitch_m * r.photon_flux_per_lux;
}

double lux_per_luminance(const Radiometry& r) { return M_PI * r.transmission / (4.0 * r.f_number * r.f_number); }

double amperes_per_unit(SceneUnits units, const Radiometry& r, double scale)
{
    switch (units) {
    case SceneUnits::photocurrent: return scale;
    case SceneUnits::illuminance: return scale * amperes_per_lux(r);
    case SceneUnits::luminance: return scale * lux_per_luminance(r) * amperes_per_lux(r);
    case SceneUnits::relative: break;
    }
    throw config::ConfigError(fmt::format("scene.units = {}: no fixed conversion factor", name(units)));
}

namespace {
void check(bool ok, const char* key, double v, const char* what)
{
    if (!ok) throw config::ConfigError(fmt::format("{} = {}: {}", key, v, what));
}
}  // namespace

void validate_radiometry(const Radiometry& r)
{
    const auto fin = [](double v) { return std::isfinite(v); };
    check(fin(r.pitch_m) && r.pitch_m > 0.0, "pixel.pitch", r.pitch_m, "must be > 0 (m)");
    check(fin(r.fill_factor) && r.fill_factor > 0.0 && r.fill_factor <= 1.0, "pixel.fill_factor", r.fill_factor,
          "must be in (0, 1]");
    check(fin(r.quantum_efficiency) && r.quantum_efficiency > 0.0 && r.quantum_efficiency <= 1.0,
          "pixel.quantum_efficiency", r.quantum_efficiency, "must be in (0, 1]");
    check(fin(r.f_number) && r.f_number > 0.0, "optics.f_number", r.f_number, "must be > 0");
    check(fin(r.transmission) && r.transmission > 0.0 && r.transmission <= 1.0, "optics.transmission", r.transmission,
          "must be in (0, 1]");
    check(fin(r.photon_flux_per_lux) && r.photon_flux_per_lux > 0.0, "optics.photon_flux_per_lux",
          r.photon_flux_per_lux, "must be > 0 (photons/(s·m²·lx))");
}

}  // namespace sehdr::stimuli
