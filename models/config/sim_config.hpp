// The simulator's configuration: every key of docs/design.md §7 and the
// sections that grew from it, as typed members registered with their default,
// unit, description and range.
#pragma once

#include "config/param_registry.hpp"
#include "kernels/adc_params.hpp"
#include "kernels/derived_params.hpp"
#include "kernels/pixel_model.hpp"
#include "switches/switch_kind.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace sehdr::config {

struct ArrayConfig {
    int width = 320;
    int height = 240;
};

struct PixelConfig {
    double v_reset_v, v_mid_v, va_floor_v, vpx_floor_v;
    double c_px_f, c_a_f, m;
    // pixel.c_a was given: otherwise it follows the small photodiode's area,
    // c_a = c_px / m (the registry keeps it so whenever pixel.c_px or pixel.m is set).
    bool c_a_given = false;
    // Pixel architecture: one small photodiode, Va node and buffer per
    // va_share x va_share block (1 = the paper's pixel).
    int va_share = 1;
    double area_buffer_m2 = 20e-12;  // pixel.area.buffer (area estimate only)
    double area_switch_m2 = 2e-12;   // pixel.area.switch (area estimate only)
};

struct BufferConfig {
    double offset_v;      // systematic threshold offset of every buffer (V)
    double hysteresis_v;  // full width (V)
    double delay_s;       // propagation delay (s)
};

struct AdcConfig {
    int bits;
    double v_dark_v, v_sat_v;
};

struct SwitchConfig {
    switches::Kind model;  // ideal | rc (switches::names)
    double pulse_width_s;
};

struct SequencerConfig {
    double t_adj_s, t_max_s, frame_period_s, t_reset_s, t_row_s;
    bool linear_test_mode;  // reset value of CTRL.LINEAR_TEST_MODE: buffers forced on
};

struct Probe {
    std::string name;
    int x, y;
};

struct OutputConfig {
    bool dump_analog;
    int png_every;              // write frame_NNNN.png for every n-th frame (1 = all, 0 = none)
    std::string vcd;            // path of the VCD, empty = none
    int vcd_samples_per_frame;  // display-rate samples of each probe per frame
    bool fst = false;           // also convert the VCD to FST (vcd2fst) after the run
    int vcd_rc_samples = 8;     // probe samples inside each finite-RC transient
    bool plots;                 // run scripts/plot_run.py after the run when available
    std::vector<Probe> probes;  // empty = automatic dark, mid and bright pixels
};

struct RunConfig {
    int frames;
    int threads;  // 0 = all cores
};

struct EffectsConfig {
    bool noise_enabled, mismatch_enabled;
};

// Register every key of the sections above into `reg`, bound to `cfg`'s members.
struct CoreConfig {
    ArrayConfig array;
    PixelConfig pixel;
    BufferConfig buffers;
    AdcConfig adc;
    SwitchConfig switches;
    SequencerConfig sequencer;
    OutputConfig output;
    RunConfig run;
    EffectsConfig effects;
};

void register_core_params(Registry& reg, CoreConfig& cfg);

// The m / C_a rule (docs/config.md, pixel.c_a): the capacitance of the small
// photodiode, C_a, follows its area (large area / m) unless given.  Returns an
// empty string when consistent, else a warning naming the keys (C_a given and
// not c_px / m: Va then slews C_px/(m C_a) times faster than Vpx).
std::string c_a_rule_warning(const CoreConfig& cfg);

// Cross-key checks of the core sections (each throws ConfigError naming the
// keys and values involved).
void validate_core(const CoreConfig& cfg);

// The array's electrical constants from the pixel and buffer sections (the
// one place that maps configuration onto the physics).
inline kernels::ElectricalParams electrical_params(const CoreConfig& c)
{
    kernels::ElectricalParams e;
    e.v_reset_v = c.pixel.v_reset_v;
    e.v_mid_v = c.pixel.v_mid_v;
    e.va_floor_v = c.pixel.va_floor_v;
    e.vpx_floor_v = c.pixel.vpx_floor_v;
    e.c_px_f = c.pixel.c_px_f;
    e.c_a_f = c.pixel.c_a_f;
    e.m = c.pixel.m;
    e.hysteresis_v = c.buffers.hysteresis_v;
    e.buffer_delay_s = c.buffers.delay_s;
    return e;
}

// Threshold of every buffer before per-pixel offsets: Vmid + systematic offset
// (the one formula; derive() and every other user call it).
inline double uniform_threshold_v(const CoreConfig& c) { return c.pixel.v_mid_v + c.buffers.offset_v; }

// The derived parameters of the chip, built once from the configuration.
inline kernels::DerivedParams derive(const CoreConfig& c)
{
    kernels::DerivedParams d;
    d.electrical = electrical_params(c);
    d.vth_uniform_v = uniform_threshold_v(c);
    d.k_a_uniform = 1.0 / (c.pixel.m * c.pixel.c_a_f);
    d.inv_c_px = 1.0 / c.pixel.c_px_f;
    d.adc.bits = c.adc.bits;
    d.adc.v_dark_v = c.adc.v_dark_v;
    d.adc.v_sat_v = c.adc.v_sat_v;
    return d;
}

// Rows are read out one after the other: the readout time of one frame (s).
inline double readout_time_s(const CoreConfig& c) { return c.sequencer.t_row_s * c.array.height; }

}  // namespace sehdr::config
