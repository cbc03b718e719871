// One sweep point on disk: DIR/points/<id>/ holds everything needed to run it
// again by itself (point.json with its overrides and working directory, a copy
// of the base configuration), the run's outputs in out/, its stderr, and
// status.json once it has finished (ok or failed).  Every engine runs a point
// the same way (`sehdr sweep --run-point DIR/points/<id>`), so every engine
// gives the same results.
#pragma once

#include "app/sweep_spec.hpp"

#include <atomic>
#include <filesystem>
#include <optional>
#include <string>

namespace sehdr::app {

class ForkLauncher;

struct PointStatus {
    bool ok = false;
    std::string error;  // one line, empty when ok
    double wall_s = 0;  // the point's `sehdr run` process, start to exit
};

// Writes DIR/points/<id>/point.json (and base.yaml) for `spec`'s point.
void write_point_dir(const std::filesystem::path& point_dir, const SweepSpec& spec, const SweepPoint& pt,
                     const std::filesystem::path& cwd);

// Runs the point's `sehdr run` and writes status.json.  Returns false, writing
// nothing, when `cancel` stopped it (the point stays unfinished, a rerun redoes it).
// `threads` > 0 sets run.threads (results do not depend on it) unless the spec sets it.
// `launcher`: start the run by forking a pre-started `sehdr` (app/fork_server.hpp)
// instead of a fresh exec; the same process, arguments and results.
bool run_point(const std::filesystem::path& point_dir, const std::atomic<bool>* cancel = nullptr, int threads = 0,
               ForkLauncher* launcher = nullptr);

// status.json of a finished point; nullopt while unfinished.
std::optional<PointStatus> read_point_status(const std::filesystem::path& point_dir);

// Writes `text` to `path` through a temporary file and a rename (readers never see half a file).
void write_file_atomic(const std::filesystem::path& path, const std::string& text);

}  // namespace sehdr::app
