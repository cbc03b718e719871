// `sehdr sweep` specification: which run configuration every point starts
// from, what it overrides, and the swept keys (grid, zip, random) that expand
// into an ordered list of points.  Everything is checked against the
// parameter registry before a single point runs: an unknown key, a key swept
// twice or a value of the wrong type is a spec error (config::ConfigError,
// exit 2).  A value of the right type that is out of range, or inconsistent
// with the rest of that point's configuration, is left to the point's own
// `sehdr run`, which fails that point alone.
#pragma once

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

namespace sehdr::app {

using Assignments = std::vector<std::pair<std::string, std::string>>;  // key, value text

struct SweepPoint {
    int index = 0;
    std::string id;     // zero-padded index: the folder DIR/points/<id>/
    Assignments swept;  // the point's swept values, in swept-key order
};

struct Objective {
    std::string metric;  // a sweep.csv column, e.g. corr_last
    bool maximize = true;
};

struct SweepSpec {
    std::filesystem::path spec_file;      // absolute
    std::filesystem::path base;           // absolute run configuration, empty = embedded default
    std::string base_text;                // its content (copied into every point)
    Assignments set;                      // spec `set` after the lean-output defaults
    std::vector<std::string> swept_keys;  // grid keys, then zip keys, then random keys
    std::vector<std::string> grid_keys;   // for heat maps
    std::vector<SweepPoint> points;
    std::vector<Objective> objectives;  // Pareto plot (exactly two when given)
    double timeout_s = 0;               // per point; 0 = none
    nlohmann::json echo;                // the spec as parsed (for sweep.json)
    std::string identity;               // hex hash of everything that decides the points' results
};

// Parses and validates SPEC.yaml; paths in it are relative to the spec file.
SweepSpec load_sweep_spec(const std::filesystem::path& spec_file);
SweepSpec parse_sweep_spec(const std::string& yaml_text, const std::filesystem::path& spec_file);

// The lean-output defaults every point starts with (before the spec's `set`).
const Assignments& lean_output_defaults();

}  // namespace sehdr::app
