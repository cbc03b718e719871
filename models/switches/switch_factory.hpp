// The one factory of switch models, keyed by the same name table as the
// parameter registry (switches.model).
#pragma once

#include "rc/rc_config.hpp"
#include "switches/switch_model.hpp"

#include <memory>

namespace sehdr::switches {

// The node grid the switches join (the pixel architecture's, docs/models/pixel_architectures.md).
struct NodeGrid {
    int width = 0, height = 0;
    double c_a_f = 20e-15;       // uniform node capacitance (F)
    cv::Mat_<double> c_a_plane;  // per-node C_a (F) under mismatch, else empty
    double va_floor_v = 0.0;     // VL_a
};

// `mismatch`: mismatch.enabled (R_on and C_a mismatch need the iterative solver).
// A finite switches.r_off (at `die_temperature_k`, noise.temperature) wraps the
// model in LeakySwitches: off-leakage between pulses on the same node grid
// (per-node C_a under mismatch, uniform R_off).
std::unique_ptr<SwitchModel> make_switch_model(Kind kind, const NodeGrid& grid, const rc::RcConfig& rc, bool mismatch,
                                               double die_temperature_k = 300.0);

}  // namespace sehdr::switches
