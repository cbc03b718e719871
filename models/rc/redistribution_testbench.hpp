// Redistribution-timing testbench: the step test of the finite-resistance
// GL_EN network (plain C++).  A W x H array of Va nodes, 1 V on the top-left
// quadrant and 0 V elsewhere, no photocurrent: the residual spread after a
// pulse of width t, over 1e-6 .. 1 s, and the shortest widths reaching given
// residuals.  `sehdr redistribution` (app/redistribution_command.hpp) runs it
// and writes the contract files.
#pragma once

#include <map>
#include <string>
#include <vector>

namespace sehdr::rc {

struct StepTest {
    int width = 320, height = 240;           // Va nodes (array.width, array.height), each >= 2
    double r_on_ohm = 10e3, c_a_f = 20e-15;  // switches.r_on (Ohm), pixel.c_a (F), both > 0
};

struct RedistributionResult {
    double rc_s = 0.0, tau_slow_s = 0.0;
    std::vector<double> pulse_width_s, residual_rel;   // the sweep
    std::map<std::string, double> width_for_residual;  // "1e-2", "1e-3", "1e-6"
    std::map<int, double> width_for_lsb;               // bits -> width for 1/(2^bits − 1)
    bool residual_monotone = true;                     // checked on the sweep
};

// The contract's residual targets and their keys in width_for_residual.
const std::vector<std::pair<double, std::string>>& residual_targets();

// Computes everything, writing nothing.  The caller validates the ranges
// (the CLI names its flags); a test outside them throws std::invalid_argument.
RedistributionResult compute_redistribution(const StepTest& test);

}  // namespace sehdr::rc
