// The analysis half of `sehdr characterize` (plain C++, no SystemC): the
// frame plan of the EMVA 1288 series, and the figures computed from the code
// images the simulation delivers (docs/models/noise_and_characterization.md).
// The runner (app/characterize_command.hpp) simulates the plan and writes
// the files; everything here is a function of the configuration and the images.
#pragma once

#include "app/full_config.hpp"
#include "kernels/adc.hpp"
#include "kernels/adc_params.hpp"

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace sehdr::app {

// The series of one characterization: L dark frames, P pairs of uniform light
// from dark to overdrive x saturation, L frames at 50 % of saturation, all at
// one exposure in linear test mode; with the analytic figures it is derived from.
struct CharacterizationPlan {
    // The configuration to simulate: the user's, with the tuner fixed,
    // T_adj = 0, the FPGA out of reset in linear test mode
    // (sequencer.linear_test_mode), no VCD and no probes.
    FullConfig cfg;
    kernels::AdcParams adc;
    double t_exp_s = 0;            // exposure: T_max + buffer delay (s)
    double K_analytic = 0;         // (q / C_px) / LSB (DN per electron)
    double eta_analytic = 0;       // quantum efficiency x fill factor
    double drop_top_v = 0;         // mean Vpx drop that reaches the top code's lower edge (V)
    double dark_a = 0;             // mean dark current of the large photodiode (A)
    double sat_light_e = 0;        // light electrons at that drop (analytic saturation)
    int dark_frames = 0;           // L
    int points = 0;                // P
    std::vector<double> levels_a;  // photocurrent of every frame, in order (A per pixel)
    std::vector<double> point_a;   // the P light levels (A per pixel)
    double i50_a = 0;              // the 50 % level of the spatial series (A per pixel)

    int frames() const { return int(levels_a.size()); }
    // Mean photons per pixel during the exposure at photocurrent `i_a` (the
    // descriptor's `b` lines): i t_exp / (q eta).
    double photons(double i_a) const;
};

// Throws config::ConfigError for a configuration that cannot be characterized
// (e.g. the dark level already at the top code).
CharacterizationPlan plan_characterization(const FullConfig& cfg);

// The EMVA 1288 linear-model figures (computed the standard's way), the
// project's own quantization-corrected estimates, the analytic values and the
// HDR figures, with the per-point data.
struct Characterization {
    nlohmann::json json;  // everything written to characterization.json
    double K_dn_per_e = 0, K_analytic = 0, K_quantization_corrected = 0;
    double saturation_e = 0, saturation_analytic_e = 0;
    double eta = 0, eta_analytic = 0;
    double dark_noise_e = 0;  // the standard's sigma_d: an upper limit when quantization-limited
    bool dark_noise_quantization_limited = false;
    double dark_noise_quantization_corrected_e = 0, dark_noise_analytic_e = 0;
};

// `codes`: one code image per planned frame, in order (CV_8U or CV_16U).
Characterization analyse_characterization(const CharacterizationPlan& plan, const std::vector<cv::Mat>& codes);

// The figures printed on stdout: the standard's, each with the project's
// estimate beside it; a quantization-limited dark noise is printed as the
// upper limit it is, never as a measured value.
std::string summary_text(const Characterization& c, const std::filesystem::path& out_dir);

}  // namespace sehdr::app
