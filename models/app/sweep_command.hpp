// `sehdr sweep`: design-space sweeps, one `sehdr run` process per point.
//
//   sehdr sweep --spec SPEC.yaml --out DIR [--engine local|parallel|slurm] [--jobs N] [--dry-run]
//   sehdr sweep --gather DIR
//   sehdr sweep --run-point DIR/points/<id>      (what every engine runs per point)
#pragma once

#include "app/sweep_engines.hpp"

#include <string>

namespace sehdr::app {

struct SweepArgs {
    std::string spec_file;
    std::string out_dir;
    std::string engine = "local";  // --engine as given: a name of SweepEngine (app/sweep_variants.hpp)
    std::string gather_dir;
    std::string run_point_dir;
    int threads = 0;  // --run-point: run.threads of the point
    bool dry_run = false;
    bool retry_failed = false;  // rerun failed points too (finished ok points never rerun)
    bool no_plots = false;
    EngineOptions engine_opts;
};

// Returns the exit code: 0 every point ok, 3 some failed, 2 bad spec or
// directory, 1 the engine could not run, 130 interrupted.
int run_sweep_command(const SweepArgs& args);

}  // namespace sehdr::app
