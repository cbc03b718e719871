#include "app/full_config.hpp"

#include "app/sehdr_system.hpp"
#include "energy/energy_params.hpp"
#include "sc/fpga_register_bank.hpp"
#include "stimuli/scene_variants.hpp"
#include "stimuli/sequence_spec.hpp"
#include "stimuli/stimulus.hpp"
#include "switches/switch_kind.hpp"
#include "tuner/tuner_variants.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <stdexcept>
#include <vector>

namespace sehdr::app {

void register_all(config::Registry& r, FullConfig& c)
{
    config::register_core_params(r, c.core);
    stimuli::register_scene_params(r, c.scene);
    tuner::register_tuner_params(r, c.tuner);
    rc::register_rc_params(r, c.rc);
    noise::register_noise_params(r, c.noise);
    energy::register_energy_params(r, c.energy);
    // Estimates of the prototype's test board (USB 2.0 bulk link; the paper gives no figures).
    r.add_real("host_link.latency", &c.host.link_latency_s, 1e-3)
        .unit("s")
        .range(0, 1)
        .describe("one-way latency of a host-link transaction (frame transfer or register write); estimate");
    r.add_real("host_link.bandwidth", &c.host.link_bandwidth_bps, 35e6)
        .unit("B/s")
        .range(0, 1e12)
        .open_below()
        .describe("sustained payload bandwidth of the host link (frames FPGA -> PC); estimate");
    r.add_int("scenario.dim_frame", &c.scenario.dim_frame, 0)
        .range(0, 10000000)
        .describe("scenario extra: from this frame on the illumination is scaled by scenario.dim_factor "
                  "(a step in sequence.illumination); 0 = off; the embedded default scenario sets 20");
    r.add_real("scenario.dim_factor", &c.scenario.dim_factor, 1.0)
        .range(0, 1e6)
        .open_below()
        .describe("scenario extra: illumination factor from scenario.dim_frame on; the default scenario sets 0.1");
    r.add_bool("scenario.window_light", &c.scenario.window_light, false)
        .describe("scenario extra: the window of builtin:room (columns 0.56..0.86, rows 0.12..0.56 of the array) "
                  "keeps its brightness from scenario.dim_frame on (a region light of gain 1/dim_factor); "
                  "needs scene.file = builtin:room; the default scenario sets true");
    r.add_real("host.compute_time", &c.host.compute_time_s, 120e-6)
        .unit("s")
        .range(0, 1)
        .describe("host computation per frame annotated on the T_adj write (paper: 120 us on an i7-2640M)");
}

namespace {

// Limits derived from the model's costs, checked before anything is allocated
// (docs/cli.md, "Limits").
void check_resource_limits(const FullConfig& c)
{
    const auto& a = c.core.array;
    const double pixels = double(a.width) * double(a.height);
    if (pixels > double(max_array_pixels))
        throw config::ConfigError(fmt::format(
            "array.width x array.height = {} x {} = {:.4g} pixels exceeds the limit of {} pixels (8K UHD; the model "
            "keeps about 64 bytes per pixel)",
            a.width, a.height, pixels, max_array_pixels));
    const auto& f = c.scene.sequence.flicker;
    if (f.depth > 0) {
        // One gain segment is one event (a kernel pass) per frame.
        const double events = c.core.sequencer.t_max_s * f.frequency_hz * double(f.segments);
        if (events > double(max_flicker_events_per_frame))
            throw config::ConfigError(fmt::format(
                "sequence.flicker: sequencer.t_max x frequency x segments = {} s x {} Hz x {} = {:.4g} gain steps per "
                "frame exceeds the limit of {}",
                c.core.sequencer.t_max_s, f.frequency_hz, f.segments, events, max_flicker_events_per_frame));
    }
    // The VCD's display samples run at t_max / N over the whole frame period: a
    // short t_max with a long frame period writes megabytes per frame.
    const auto& o = c.core.output;
    if (!o.vcd.empty() && o.vcd_samples_per_frame > 0) {
        const double samples =
            double(o.vcd_samples_per_frame) * c.core.sequencer.frame_period_s / c.core.sequencer.t_max_s;
        if (samples > double(max_vcd_samples_per_frame))
            throw config::ConfigError(fmt::format(
                "output.vcd: output.vcd_samples_per_frame x sequencer.frame_period / sequencer.t_max = {} x {} s / {} s "
                "= {:.4g} display samples per frame exceeds the limit of {} (the probes are sampled every t_max / "
                "vcd_samples_per_frame for the whole frame period): lower output.vcd_samples_per_frame or "
                "sequencer.frame_period, or set output.vcd_samples_per_frame = 0 (exact breakpoints only)",
                o.vcd_samples_per_frame, c.core.sequencer.frame_period_s, c.core.sequencer.t_max_s, samples,
                max_vcd_samples_per_frame));
    }
    // The finite-RC solver with mismatch works on the 2-D switch grid of the Va nodes.
    const bool rc_mismatch = c.core.switches.model == switches::Kind::rc && c.core.effects.mismatch_enabled;
    const int k = std::max(c.core.pixel.va_share, 1);
    const int node_w = (a.width + k - 1) / k, node_h = (a.height + k - 1) / k;
    if (rc_mismatch && (node_w < 2 || node_h < 2))
        throw config::ConfigError(fmt::format(
            "switches.model = rc with mismatch.enabled = true needs a Va node grid of at least 2 x 2 "
            "(array.width x array.height = {} x {} with pixel.va_share = {} gives {} x {}): the mismatched RC solver "
            "works on the 2-D switch grid; for a single row or column use switches.model = ideal, or "
            "mismatch.enabled = false (the uniform RC solver handles it)",
            a.width, a.height, k, node_w, node_h));
    // The shared pixel's area figure (summary.json, compare, sweep) needs the paper's pixel to fit
    // its pitch: refuse the run before it starts rather than fail at its summary.
    if (c.core.pixel.va_share > 1) {
        const pixel::AreaInputs ai = area_inputs(c);
        try {
            pixel::estimate_area(ai);
        } catch (const std::invalid_argument& e) {
            throw config::ConfigError(fmt::format("pixel.va_share = {}: {}", ai.va_share, e.what()));
        }
    }
    // The host link must carry a frame per frame period, or frames queue without bound.
    const double frame_bytes = pixels * (c.core.adc.bits <= 8 ? 1.0 : 2.0);
    const double transfer_s = c.host.link_latency_s + frame_bytes / c.host.link_bandwidth_bps;
    if (transfer_s > c.core.sequencer.frame_period_s)
        throw config::ConfigError(fmt::format(
            "host_link.bandwidth = {} B/s (latency {} s) needs {:.4g} s to deliver one {:.0f}-byte frame, longer than "
            "sequencer.frame_period = {} s: frames would queue without bound",
            c.host.link_bandwidth_bps, c.host.link_latency_s, transfer_s, frame_bytes,
            c.core.sequencer.frame_period_s));
    // The FPGA register file refuses some values the key ranges allow; say so before elaborating.
    try {
        fpga::RegisterBank probe(frame_settings_from(c.core), "fpga");
    } catch (const std::invalid_argument& e) {
        throw config::ConfigError(fmt::format(
            "sequencer.t_adj / t_max / frame_period, switches.pulse_width: refused by the FPGA registers: {}",
            e.what()));
    }
}

}  // namespace

pixel::AreaInputs area_inputs(const FullConfig& c)
{
    pixel::AreaInputs ai;
    ai.pitch_m = c.scene.radiometry.pitch_m;
    ai.fill_factor = c.scene.radiometry.fill_factor;
    ai.m = c.core.pixel.m;
    ai.buffer_m2 = c.core.pixel.area_buffer_m2;
    ai.switch_m2 = c.core.pixel.area_switch_m2;
    ai.va_share = c.core.pixel.va_share;
    return ai;
}

void validate_all(const FullConfig& c)
{
    config::validate_core(c.core);
    if (const auto w = config::c_a_rule_warning(c.core); !w.empty()) std::cerr << "sehdr: warning: " << w << "\n";
    check_resource_limits(c);
    tuner::validate_tuner(c.tuner);
    noise::validate_noise(c.noise);
    if (c.core.switches.model == switches::Kind::rc)
        // T_adj >= T_max has no pulse, so no pulse can overlap the next one.
        rc::validate_rc(c.rc, c.core.pixel.c_a_f, c.core.switches.pulse_width_s,
                        c.core.sequencer.t_adj_s < c.core.sequencer.t_max_s ? c.core.sequencer.t_adj_s : 0.0);
    if (c.tuner.policy != tuner::PolicyKind::fixed && c.tuner.delta_t_adj_s < c.core.switches.pulse_width_s)
        throw config::ConfigError(fmt::format(
            "tuner.delta_t_adj = {} s is shorter than switches.pulse_width = {} s: the first tuned T_adj would overlap its pulses",
            c.tuner.delta_t_adj_s, c.core.switches.pulse_width_s));
    const double ns = c.tuner.delta_t_adj_s * 1e9;
    if (std::fabs(ns - std::round(ns)) > 1e-3)  // 1 ps: only decimal round-off passes
        throw config::ConfigError(
            fmt::format("tuner.delta_t_adj = {} s is not a whole number of nanoseconds (register resolution)",
                        c.tuner.delta_t_adj_s));
}

void apply_scenario_extras(FullConfig& c)
{
    const auto& x = c.scenario;
    auto& seq = c.scene.sequence;
    if (x.window_light && x.dim_frame == 0)
        throw config::ConfigError(
            "scenario.window_light = true needs scenario.dim_frame > 0 (the frame the room dims)");
    if (x.window_light && c.scene.file != "builtin:room")
        throw config::ConfigError(fmt::format(
            "scene.file = {} is not builtin:room, but scenario.window_light = true would light builtin:room's "
            "window rectangle on it (an extra of the default scenario): --set scenario.window_light=false "
            "(and scenario.dim_frame=0 to drop the frame-{} dimming too)",
            c.scene.file, x.dim_frame));
    if (x.dim_frame == 0) return;
    if (!seq.illumination.keys.empty())
        throw config::ConfigError(
            fmt::format("scenario.dim_frame = {} and sequence.illumination both set the illumination: use one of them",
                        x.dim_frame));
    seq.illumination.interpolation = stimuli::Interpolation::step;
    seq.illumination.keys = {{0, 1.0}, {x.dim_frame, x.dim_factor}};
    seq.illumination.origin = "scenario.dim_frame";
    if (x.window_light) {
        const int w = c.core.array.width, h = c.core.array.height;
        // At least one pixel wide and high, inside the array, at any array size (1x1 included).
        const long x0 = std::min<long>(std::lround(0.56 * w), w - 1);
        const long x1 = std::max<long>(std::lround(0.86 * w), x0 + 1);
        const long y0 = std::min<long>(std::lround(0.12 * h), h - 1);
        const long y1 = std::max<long>(std::lround(0.56 * h), y0 + 1);
        stimuli::RegionLight l;
        l.x = int(x0);
        l.y = int(y0);
        l.w = int(x1 - x0);
        l.h = int(y1 - y0);
        l.gain = 1.0 / x.dim_factor;
        l.on = x.dim_frame;
        l.origin = "scenario.window_light";
        seq.lights.push_back(l);
    }
}

std::string describe_scenario_extras(const FullConfig& c)
{
    const auto& x = c.scenario;
    if (x.dim_frame == 0) return "none (scenario.dim_frame = 0)";
    std::string s = fmt::format("illumination x{} from frame {} (scenario.dim_frame = {}, scenario.dim_factor = {})",
                                x.dim_factor, x.dim_frame, x.dim_frame, x.dim_factor);
    if (x.window_light) s += ", builtin:room's window keeps its brightness (scenario.window_light = true)";
    return s;
}

}  // namespace sehdr::app
