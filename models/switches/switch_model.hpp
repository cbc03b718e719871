// SwitchModel: the behaviour of the GL_EN switches joining neighbouring Va
// nodes, as a strategy owned by sc::switch_network (docs/models/switch_models.md).
//
// The photodiode array asks the model only what its planes need:
//  - closed switches: either the ideal limit (every node at the weighted mean
//    at once, `finite() == false`, handled by the array's exact common segment)
//    or the exact solution of the node grid's RC network over a stretch of
//    time (`apply_closed`) and the time after which its transient is below
//    1e-12 V (`settle_time_s`);
//  - open switches: a model may act on the nodes between pulses too (finite
//    R_off, off-leakage: switches/leaky_switches.hpp); `acts_when_open()` says
//    whether it does and `advance_open` then replaces the array's per-node
//    ramps over a run of between-pulse segments: it advances Va, the buffers
//    and the on-time planes itself (OpenStretch).  The models here do not.
// Planes are on the node grid of the pixel architecture (one Va per node).
// Plain C++: no SystemC.
#pragma once

#include "kernels/interval_update.hpp"
#include "switches/switch_kind.hpp"

#include <opencv2/core.hpp>

#include <algorithm>
#include <limits>
#include <memory>
#include <vector>

namespace sehdr::switches {

// One sub-step of a watched node between pulses: the clipped ramp the node
// grid's planes followed, Va(τ) = max(v0 − σ·τ, VL_a) for σ > 0, v0 − σ·τ
// otherwise, τ in [0, h], the buffer decided on it as the planes' are
// (open_ramp_step).  Times in s from the start of integration.
struct OpenRamp {
    double t0_s = 0, h_s = 0, gain = 1;
    double window_s = 0;        // on-time counts within [0, window_s) of the sub-step (s)
    double v0_v = 0;            // Va at t0 (V)
    double sigma_v_per_s = 0;   // σ (V/s)
    double v1_v = 0, q1_s = 0;  // Va (V) and q (s) at the end, the planes' values
    bool on1 = true;            // buffer at the end
};

// A watched node over one advance_open: its state at the start and its ramps, in order.
struct OpenTrack {
    double v0_v = 0, q0_s = 0;
    bool on0 = true;
    std::vector<OpenRamp> ramps;
};

// The buffer and Va after τ (0 ≤ τ ≤ h) on a ramp from buffer state `on`:
// falling, kernels::step_segment; rising, off -> on once Va rises strictly
// above rise_v (the off-leakage solver's decisions, rc/off_leakage.cpp).
inline kernels::SegmentStep open_ramp_step(bool on, const OpenRamp& r, double tau_s, const kernels::Thresholds& th,
                                           double floor_v)
{
    const double win = std::min(r.window_s, tau_s);
    if (r.sigma_v_per_s >= 0.0) return kernels::step_segment(on, r.v0_v, r.sigma_v_per_s, tau_s, win, th, floor_v);
    kernels::SegmentStep s{0.0, on, r.v0_v - r.sigma_v_per_s * tau_s};
    const double w = std::max(win, 0.0);
    if (on) {
        s.on_time_s = std::min(tau_s, w);
    } else {
        const double tr = r.v0_v > th.rise_v ? 0.0 : (th.rise_v - r.v0_v) / (-r.sigma_v_per_s);
        if (tr < tau_s) {
            s.on_after = true;
            s.on_time_s = std::max(std::min(tau_s, w) - tr, 0.0);
        }
    }
    return s;
}

// Time from the ramp's start at which the buffer, in state `on` there, next
// changes on it (s; +inf when it does not within the ramp's law).
inline double open_ramp_switch_s(bool on, const OpenRamp& r, const kernels::Thresholds& th, double floor_v)
{
    if (on) return kernels::fall_crossing_s(r.v0_v, r.sigma_v_per_s, th.fall_v, floor_v);
    if (!(r.sigma_v_per_s < 0.0)) return std::numeric_limits<double>::infinity();
    return r.v0_v > th.rise_v ? 0.0 : (th.rise_v - r.v0_v) / (-r.sigma_v_per_s);
}

// A run of consecutive between-pulse (`separate`) segments, each with its own
// gain, and what advancing the nodes over it needs.  Planes are the array's
// node-grid planes: va_v (required, start state in, end state out), on, q_s,
// tint_s (optional); vth_v (optional per-node threshold).
struct OpenStretch {
    kernels::ArrayPlanes& planes;
    const cv::Mat_<double>& slew_v_per_s;           // a_i at gain 1 (V/s), node grid
    const std::vector<kernels::Segment>& segments;  // kind separate, consecutive in time
    double window_end_s = 0;                        // on-time counts only before this time
    double vth_uniform_v = 0;                       // threshold where planes.vth_v is empty (V)
    double hysteresis_v = 0;
    double va_floor_v = 0;  // VL_a
    bool force_on = false;  // linear test mode
    // Optional watched nodes ((x, y), e.g. probes): when set, tracks receives
    // one OpenTrack per node, the exact trajectory the planes followed.
    const std::vector<cv::Point>* watch = nullptr;
    std::vector<OpenTrack>* tracks = nullptr;
    // Since the previous stretch every Va was one common node (GL_EN high with
    // ideal switches, or a reset): the nodes' errors were mixed into their
    // C-weighted mean.  Otherwise (an RC pulse) they may have been mixed in any way.
    bool after_common = false;
};

// What advance_open carries between calls (bounds, statistics), saved and
// restored around a speculative advance (photodiode_array).
struct OpenCarry {
    virtual ~OpenCarry() = default;
};

// What an open-switch model reports of the frame in progress (zeros before
// the first stretch; reset by begin_open_frame).
struct OpenStats {
    double r_off_ohm = std::numeric_limits<double>::infinity();  // at the die temperature (Ω)
    int substeps = 0;                                            // solver sub-steps this frame
    double va_bound_v = 0;                                       // largest per-node bound of the Va error (V)
    double max_q_error_s = 0;     // largest per-node bound of the gain-weighted on-time error (s)
    double clipped_charge_c = 0;  // charge lost at VL_a between pulses (C)
    cv::Mat_<double> q_error_s;   // per-node on-time error bound; |ΔVpx| ≤ I_px·q_error/C_px
};

class SwitchModel {
public:
    virtual ~SwitchModel() = default;
    virtual Kind kind() const = 0;
    // False for ideal switches (instant weighted mean); true when closing them
    // starts an RC transient that apply_closed / settle_time_s describe.
    virtual bool finite() const = 0;
    // Replaces va (V) by its exact value after duration_s with closed switches,
    // the nodes slewing at gain * slew (V/s) meanwhile.
    virtual void apply_closed(cv::Mat_<double>& va, const cv::Mat_<double>& slew, double gain,
                              double duration_s) const = 0;
    // Duration after which every transient from va is below 1e-12 V (s).
    virtual double settle_time_s(const cv::Mat_<double>& va, const cv::Mat_<double>& slew, double gain) const = 0;
    // Open switches: whether the model changes the nodes between pulses, and
    // how (advances every plane of `run` over its segments).
    virtual bool acts_when_open() const { return false; }
    virtual void advance_open(const OpenStretch& /*run*/) const {}
    // A new frame starts (error bounds and statistics restart).
    virtual void begin_open_frame() const {}
    // Figures of the open-switch behaviour in the frame in progress; null when
    // the model does not act when open.
    virtual const OpenStats* open_stats() const { return nullptr; }
    // Save / restore what advance_open carries between calls (null: nothing).
    virtual std::unique_ptr<OpenCarry> save_open() const { return nullptr; }
    virtual void restore_open(const OpenCarry& /*carry*/) const {}
};

// Ideal switches.
class IdealSwitches final : public SwitchModel {
public:
    Kind kind() const override { return Kind::ideal; }
    bool finite() const override { return false; }
    void apply_closed(cv::Mat_<double>&, const cv::Mat_<double>&, double, double) const override {}
    double settle_time_s(const cv::Mat_<double>&, const cv::Mat_<double>&, double) const override { return 0; }
};

}  // namespace sehdr::switches
