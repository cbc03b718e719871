#include "app/characterize_command.hpp"

#include "app/exit_codes.hpp"
#include "app/output_dir.hpp"
#include "app/sehdr_system.hpp"
#include "app/subprocess.hpp"
#include "config/param_registry.hpp"
#include "config/sim_config.hpp"
#include "kernels/adc_params.hpp"
#include "sc/fpga_register_bank.hpp"
#include "sc/fpga_register_map.hpp"
#include "sc/fpga_sequencer.hpp"
#include "sc/host_tuner.hpp"
#include "stimuli/stimulus.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <systemc>

#include <chrono>
#include <cmath>
#include <cstddef>
#include <exception>
#include <fstream>
#include <functional>
#include <iostream>
#include <memory>
#include <optional>
#include <stdexcept>
#include <utility>

namespace fs = std::filesystem;

namespace sehdr::app {

const char* prototype_preset_yaml();  // generated from stimuli/presets/prototype.yaml

std::vector<std::string> preset_names() { return {"prototype"}; }

const char* preset_yaml(const std::string& name)
{
    if (name == "prototype") return prototype_preset_yaml();
    std::string known;
    for (const auto& n : preset_names()) known += (known.empty() ? "" : ", ") + n;
    throw config::ConfigError(fmt::format("--preset {}: unknown preset (known: {})", name, known));
}

void load_characterize_config(config::Registry& reg, FullConfig& cfg, const CharacterizeArgs& a)
{
    register_all(reg, cfg);
    if (!a.preset.empty()) reg.load_yaml_text(preset_yaml(a.preset), "preset " + a.preset);
    if (!a.config_file.empty()) reg.load_yaml_file(a.config_file);
    for (const auto& s : a.sets) reg.set_assignment(s);
    validate_all(cfg);
}

namespace {

// Uniform illumination, one level per frame index (past the plan: dark).
class UniformSeries : public stimuli::StimulusSource {
public:
    UniformSeries(int w, int h, std::vector<double> levels) : w_(w), h_(h), levels_(std::move(levels)) {}
    int width() const override { return w_; }
    int height() const override { return h_; }
    stimuli::FrameStimulus frame(int i, double) const override
    {
        const double v = (i >= 0 && std::size_t(i) < levels_.size()) ? levels_[std::size_t(i)] : 0.0;
        return {cv::Mat_<double>(h_, w_, v), {{0.0, 1.0}}};
    }
    std::string describe() const override { return fmt::format("EMVA 1288 uniform series, {} frames", levels_.size()); }

private:
    int w_, h_;
    std::vector<double> levels_;
};

}  // namespace

std::vector<cv::Mat> simulate_series(const CharacterizationPlan& plan, bool quiet)
{
    const FullConfig& cfg = plan.cfg;
    const auto& core = cfg.core;
    const int frames = plan.frames();
    const UniformSeries src(core.array.width, core.array.height, plan.levels_a);
    std::vector<cv::Mat> codes(static_cast<std::size_t>(frames));
    int got = 0;
    bool linear = true;
    // The FPGA comes out of reset in linear test mode (plan.cfg); the host's
    // start-up read-modify-write of CTRL keeps the bit.  Every frame checks
    // that the latched settings still hold it.
    sehdr_system top("sehdr", cfg, src);
    auto last = std::chrono::steady_clock::now();
    top.host.on_frame = [&](const sc::TunedFrame&, const cv::Mat& c) {
        if (got < frames) codes[std::size_t(got)] = c.clone();
        ++got;
        linear = linear && top.fpga.bank.shadow().linear_test_mode;
        const auto now = std::chrono::steady_clock::now();
        if (!quiet && (now - last > std::chrono::seconds(2) || got == frames)) {
            std::cerr << fmt::format("sehdr characterize: frame {}/{}\n", got, frames);
            last = now;
        }
        if (got >= frames) sc_core::sc_stop();
    };
    sc_core::sc_start(sc_core::sc_time((frames + 2) * core.sequencer.frame_period_s + 1.0, sc_core::SC_SEC));
    if (got < frames) throw std::runtime_error(fmt::format("characterize: {} of {} frames delivered", got, frames));
    if (!linear)
        throw std::runtime_error("characterize: CTRL.LINEAR_TEST_MODE was cleared during the series (by the host?)");
    return codes;
}

void write_emva1288_series(const fs::path& out_dir, const CharacterizationPlan& plan, const std::vector<cv::Mat>& codes)
{
    const auto& adc = plan.adc;
    const int W = plan.cfg.core.array.width, H = plan.cfg.core.array.height;
    const int L = plan.dark_frames, P = plan.points;
    const double t_exp = plan.t_exp_s;
    const fs::path dir = out_dir / "emva1288";
    fs::create_directories(dir);
    const bool png16 = adc.bits > 8;
    auto write = [&](const cv::Mat& m, const std::string& name) {
        cv::Mat o = m;
        if (png16 && m.type() != CV_16U) m.convertTo(o, CV_16U);
        if (!cv::imwrite((dir / name).string(), o)) throw std::runtime_error("cannot write " + name);
        return name;
    };
    std::ofstream d(dir / "emva1288_descriptor.txt");
    const long long exp_ns = std::llround(t_exp * 1e9);
    d << "# sehdr EMVA 1288 series, linear test mode, illumination variation at fixed exposure\n";
    d << "v 4.0\n" << fmt::format("n {} {} {}\n", adc.bits, W, H);
    d << fmt::format("d {}\n", exp_ns);
    d << "i " << write(codes[0], "dark_000.png") << "\n"
      << "i " << write(codes[1], "dark_001.png") << "\n";
    for (int k = 0; k < P; ++k) {
        d << fmt::format("b {} {:.6f}\n", exp_ns, plan.photons(plan.point_a[std::size_t(k)]));
        for (int f = 0; f < 2; ++f)
            d << "i "
              << write(codes[std::size_t(L) + 2 * std::size_t(k) + std::size_t(f)],
                       fmt::format("bright_{:03d}_{}.png", k, f))
              << "\n";
    }
    d << fmt::format("d {}\n", exp_ns);
    for (int i = 0; i < L; ++i)
        d << "i "
          << (i < 2 ? fmt::format("dark_{:03d}.png", i)
                    : write(codes[std::size_t(i)], fmt::format("dark_{:03d}.png", i)))
          << "\n";
    d << fmt::format("b {} {:.6f}\n", exp_ns, plan.photons(plan.i50_a));
    for (int i = 0; i < L; ++i)
        d << "i "
          << write(codes[codes.size() - std::size_t(L) + std::size_t(i)], fmt::format("spatial50_{:03d}.png", i))
          << "\n";
    if (!d) throw std::runtime_error("cannot write the emva1288 descriptor");
}

Characterization characterize(const FullConfig& cfg, const fs::path& stage, bool quiet)
{
    const CharacterizationPlan plan = plan_characterization(cfg);
    const std::vector<cv::Mat> codes = simulate_series(plan, quiet);
    Characterization c = analyse_characterization(plan, codes);
    if (!stage.empty()) write_emva1288_series(stage, plan, codes);
    return c;
}

int run_characterize_command(const CharacterizeArgs& args)
{
    config::Registry reg;
    FullConfig cfg;
    std::unique_ptr<OutputDir> out;
    return report_failures([&] {
        load_characterize_config(reg, cfg, args);
        out = std::make_unique<OutputDir>(args.out_dir);
        const fs::path stage = out->path("characterization.json").parent_path();
        auto c = characterize(cfg, stage, args.quiet);
        c.json["config"] = reg.to_json();
        c.json["preset"] = args.preset;
        {
            std::ofstream f(stage / "characterization.json");
            f << c.json.dump(2) << "\n";
            if (!f) throw std::runtime_error("cannot write characterization.json");
        }
        // The plots are part of the outputs (output.plots, default on): as for
        // `sehdr run`, a failing plot script fails the command and nothing is committed.
        if (cfg.core.output.plots) {
            const std::string script = std::string(SEHDR_SOURCE_DIR) + "/scripts/plot_characterization.py";
            SpawnOptions opt;
            opt.stdout_file = opt.stderr_file = stage / ".plots.log";  // removed before the commit
            const auto res = run_process(
                {"/usr/bin/python3", script, (stage / "characterization.json").string(), stage.string()}, opt);
            std::string last;
            {
                std::ifstream log(*opt.stderr_file);
                for (std::string l; std::getline(log, l);)
                    if (!l.empty()) last = l;
            }
            fs::remove(*opt.stderr_file);
            if (!res.ok())
                throw std::runtime_error(fmt::format("plot script {} failed ({}){}{}", script,
                                                     res.started ? res.describe() : res.error, last.empty() ? "" : ": ",
                                                     last));
        }
        out->commit();
        if (!args.quiet) std::cout << summary_text(c, out->target());
        return 0;
    });
}

}  // namespace sehdr::app
