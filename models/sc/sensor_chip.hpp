// sensor_chip: the smart image sensor (docs/design.md §6).
//
//   photodiode_array  (Vpx, Va planes)   switch_network (ideal | rc)
//   threshold_buffers (Vmid, δ, hyst.)   column_adc     (rows over TLM)
//
// One method reacts to the control lines in a fixed order (RST, GL_EN, READ),
// so edges that coincide (T_adj = 0 raises GL_EN as RST falls) are handled
// the same way every run.  Probed pixels are followed exactly: their crossing
// and clipping times are SystemC events, and their Va, Vpx and buffer output
// are signals for the VCD.
#pragma once

#include "config/sim_config.hpp"
#include "sc/analog_trace.hpp"
#include "sc/column_adc.hpp"
#include "sc/photodiode_array.hpp"
#include "sc/switch_network.hpp"
#include "sc/threshold_buffers.hpp"
#include "stimuli/stimulus.hpp"

#include <systemc>

#include <deque>
#include <functional>
#include <string>
#include <vector>

namespace sehdr::sc {

// What the chip hands to testbenches at the end of each frame's integration
// (a backdoor: real silicon only gives codes).
struct AnalogFrame {
    std::int64_t frame;
    const cv::Mat_<double>& vpx_v;
    const kernels::ArrayPlanes& planes;  // pixel grid: q_s / tint_s (s), va_v when kept
    double buffer_delay_s;
    const PlaneActivity& activity;        // what the frame did (energy model)
    const cv::Mat_<double>& vpx_bound_v;  // photodiode_array::vpx_bound(): empty with ideal open switches
};

class sensor_chip : public sc_core::sc_module {
public:
    sc_core::sc_in<bool> rst;
    sc_core::sc_in<bool> gl_en;
    sc_core::sc_in<bool> read;
    sc_core::sc_in<std::uint64_t> t_max_ps;  // from the sequencer: the frame's T_max
    sc_core::sc_in<bool> linear_mode;        // buffers forced on (characterization)

    photodiode_array array;
    switch_network switches;
    threshold_buffers buffers;
    column_adc adc;

    // Properties.
    bool keep_va_plane = false;      // store Va (dumps, rc)
    double vcd_sample_period_s = 0;  // display-rate probe samples; 0 = breakpoints only
    // Shown before the first RST: the nodes are unpowered (0 V), which also
    // gives a viewer's whole-dump scale of every Va/Vpx trace 0 .. Vrst.
    double v_power_up_v = 0.0;
    // Display samples of each probe's Va inside a finite-RC transient (the
    // solver's exact solution at evenly spaced times); 0 = drawn flat.
    int rc_transient_samples = 0;

    SC_HAS_PROCESS(sensor_chip);
    sensor_chip(sc_core::sc_module_name nm, const config::CoreConfig& cfg, const stimuli::StimulusSource& source);

    void add_probe(const std::string& name, int x, int y);
    void trace(sc_core::sc_trace_file* tf) const override;

    // When the open stretch starting at `now` (a GL_EN falling edge, or the
    // frame start) will end: the next GL_EN rising edge of the frame's fixed
    // schedule, or the readout (sc_max_time(): not known).  Set by the system
    // from the sequencer; with it and finite switches.r_off the probes follow
    // the off-leakage solver's own trajectory between pulses
    // (docs/models/switch_off_leakage.md, section 4).
    std::function<sc_core::sc_time(const sc_core::sc_time& now)> open_stretch_end;

    std::function<void(const AnalogFrame&)> on_analog_frame;
    // Noise and mismatch of each frame (models/noise); unset = the ideal closed form.
    std::function<kernels::FrameEffects(std::int64_t frame)> effects_for_frame;

    struct ProbeView {
        std::string name;
        int x, y;
        double va_v, vpx_v;
        bool buffer_on;
        std::int64_t breakpoints;
    };
    std::vector<ProbeView> probes() const;
    // Buffer output of probe i (add_probe order), for observers of its transitions.
    const sc_core::sc_signal<bool, sc_core::SC_UNCHECKED_WRITERS>& probe_buffer(std::size_t i) const
    {
        return *probes_.at(i).buf_sig;
    }
    std::int64_t frames_integrated() const { return frames_done_; }
    // Mean of Va: exact at every GL_EN edge and while GL_EN is high (ideal
    // switches); held between pulses (computing it there would cost a pass).
    const sc_core::sc_signal<double, sc_core::SC_UNCHECKED_WRITERS>& mean_va() const { return mean_va_; }

private:
    struct ProbeState {
        std::string name;
        std::size_t index = 0;  // add_probe order (its watched node)
        int x, y;               // pixel (large photodiode)
        int nx = 0, ny = 0;     // its Va node (pixel architecture)
        double a, b;            // slews at gain 1 (V/s): its node's Va, its own Vpx
        kernels::Thresholds th;
        // State at the end of the last closed segment (mirrors the plane pass).
        bool on;
        double v, q;
        std::int64_t breakpoints = 0;
        double va_held = 0, vpx_held = 0;                   // last exact values, for display samples between frames
        sc_core::sc_time jump_at = sc_core::sc_max_time();  // tick holding a jump's left limit
        analog_trace* va_sig;
        analog_trace* vpx_sig;
        sc_core::sc_signal<bool, sc_core::SC_UNCHECKED_WRITERS>* buf_sig;
    };
    void control();
    void gain_breakpoint();
    void probe_breakpoint();
    void rc_settle();
    void resync_probes();
    void sampler();
    double now_s() const;
    void begin_frame();
    void mirror_segment(const kernels::Segment& s);
    struct Sample {
        double va, vpx;
    };
    std::vector<Sample> samples_now() const;  // exact Va, Vpx of every probe at this tick
    void refresh_probes(bool schedule, const std::vector<Sample>* left = nullptr);
    void post_jump();
    void rc_sample();
    double transient_va(const ProbeState& p, double t) const;
    void live(const ProbeState& p, double t, double& va, double& vpx, bool& on, double& v0, double& slew, double& t0,
              double* knot = nullptr) const;
    // The probe's node at t on the track of the stretch advanced ahead (its
    // state, the ramp in progress and when that ramp ends).
    struct TrackPoint {
        kernels::NodeState n;
        bool on_start;  // buffer at the start of the ramp in progress
        double v0, slew, t0, t_end;
    };
    TrackPoint track_at(std::size_t probe, double t) const;
    void announce_open();

    const config::CoreConfig& cfg_;
    const kernels::DerivedParams derived_;  // built once from cfg_ (config::derive)
    const stimuli::StimulusSource& source_;
    std::deque<ProbeState> probes_;
    std::deque<analog_trace> probe_sigs_;
    sc_core::sc_signal<double, sc_core::SC_UNCHECKED_WRITERS> mean_va_;
    sc_core::sc_signal<double> v_mid_ref_;  // constant Vmid, a reference row for the viewer
    sc_core::sc_event gain_ev_, probe_ev_, settle_ev_, post_jump_ev_, rc_sample_ev_;
    std::vector<double> rc_sample_times_;  // s from integration start, of the transient in progress
    std::size_t next_rc_sample_ = 0;
    mutable sc_core::sc_time rc_cache_tick_ = sc_core::sc_max_time();
    mutable cv::Mat_<double> rc_cache_va_;
    std::vector<double> gain_times_;
    std::size_t next_gain_ = 0;
    sc_core::sc_time t_int0_;
    bool in_frame_ = false;
    bool linear_ = false;
    double t_max_s_ = 0;
    std::int64_t frame_ = -1, frames_done_ = 0;
};

}  // namespace sehdr::sc
