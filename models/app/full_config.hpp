// Every configuration section of a run, registered in one registry.
#pragma once

#include "config/param_registry.hpp"
#include "config/sim_config.hpp"
#include "energy/energy_model.hpp"
#include "noise/noise_config.hpp"
#include "pixel/pixel_area.hpp"
#include "rc/rc_config.hpp"
#include "stimuli/scene_config.hpp"
#include "tuner/tuner_config.hpp"

#include <cstdint>
#include <string>

namespace sehdr::app {

struct HostConfig {
    double link_latency_s;      // host_link.latency
    double link_bandwidth_bps;  // host_link.bandwidth (bytes/s)
    double compute_time_s;      // host.compute_time
};

// The default scenario's extras as their own keys (scenario.*), expanded into
// sequence.illumination / sequence.lights by apply_scenario_extras, so that a
// scene swap shows (and refuses) what it would otherwise inherit unnoticed.
struct ScenarioExtras {
    int dim_frame = 0;          // from this frame on the illumination is x dim_factor; 0 = off
    double dim_factor = 1.0;    // illumination factor from dim_frame on
    bool window_light = false;  // builtin:room's window keeps its brightness from dim_frame on
};

struct FullConfig {
    config::CoreConfig core;
    stimuli::SceneConfig scene;
    tuner::TunerConfig tuner;
    rc::RcConfig rc;
    HostConfig host;
    noise::NoiseConfig noise;     // noise.*, mismatch.*, characterize.* (models/noise)
    energy::Coefficients energy;  // energy.* (models/energy)
    ScenarioExtras scenario;
};

// Resource limits checked up front (derived from the model's costs; docs/cli.md).
constexpr std::int64_t max_array_pixels = std::int64_t(1) << 25;  // 33.5 M: 8K UHD (7680x4320) fits
constexpr std::int64_t max_flicker_events_per_frame = 10000;      // gain steps (kernel passes) per frame
// Display-rate probe samples per frame period in a VCD (the sampler runs every
// t_max / output.vcd_samples_per_frame over the whole frame period).
constexpr std::int64_t max_vcd_samples_per_frame = 100000;

void register_all(config::Registry& reg, FullConfig& cfg);
// Cross-section checks; throws config::ConfigError naming the key.
void validate_all(const FullConfig& cfg);
// Inputs of the pixel-area estimate (pixel.pitch, pixel.fill_factor, pixel.m, pixel.area.*,
// pixel.va_share), for summary.json, compare and sweep.
pixel::AreaInputs area_inputs(const FullConfig& cfg);
// Expands scenario.* into the scene sequence for a width x height array;
// throws config::ConfigError on a conflict (see ScenarioExtras).
void apply_scenario_extras(FullConfig& cfg);
// One line describing the active extras ("none" when off), for --check.
std::string describe_scenario_extras(const FullConfig& cfg);

}  // namespace sehdr::app
