// Scalar physics of one pixel over one segment of a frame.
//
// A segment is a stretch of time in which every node voltage is a linear ramp
// clipped at its rail: nothing about it needs a time step.  The same inline
// functions serve the vectorised plane pass (interval_update) and the probed
// pixels of the SystemC model, so a probe's waveform and the plane it sits in
// cannot disagree.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

namespace sehdr::kernels {

// Electrical constants of the array (docs/design.md §1–2).  SI units.
struct ElectricalParams {
    double v_reset_v = 1.5;       // Vrst of both nodes after RST
    double v_mid_v = 0.75;        // nominal buffer threshold (middle of the Va range)
    double va_floor_v = 0.0;      // VL_a: the small photodiode's junction stops discharging
    double vpx_floor_v = 0.0;     // VL_px
    double c_px_f = 20e-15;       // large (image-forming) node capacitance
    double c_a_f = 20e-15;        // small (Va) node capacitance
    double m = 1.0;               // area ratio: I_a = I_px / m
    double hysteresis_v = 0.0;    // buffer hysteresis, full width (falls at Vth-h/2, rises at Vth+h/2)
    double buffer_delay_s = 0.0;  // buffer propagation delay, both transitions
};

// A buffer's two switching points.
struct Thresholds {
    double fall_v;  // on -> off when the input drops strictly below this
    double rise_v;  // off -> on when the input rises strictly above this
};

inline Thresholds make_thresholds(double vth_v, double hysteresis_v)
{
    return {vth_v - 0.5 * hysteresis_v, vth_v + 0.5 * hysteresis_v};
}

// Re-decision after an instantaneous change of the buffer input (reset, or the
// connection of every Va to the mean at a GL_EN rising edge).
inline bool decide_after_jump(bool on, double v, const Thresholds& th)
{
    return on ? !(v < th.fall_v) : (v > th.rise_v);
}

// Time, from the segment start, at which a ramp v(t) = max(v0 - slew*t, floor)
// drops strictly below fall_v; +inf if it never does.  Inside a segment the
// input only falls, so only the on -> off transition can happen there.
inline double fall_crossing_s(double v0, double slew, double fall_v, double floor_v)
{
    if (!(fall_v > floor_v) || !(slew > 0.0)) return std::numeric_limits<double>::infinity();
    return std::max((v0 - fall_v) / slew, 0.0);
}

inline double ramp_v(double v0, double slew, double t, double floor_v) { return std::max(v0 - slew * t, floor_v); }

// Result of one pixel over one segment.
struct SegmentStep {
    double on_time_s;  // time the buffer enabled integration, within the counting window
    bool on_after;     // buffer state at the segment end
    double v_after;    // input voltage at the segment end
};

// `window_s` is how much of the segment counts towards integration (the frame's
// counting window may end inside it, see interval_update.hpp on buffer delay).
inline SegmentStep step_segment(bool on, double v0, double slew, double dt_s, double window_s, const Thresholds& th,
                                double floor_v)
{
    SegmentStep r{0.0, on, ramp_v(v0, slew, dt_s, floor_v)};
    if (on) {
        const double tc = fall_crossing_s(v0, slew, th.fall_v, floor_v);
        r.on_time_s = std::min(tc, std::max(window_s, 0.0));
        r.on_after = !(tc < dt_s);
    }
    return r;
}

}  // namespace sehdr::kernels
