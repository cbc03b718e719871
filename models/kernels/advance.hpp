// advance(state, segment): one node over one segment, the single definition
// of the segment physics.  The plane pass (interval_update.cpp) applies it to
// every node of the array, the SystemC probes (sc/sensor_chip.cpp) to the node
// of each probed pixel, so a probe's waveform and the plane it sits in cannot
// disagree: they run the same inline function on the same numbers.
//
// The pass's vectorised fast path (ideal buffers, uniform parameters, common
// prefix then separate stretches) is a specialisation of this function for
// that case, with the same arithmetic per node (test "fast path and generic
// loop agree on the same passes").
#pragma once

#include "kernels/pixel_model.hpp"

#include <algorithm>
#include <cstdint>

namespace sehdr::kernels {

// One stretch of time with constant control state and gain.
struct Segment {
    enum class Kind : std::uint8_t {
        separate,   // GL_EN low: each Va follows its own slew gain*a_i
        common,     // GL_EN high, ideal switches: every Va is one node at v0_common, slew_common
        transient,  // finite-RC pulse, while its modes decay: Va goes from its value at t0 to
                    // the switch model's result at t1 (PassSpec::va_end); the buffer follows
                    // the straight line between the two (step_transient)
        settled,    // finite-RC pulse once every mode is below 1e-12 V: each Va keeps its own
                    // offset (the quasi-static pattern) and slews at slew_common
    };
    Kind kind = Kind::separate;
    double t0_s = 0, t1_s = 0;       // times from the start of integration
    double gain = 1.0;               // photocurrent multiplier (in-frame illumination)
    double v0_common_v = 0;          // common: node voltage at t0
    double slew_common_v_per_s = 0;  // common, settled: gain * sum(C_a,i a_i) / sum(C_a,i)
    bool jump = false;               // common: Va jumps to v0_common at t0 (a rising edge)
};

// One pixel over a finite-RC transient of length dt_s: the buffer input is taken
// as the straight line from v0 to v1 (the Va at the two ends, exact from the
// switch model); the hysteresis generalisation of the single-threshold case.
// The true on-time lies in [0, window] too, so the error is at most the window.
inline SegmentStep step_transient(bool on, double v0, double v1, double dt_s, double window_s, const Thresholds& th)
{
    const double win = std::max(window_s, 0.0);
    SegmentStep r{0.0, on, v1};
    if (on) {
        if (!(v1 < th.fall_v)) {
            r.on_time_s = win;
        } else {
            const double f = v0 > v1 ? std::clamp((v0 - th.fall_v) / (v0 - v1), 0.0, 1.0) : 0.0;
            r.on_time_s = std::min(f * dt_s, win);
            r.on_after = false;
        }
    } else if (v1 > th.rise_v) {
        const double f = v1 > v0 ? std::clamp((th.rise_v - v0) / (v1 - v0), 0.0, 1.0) : 0.0;
        r.on_time_s = std::max(win - f * dt_s, 0.0);
        r.on_after = true;
    }
    return r;
}

// State of one Va node (and its buffer) between segments.
struct NodeState {
    double v;         // Va (V)
    bool on;          // buffer output (comparator, before delay)
    double q = 0;     // gain-weighted on-time (s): Vpx drop = I_px * q / C_px
    double tint = 0;  // real on-time (s)
};

// What is fixed for one pass or one probe.
struct AdvanceContext {
    double window_end_s;  // on-time counts only before this time (T_max - delay)
    double floor_v;       // VL_a
    bool force_on;        // linear test mode: every buffer enables integration
};

// Slew of a node in a ramp segment (V/s); `a` is its own slew at gain 1.
inline double segment_slew(const Segment& s, double a)
{
    return s.kind == Segment::Kind::separate ? s.gain * a : s.slew_common_v_per_s;
}

struct Advanced {
    double on_time_s;  // on-time in the counting window (s), force_on included
    bool on_start;     // buffer state at the segment start, after any jump
};

// Advances `n` over `s`.  `a`: the node's own slew at gain 1 (V/s); `th`: its
// buffer thresholds; `v1_transient`: the node's Va at the end of a transient
// segment (the switch model's exact value; unused, may be null, otherwise).
inline Advanced advance(NodeState& n, const Segment& s, double a, const Thresholds& th, const AdvanceContext& c,
                        const double* v1_transient)
{
    const double dt = s.t1_s - s.t0_s;
    const double win = std::clamp(c.window_end_s - s.t0_s, 0.0, dt);
    if (s.kind == Segment::Kind::transient) {
        const double v1 = v1_transient ? *v1_transient : n.v;
        const bool on0 = n.on;
        const SegmentStep st = step_transient(n.on, n.v, v1, dt, win, th);
        const double ton = c.force_on ? win : st.on_time_s;
        n.q += s.gain * ton;
        n.tint += ton;
        n.on = st.on_after;
        n.v = v1;
        return {ton, on0};
    }
    if (s.kind == Segment::Kind::common && s.jump) {
        n.v = s.v0_common_v;
        n.on = decide_after_jump(n.on, n.v, th);
    }
    const bool on0 = n.on;
    const SegmentStep st = step_segment(n.on, n.v, segment_slew(s, a), dt, win, th, c.floor_v);
    const double ton = c.force_on ? win : st.on_time_s;
    n.q += s.gain * ton;
    n.tint += ton;
    n.on = st.on_after;
    n.v = st.v_after;
    return {ton, on0};
}

}  // namespace sehdr::kernels
