// Where the points of a sweep run.  Every engine runs each unfinished point as
// `sehdr sweep --run-point DIR/points/<id>` semantics (run_point), so that the
// results, and sweep.csv, are the same whichever engine ran them.
#pragma once

#include <atomic>
#include <filesystem>
#include <string>
#include <vector>

namespace sehdr::app {

struct EngineOptions {
    int jobs = 0;                                // concurrent points; 0 = all cores (local), parallel's default
    bool quiet = false;                          // no progress line
    std::vector<std::string> sshlogins;          // parallel: passed through as --sshlogin
    std::string partition, account, time_limit;  // slurm: passed through when given
    std::vector<std::string> sbatch_args;        // slurm: further sbatch options, as given
    bool wait = false;                           // slurm: sbatch --wait, then gather
    bool fresh_processes = false;  // local: exec every point afresh instead of forking a pre-started sehdr
};

// Set by the first SIGINT, SIGTERM or SIGHUP while a sweep runs
// (install_stop_handlers): the sweep stops its points and keeps the finished
// ones.  A second signal ends it at once (app/interrupts.hpp).
std::atomic<bool>& stop_requested();
void install_stop_handlers();
// 128 + the signal that stopped the sweep (130 if none was recorded).
int stopped_exit_code();

// Kernel threads per point when `jobs` points run at once on this machine.
int threads_per_point(int jobs);

// Each returns normally when every point it was given has finished, or (local)
// when a stop was requested; throws std::runtime_error when the engine cannot run.
void run_local(const std::filesystem::path& dir, const std::vector<std::string>& ids, const EngineOptions& o);
void run_parallel(const std::filesystem::path& dir, const std::vector<std::string>& ids, const EngineOptions& o);
// Returns true when the points have finished (sbatch --wait), false when submitted only.
bool run_slurm(const std::filesystem::path& dir, const std::vector<std::string>& ids, const EngineOptions& o);

}  // namespace sehdr::app
