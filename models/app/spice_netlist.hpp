// ngspice netlist of a window of the array (docs/models/spice.md).
//
// Everything here is plain data: the per-pixel values are the model array's
// own (photocurrents, C_a, thresholds after every offset), the control lines
// are the edges the sequencer produced, so nothing is retyped.  Each pixel
// and each GL_EN switch is an instance of a subcircuit from a cell library;
// write_cell_library() writes the behavioural cells and the netlist includes
// whichever library the user names, so a transistor-level pixel or switch
// with the same ports can replace them.
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace sehdr::app {

// One control line as its value changes: (time in ps, new value).
struct ControlEdges {
    bool initial = false;
    std::vector<std::pair<std::uint64_t, bool>> edges;
};

// Numerical choices of the behavioural cells and of the transient analysis.
struct SpiceNumerics {
    double edge_s = 1e-9;        // rise/fall time of the PWL control edges, centred on each edge
    double clamp_v = 1e-4;       // photocurrents fall linearly to 0 over the last clamp_v above a rail
    double comparator_v = 5e-5;  // tanh smoothing of the buffer's comparator (V)
    double min_lag_s = 1e-10;    // buffer output lag when buffers.delay = 0 (s)
    double g_reset_s = 1e-3;     // reset device conductance while RST is high (S)
    double reltol = 1e-5, abstol_a = 1e-17, vntol_v = 1e-8, chgtol_c = 1e-21;
    double max_step_s = 0;       // 0: chosen by the caller
    int pulse_breakpoints = 50;  // breakpoints per GL_EN pulse (pulse/N apart): see breakpoint_source
    double out_step_s = 0;       // output grid (interpolated raw file)
};

struct SpiceWindow {
    int width = 0, height = 0;
    int x0 = 0, y0 = 0;  // position in the configured array (for titles and messages)
    // Per pixel, rows = height (gain 1, the frame's own values).
    cv::Mat_<double> i_px_a, i_a_a, c_a_f, vth_v;
    double c_px_f = 0;
    double v_reset_v = 0, va_floor_v = 0, vpx_floor_v = 0;
    double hysteresis_v = 0, delay_s = 0;
    // GL_EN switches: resistance of the switch to the right (rows h, cols w-1)
    // and below (rows h-1, cols w) of each node, in Ohm.
    cv::Mat_<double> r_right_ohm, r_down_ohm;
    std::optional<double> r_off_ohm;  // open switch; empty = no conduction
    ControlEdges rst, gl_en;
    double t_stop_s = 0;               // end of the last simulated integration
    std::vector<double> frame_ends_s;  // end of each simulated integration
};

// Node names, shared by the writer, the reader and the comparison.
std::string va_node(int x, int y);
std::string vpx_node(int x, int y);
std::string en_node(int x, int y);
std::string ton_node(int x, int y);

// PWL text of a control line ("PWL(t v t v ...)"), each edge a ramp of
// edge_s centred on its time, 0 V low and 1 V high.
std::string pwl_source(const ControlEdges& line, double edge_s, double t_stop_s);

// A 0 V PWL source whose corners are breakpoints on a grid of `per_pulse`
// intervals inside every high interval of `line` (GL_EN).  ngspice cuts its
// step at each breakpoint, so the redistribution transients inside a pulse
// (time constants R_on*C_a/8 .. R_on*C_a/lambda_min) are integrated with
// steps that resolve them, while the long stretches between pulses keep
// the maximum step.  "PWL(0 0)" when the line never goes high.
std::string breakpoint_source(const ControlEdges& line, int per_pulse, double edge_s, double t_stop_s);

// The behavioural cells: .subckt sehdr_pixel and .subckt sehdr_switch.
std::string cell_library(const SpiceNumerics& n);

// The top netlist.  `include_path` is the cell library it includes; the raw
// file `raw_name` (relative to ngspice's working directory) receives every
// saved vector.
std::string array_netlist(const SpiceWindow& w, const SpiceNumerics& n, const std::string& include_path,
                          const std::string& raw_name);

}  // namespace sehdr::app
