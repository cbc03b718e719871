// `sehdr compare`: one scene through several HDR techniques on the same
// photocurrent and noise models (docs/models/compare.md).
//
// Every sensor capture is a child `sehdr run` of this executable (argv, no
// shell): SystemC elaborates once per process, and a child run is the same
// simulation a user gets from `sehdr run`, with the same outputs to inspect.
// The scene is frozen at frame 0 of the configured stimulus (written once as
// a photocurrent EXR that every child reads), so every technique sees the
// same light; merges, tone maps and scores are plain C++ with OpenCV.
#pragma once

#include <string>
#include <vector>

namespace sehdr::app {

struct CompareArgs {
    std::string config_file;
    std::vector<std::string> sets;
    std::string out_dir;
    std::vector<double> exposure_ratios{0.25, 1.0, 4.0};  // multi_exposure: × the metered exposure
    double display_gamma = 1.0;     // applied to raw sensor codes (single-exposure frames, Mertens inputs); 1 = raw
    double dual_ratio = 16;         // dual_exposure: large / small photodiode sensitivity
    int grid = 9;                   // fixed_best: T_adj grid points over [0, T_max]
    int motion_frame = 0;           // moving scenes: first frame of the multi-exposure burst
    int loop_frames = 30;           // closed-loop policies: frames before the result is taken
    std::string stack_dir;          // optional exposure stack (exposures.txt + images): real captures
    std::vector<std::string> only;  // techniques to run (empty = all)
    bool quiet = false;
};

int run_compare(const CompareArgs& args);

}  // namespace sehdr::app
