// `sehdr spice`: the same window of the array in ngspice and in the model,
// compared (docs/models/spice.md).
#pragma once

#include <string>
#include <vector>

namespace sehdr::app {

struct SpiceArgs {
    std::string config_file;        // empty = the embedded default scenario
    std::vector<std::string> sets;  // KEY=VALUE overrides, in order
    std::string window;             // "X,Y,W,H" in pixels of the configured array
    std::string out_dir;
    int frames = 1;           // frames simulated by both
    std::string cells;        // cell library to include instead of the behavioural one
    double max_step_s = 0;    // 0 = automatic (docs/models/spice.md)
    double timeout_s = 3600;  // ngspice wall-clock limit
    bool quiet = false;
};

// Returns the process exit code (2 for bad input, 1 for a failed simulation).
int run_spice_command(const SpiceArgs& args);

}  // namespace sehdr::app
