// register_scene_params: every stimulus key, its default, unit and meaning.
#include <yaml-cpp/yaml.h>

#include "config/param_registry.hpp"
#include "stimuli/builtin_scenes.hpp"
#include "stimuli/stimulus.hpp"

namespace sehdr::stimuli {

void register_scene_params(config::Registry& reg, SceneConfig& c)
{
    const SceneConfig d;  // defaults live in one place: the struct initialisers
    const std::string builtins = name_list_text<BuiltinScene>();

    reg.add_text("scene.file", &c.file, d.file)
        .describe("Scene: a file (.hdr, .exr, 16-bit linear PNG/TIFF, float TIFF) or builtin:NAME (" + builtins + ")");
    reg.add_enum("scene.units", &c.units, d.units, stimuli::names(SceneUnits{}))
        .describe("Meaning of the scene values: photocurrent (A per pixel, large photodiode), relative (scaled so "
                  "frame 0's mean is scene.mean_photocurrent), illuminance (lx at the sensor), luminance (cd/m² "
                  "through the lens)");
    reg.add_enum("scene.fit", &c.fit, d.fit, stimuli::names(SceneFit{}))
        .describe("Fitting a scene file to the array: exact (sizes must match), resize (area-averaging, "
                  "flux-conserving; stretches if aspect differs), crop (window at scene.crop_x, scene.crop_y), "
                  "contain (aspect kept, whole scene, unlit bars), cover (aspect kept, array filled, centre kept)");
    reg.add_int("scene.crop_x", &c.crop_x, d.crop_x)
        .unit("px")
        .range(0, 1e9)
        .describe("Left column of the crop window in the scene file (scene.fit = crop)");
    reg.add_int("scene.crop_y", &c.crop_y, d.crop_y)
        .unit("px")
        .range(0, 1e9)
        .describe("Top row of the crop window in the scene file (scene.fit = crop)");
    reg.add_real("scene.mean_photocurrent", &c.mean_photocurrent_a, d.mean_photocurrent_a)
        .unit("A")
        .range(0, 1)
        .open_below()
        .describe("Mean large-photodiode photocurrent of frame 0 with scene.units = relative (1.5 pA: the mean "
                  "pixel reaches v_mid at 10 ms with 20 fF and 0.75 V)");
    reg.add_real("scene.scale", &c.scale, d.scale)
        .range(0, 1e300)
        .open_below()
        .describe("Multiplier from file values to scene.units (e.g. amperes per 16-bit code); not used by relative");
    reg.add_seed("scene.seed", &c.seed, d.seed).describe("Seed of the procedural (builtin:) scenes");

    reg.add_real("scene.builtin.span_db", &c.builtin.span_db, d.builtin.span_db)
        .unit("dB")
        .range(0, 400)
        .open_below()
        .describe("gradient and step_wedge: exact span end to end; bimodal: ratio of the two levels");
    reg.add_int("scene.builtin.steps", &c.builtin.steps, d.builtin.steps)
        .range(2, 1e6)
        .describe("step_wedge: number of patches (equal dB steps, dim left to bright right)");
    reg.add_real("scene.builtin.log_sigma", &c.builtin.log_sigma, d.builtin.log_sigma)
        .range(0, 20)
        .open_below()
        .describe("lognormal: standard deviation of ln(value) (exact over the plane)");
    reg.add_real("scene.builtin.correlation", &c.builtin.correlation_px, d.builtin.correlation_px)
        .unit("px")
        .range(0, 1e4)
        .describe("lognormal, bimodal: Gaussian correlation length of the texture (0 = white)");
    reg.add_real("scene.builtin.bright_fraction", &c.builtin.bright_fraction, d.builtin.bright_fraction)
        .range(0, 1)
        .open_below()
        .open_above()
        .describe("bimodal: fraction of pixels in the bright mode");
    reg.add_real("scene.builtin.texture", &c.builtin.texture_sigma, d.builtin.texture_sigma)
        .range(0, 20)
        .describe("bimodal: standard deviation of ln(texture) within each mode");

    reg.add_real("pixel.pitch", &c.radiometry.pitch_m, d.radiometry.pitch_m)
        .unit("m")
        .range(0, 1e-3)
        .open_below()
        .describe("Pixel pitch (prototype: 19.6 µm)");
    reg.add_real("pixel.fill_factor", &c.radiometry.fill_factor, d.radiometry.fill_factor)
        .range(0, 1)
        .open_below()
        .describe("Large-photodiode area / pixel area (estimate 0.25: two photodiodes, buffer and switches share "
                  "the pixel)");
    reg.add_real("pixel.quantum_efficiency", &c.radiometry.quantum_efficiency, d.radiometry.quantum_efficiency)
        .range(0, 1)
        .open_below()
        .describe("Electrons per incident photon at 555 nm (estimate 0.5 for a 0.18 µm n-well photodiode)");
    reg.add_real("optics.f_number", &c.radiometry.f_number, d.radiometry.f_number)
        .range(0, 1e3)
        .open_below()
        .describe("Lens f-number N for scene.units = luminance: E = π·L·T/(4N²)");
    reg.add_real("optics.transmission", &c.radiometry.transmission, d.radiometry.transmission)
        .range(0, 1)
        .open_below()
        .describe("Lens transmission T for scene.units = luminance");
    reg.add_real("optics.photon_flux_per_lux", &c.radiometry.photon_flux_per_lux, d.radiometry.photon_flux_per_lux)
        .unit("1/(s·m²·lx)")
        .range(0, 1e20)
        .open_below()
        .describe(
            "Photons per second per m² per lux: λ/(683 lm/W·h·c) for 555 nm (4.09e15); about 1.1e16 for daylight over 400-700 nm");

    SequenceSpec& s = c.sequence;
    reg.add_node(
           "sequence.files", [&s](const YAML::Node& n, const std::string& origin) { s.files = parse_files(n, origin); },
           [&s] { return show_files(s.files); })
        .describe("Scene file per frame (replaces scene.file): a list of paths, or {pattern: 'f_%04d.exr', first, "
                  "count}");
    reg.add_node(
           "sequence.illumination",
           [&s](const YAML::Node& n, const std::string& origin) { s.illumination = parse_illumination(n, origin); },
           [&s] { return show_illumination(s.illumination); })
        .describe("Global gain keyframes {interpolation: linear|log|step, keys: [[frame, gain], ...]} "
                  "(ramps and steps)");
    reg.add_node(
           "sequence.lights",
           [&s](const YAML::Node& n, const std::string& origin) { s.lights = parse_lights(n, origin); },
           [&s] { return show_lights(s.lights); })
        .describe("Region lights switching at a frame: [{rect: [x, y, w, h], gain, on, off}, ...]");
    reg.add_node(
           "sequence.spots", [&s](const YAML::Node& n, const std::string& origin) { s.spots = parse_spots(n, origin); },
           [&s] { return show_spots(s.spots); })
        .describe("Added bright Gaussian spots: [{from: [x, y], to: [x, y], frames: [f0, f1], sigma (px), peak "
                  "(A)}, ...]");
    reg.add_node(
           "sequence.pan", [&s](const YAML::Node& n, const std::string& origin) { s.pan = parse_pan(n, origin); },
           [&s] { return show_pan(s.pan); })
        .describe("Camera pan: the array window moves over the scene {from: [x, y], to: [x, y], frames: [f0, f1]} "
                  "(needs scene.fit = crop)");
    reg.add_real("sequence.flicker.depth", &s.flicker.depth, d.sequence.flicker.depth)
        .range(0, 1)
        .describe("Mains flicker modulation depth (0 = steady light, 1 = full-wave rectified sine)");
    reg.add_real("sequence.flicker.frequency", &s.flicker.frequency_hz, d.sequence.flicker.frequency_hz)
        .unit("Hz")
        .range(0, 1e9)
        .open_below()
        .describe("Flicker frequency of the light output (2× mains: 100 Hz on 50 Hz)");
    reg.add_int("sequence.flicker.segments", &s.flicker.segments, d.sequence.flicker.segments)
        .range(1, 1e6)
        .describe("Piecewise-constant gain segments per flicker period (each holds the exact mean of the waveform)");
    reg.add_real("sequence.flicker.t_offset", &s.flicker.t_offset_s, d.sequence.flicker.t_offset_s)
        .unit("s")
        .range(-1e9, 1e9)
        .describe("Waveform time at the start of frame 0 (0 = a light minimum)");
    reg.add_real("sequence.frame_period", &s.frame_period_s, d.sequence.frame_period_s)
        .unit("s")
        .range(0, 1e9)
        .describe("Spacing of frame starts for the flicker phase (0 = the frame's t_max)");
    reg.add_enum("sequence.after_end", &s.after_end, d.sequence.after_end, stimuli::names(AfterEnd{}))
        .describe("Frames past the end of sequence.files: loop from the first file, or hold the last");
}

}  // namespace sehdr::stimuli
