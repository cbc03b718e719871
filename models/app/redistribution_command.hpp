// `sehdr redistribution --width W --height H --r-on R --c-a C --out DIR`: the
// redistribution-timing step test (rc/redistribution_testbench.hpp) as a
// command: checks the flags, runs the test, writes the contract files.
//
// Contract outputs (outside checks read them; names are exact):
//   DIR/redistribution.csv   header `pulse_width_s,residual_rel`, one row per
//                            pulse width, log-spaced 10 per decade from 1e-6 s
//                            to 1 s (61 rows), residual_rel = (max − min) of
//                            Va after the pulse / initial spread;
//   DIR/redistribution.json  tau_slow_s, pulse_width_s_for_residual
//                            {"1e-2","1e-3","1e-6"} (shortest width reaching
//                            it, bisected on the exact solution), the inputs,
//                            and extras (LSB criteria, asymptotic estimates).
#pragma once

#include "rc/redistribution_testbench.hpp"

#include <string>

namespace sehdr::app {

struct RedistributionArgs {
    int width = 320, height = 240;
    double r_on_ohm = 10e3, c_a_f = 20e-15;
    std::string out_dir;

    rc::StepTest step() const { return {width, height, r_on_ohm, c_a_f}; }
};

// config::ConfigError naming the flag and the key it stands for.
void check_redistribution_args(const RedistributionArgs& args);

// The two contract files' text.
std::string redistribution_csv(const rc::RedistributionResult& r);
std::string redistribution_json(const RedistributionArgs& args, const rc::RedistributionResult& r);

// check + compute + write.  Returns 0.  Throws config::ConfigError for bad
// arguments and for an unwritable DIR (both before computing).  DIR is all or
// nothing, as for `sehdr run` (app/output_dir.hpp): written into
// `.DIR.partial-PID` beside it and swapped in whole when complete.
int run_redistribution(const RedistributionArgs& args);

}  // namespace sehdr::app
