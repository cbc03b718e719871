// `sehdr characterize`: EMVA 1288 photon-transfer characterization of the
// model in linear test mode, plus the three HDR dynamic-range figures
// (docs/models/noise_and_characterization.md).  The runner: configuration
// (presets, file, --set), the one simulation of the series, the files.  The
// figures themselves come from app/characterize_analysis.hpp (plain C++).
#pragma once

#include "app/characterize_analysis.hpp"
#include "app/full_config.hpp"

#include <opencv2/core.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace sehdr::config {
class Registry;
}

namespace sehdr::app {

struct CharacterizeArgs {
    std::string preset;             // empty = none (registered defaults)
    std::string config_file;        // applied after the preset
    std::vector<std::string> sets;  // KEY=VALUE, applied last
    std::string out_dir;
    bool quiet = false;
};

// Known presets (`--preset NAME`) and their YAML text; unknown names throw
// config::ConfigError naming --preset and the known names.
std::vector<std::string> preset_names();
const char* preset_yaml(const std::string& name);

// Registers every key into `reg` bound to `cfg`, then applies preset, file and sets.
void load_characterize_config(config::Registry& reg, FullConfig& cfg, const CharacterizeArgs& args);

// Simulates the plan's series in ONE simulation (the SystemC kernel
// elaborates once per process) and returns one code image per frame.
std::vector<cv::Mat> simulate_series(const CharacterizationPlan& plan, bool quiet);

// `dir`/emva1288/: the series as images and the descriptor the EMVA 1288
// reference implementation reads.
void write_emva1288_series(const std::filesystem::path& dir, const CharacterizationPlan& plan,
                           const std::vector<cv::Mat>& codes);

// plan + simulate + analyse.  `stage_dir`: where to write the emva1288/
// series (empty = no files).  cfg is taken as is, except: tuner fixed,
// T_adj = 0, linear test mode from reset (plan_characterization).
Characterization characterize(const FullConfig& cfg, const std::filesystem::path& stage_dir, bool quiet);

// The CLI subcommand; returns the exit code (2 = bad input, 1 = failure).
int run_characterize_command(const CharacterizeArgs& args);

}  // namespace sehdr::app
