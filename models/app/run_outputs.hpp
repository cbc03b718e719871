// Everything `sehdr run` writes (docs/design.md §7): frames.csv, frame PNGs,
// analog EXR dumps, the VCD, summary.json, and the plots with their index.
#pragma once

#include <opencv2/core.hpp>

#include <string>
#include <utility>
#include <vector>

#include "app/full_config.hpp"
#include "app/output_dir.hpp"
#include "config/param_registry.hpp"
#include "energy/energy_model.hpp"
#include "sc/host_tuner.hpp"
#include "sc/sensor_chip.hpp"
#include "stimuli/stimulus.hpp"

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>

namespace sehdr::app {

class sehdr_system;

class RunOutputs {
public:
    RunOutputs(OutputDir& dir, const FullConfig& cfg, const config::Registry& reg);

    // Where SystemC writes the raw VCD (inside the staging directory; its name
    // ends in .vcd as the VCD writer requires), and where the finished file is
    // staged for `output.vcd` (inside --out, or beside a path outside it).
    std::filesystem::path vcd_raw_path() const;
    void stage_vcd(const std::string& final_path);
    void analog_frame(const sc::AnalogFrame& a);                // at the end of each integration
    void frame(const sc::TunedFrame& t, const cv::Mat& codes);  // after each tuner decision
    // Closes the CSV, normalises the VCD header, writes summary.json, renders plots.
    void finish(const sehdr_system& top, const stimuli::StimulusSource& source, double sim_s, double wall_s,
                bool have_vcd);

    // The columns of frames.csv, in order (a contract: docs/design.md §7).
    static const char* csv_header();

    // Wall-clock seconds of the run's phases (configure, scene, elaborate,
    // simulate) and CPU seconds (start-up, simulation), added to summary.json
    // "timing" by finish(): where a short run's time goes.
    std::vector<std::pair<std::string, double>> phase_wall_s;

private:
    OutputDir& dir_;
    const FullConfig& cfg_;
    const config::Registry& reg_;
    std::ofstream csv_;
    std::map<std::int64_t, energy::Breakdown> energy_;  // by frame, from the end of its integration
    std::vector<double> energy_per_frame_j_;
    energy::Breakdown last_breakdown_;
    std::filesystem::path vcd_staged_, fst_staged_;
    // Per-frame records are streamed to frames.csv; only what summary.json
    // needs stays in memory (8 bytes per frame, no histograms).
    std::vector<double> t_adj_s_per_frame_;
    sc::TunedFrame last_;
};

// Copies a VCD from `raw` to `out` in bounded memory, replacing the wall-clock
// `$date` block of its header so that runs compare equal byte for byte.
void copy_vcd_normalised(const std::filesystem::path& raw, const std::filesystem::path& out);

// 8-bit view of ADC codes for PNG files and plots.
cv::Mat codes_to_8bit(const cv::Mat& codes, int bits);

}  // namespace sehdr::app
