// `sehdr run`: one simulation of the closed loop, with every output.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace sehdr::config {
class Registry;
}

namespace sehdr::app {

struct RunArgs {
    std::string config_file;        // empty = the embedded default scenario
    std::vector<std::string> sets;  // KEY=VALUE overrides, in order
    std::string out_dir = "out";
    int frames = 0;   // 0 = run.frames
    std::string vcd;  // empty = output.vcd
    bool quiet = false;
    bool check = false;       // validate config and scene, simulate nothing
    std::string start_cache;  // directory of the start-up cache (app/startup_cache.hpp); empty = none
};

// Makes this process use the start-up cache in `dir` (builtin scenes, default probes).
void use_startup_cache(const std::filesystem::path& dir);

// The embedded default scenario (YAML), applied when no --config is given.  Its
// extras (scenario.*) follow the array size: apply_scenario_extras.
std::string default_scenario_yaml();

// Loads the configuration file, or the embedded default scenario when
// `config_file` is empty, into `reg` (the --set overrides come after).
void load_config_source(config::Registry& reg, const std::string& config_file);

// Runs the simulation; returns the process exit code.  Bad input is reported
// on stderr as one message naming the key, value or file (exit code 2).
int run_simulation(const RunArgs& args);

// `sehdr params`: the reference table of every configuration key.
std::string params_markdown();

}  // namespace sehdr::app
