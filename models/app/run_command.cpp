#include "app/run_command.hpp"

#include "app/exit_codes.hpp"
#include "app/full_config.hpp"
#include "app/output_dir.hpp"
#include "app/run_outputs.hpp"
#include "app/sehdr_system.hpp"
#include "app/startup_cache.hpp"
#include "config/name_table.hpp"
#include "config/param_registry.hpp"
#include "config/sim_config.hpp"
#include "sc/frame_info.hpp"
#include "sc/host_tuner.hpp"
#include "sc/sensor_chip.hpp"
#include "stimuli/builtin_scenes.hpp"
#include "stimuli/scene_config.hpp"
#include "stimuli/sequence_spec.hpp"
#include "stimuli/stimulus.hpp"
#include "tuner/metrics_engine.hpp"
#include "tuner/policy.hpp"

#include <fmt/format.h>
#include <opencv2/core.hpp>
#include <systemc>
#include <tbb/global_control.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <exception>
#include <functional>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <utility>

namespace sehdr::app {

std::string default_scenario_yaml()
{
    // The closed loop of the paper on the procedural room with a bright window
    // (QVGA, prototype timing, tuner at the paper's strict defaults).
    //  - pixel.v_mid = 1.0 V: with Vmid at mid-range (0.75 V) the flowchart stops
    //    at once, because a pulse train lifts the bright pixels' ceiling
    //    (n+1)(Vrst - Vmid)/2 far above the ADC range (docs/cli.md);
    //  - a dim room (0.55 pA mean): the global window is ~18 ms, so the 0.8 ms
    //    steps take several frames to bring the ceiling under the top code;
    //  - frame 20: the room light goes down x10, the view through the window
    //    keeps its brightness: the window saturates again, corr drops, and the
    //    tuner restarts from T_adj = 0 (k1/k2) and re-converges.
    // These extras are keys of their own (scenario.*), shown by --check, so that
    // `--set scene.file=...` cannot inherit them unnoticed.
    std::string y = R"(# sehdr embedded default scenario
array: {width: 320, height: 240}
pixel: {v_mid: 1.0}
scene: {file: "builtin:room", units: relative, mean_photocurrent: 5.5e-13}
sequencer: {t_adj: 0.0, t_max: 0.1, frame_period: 0.11}
tuner: {policy: paper, delta_t_adj: 800e-6, k1: 1.2, k2: 0.8, criterion: corr}
scenario: {dim_frame: 20, dim_factor: 0.1, window_light: true}
run: {frames: 40}
output: {vcd: sehdr.vcd}
)";
    return y;
}

void load_config_source(config::Registry& reg, const std::string& config_file)
{
    if (config_file.empty())
        reg.load_yaml_text(default_scenario_yaml(), "<embedded default scenario>");
    else
        reg.load_yaml_file(config_file);
}

std::string params_markdown()
{
    config::Registry reg;
    FullConfig cfg;
    register_all(reg, cfg);
    return reg.markdown_table();
}

void use_startup_cache(const std::filesystem::path& dir)
{
    set_startup_cache_dir(dir);
    if (!startup_cache().enabled()) return;
    stimuli::set_builtin_memo([](const std::string& key, int width, int height,
                                 const std::function<cv::Mat_<double>()>& generate) {
        const auto& cache = startup_cache();
        // The payload is the plane's doubles as they were generated, read into the plane itself.
        cv::Mat_<double> m(height, width);
        const std::size_t bytes = m.total() * sizeof(double);
        if (cache.get_into(key, [&](std::size_t n) { return n == bytes ? reinterpret_cast<char*>(m.data) : nullptr; }))
            return m;
        m = generate();
        if (m.isContinuous() && m.rows == height && m.cols == width)
            cache.put(key, std::string(reinterpret_cast<const char*>(m.data), m.total() * sizeof(double)));
        return m;
    });
}

namespace {

// CPU seconds this process has used so far (every thread): with the wall clock
// of a shared machine, the figure the other loads distort least.
double process_cpu_s()
{
    timespec t{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

}  // namespace

int run_simulation(const RunArgs& args)
{
    const auto wall0 = std::chrono::steady_clock::now();
    config::Registry reg;
    FullConfig cfg;
    std::unique_ptr<stimuli::StimulusSource> source;
    std::unique_ptr<OutputDir> out;
    auto t_configured = wall0, t_scene = wall0;
    const int rc = report_failures([&] {
        register_all(reg, cfg);
        load_config_source(reg, args.config_file);
        for (const auto& s : args.sets) reg.set_assignment(s);
        if (args.frames > 0) reg.set("run.frames", std::to_string(args.frames), "--frames");
        if (!args.vcd.empty()) reg.set("output.vcd", args.vcd, "--vcd");
        validate_all(cfg);
        apply_scenario_extras(cfg);
        // In-frame flicker needs each frame's start time: the sequencer's period.
        if (cfg.scene.sequence.frame_period_s == 0)
            cfg.scene.sequence.frame_period_s = cfg.core.sequencer.frame_period_s;
        t_configured = std::chrono::steady_clock::now();
        if (!args.start_cache.empty()) use_startup_cache(args.start_cache);
        source = stimuli::make_stimulus(cfg.scene, cfg.core.array.width, cfg.core.array.height);
        t_scene = std::chrono::steady_clock::now();
        if (args.check) {
            std::cout << "sehdr: configuration and scene are valid (" << source->describe() << ")\n";
            std::cout << "sehdr: scenario extras: " << describe_scenario_extras(cfg) << "\n";
            return 0;
        }
        out = std::make_unique<OutputDir>(args.out_dir);
        return -1;  // go on
    });
    if (rc >= 0) return rc;

    std::unique_ptr<tbb::global_control> threads;
    if (cfg.core.run.threads > 0)
        threads = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                        std::size_t(cfg.core.run.threads));
    return report_failures([&] {
        RunOutputs outputs(*out, cfg, reg);
        if (!cfg.core.output.vcd.empty()) outputs.stage_vcd(cfg.core.output.vcd);  // checked before simulating
        sehdr_system top("sehdr", cfg, *source);
        top.add_default_probes(*source, cfg.core.sequencer.t_max_s);
        sc_core::sc_trace_file* tf = nullptr;
        std::filesystem::path vcd_path;
        if (!cfg.core.output.vcd.empty()) {
            vcd_path = outputs.vcd_raw_path();
            std::string base = vcd_path.string();
            base.resize(base.size() - 4);  // the VCD writer appends ".vcd"
            tf = sc_core::sc_create_vcd_trace_file(base.c_str());
            tf->set_time_unit(1, sc_core::SC_PS);
            top.trace(tf);
        }
        const int frames = cfg.core.run.frames;
        top.chip.on_analog_frame = [&](const sc::AnalogFrame& a) { outputs.analog_frame(a); };
        int done = 0;
        auto last_progress = std::chrono::steady_clock::now();
        top.host.on_frame = [&](const sc::TunedFrame& t, const cv::Mat& codes) {
            outputs.frame(t, codes);
            ++done;
            const auto now = std::chrono::steady_clock::now();
            if (!args.quiet && (now - last_progress > std::chrono::seconds(2) || done == frames)) {
                std::cerr << fmt::format("sehdr: frame {}/{}  T_adj {:.4g} ms  sat {}  corr {:.4f}  {}\n", done, frames,
                                         double(t.info.t_adj_ps) / 1e9, t.metrics.sat_pixels, t.metrics.corr,
                                         tuner::name(t.decision.phase));
                last_progress = now;
            }
            if (done >= frames) sc_core::sc_stop();
        };
        const double limit_s = (frames + 2) * 4.2 + 1.0;  // frame period is at most 4.2 s
        const auto t_elaborated = std::chrono::steady_clock::now();
        const double cpu_elaborated = process_cpu_s();
        sc_core::sc_start(sc_core::sc_time(limit_s, sc_core::SC_SEC));
        const auto t_simulated = std::chrono::steady_clock::now();
        const double cpu_simulated = process_cpu_s();
        const auto secs = [](auto a, auto b) { return std::chrono::duration<double>(b - a).count(); };
        outputs.phase_wall_s = {{"configure_s", secs(wall0, t_configured)},
                                {"scene_s", secs(t_configured, t_scene)},
                                {"elaborate_s", secs(t_scene, t_elaborated)},
                                {"simulate_s", secs(t_elaborated, t_simulated)},
                                // CPU of the process before its simulation started (a fresh process:
                                // loader and static initialisers included; a forked sweep point: since
                                // the fork), and of the simulation.
                                {"startup_cpu_s", cpu_elaborated},
                                {"simulate_cpu_s", cpu_simulated - cpu_elaborated}};
        const double sim_s = sc_core::sc_time_stamp().to_seconds();
        if (tf) sc_core::sc_close_vcd_trace_file(tf);
        if (done < frames)
            throw std::runtime_error(
                fmt::format("the loop delivered {} of {} frames (simulated {} s)", done, frames, sim_s));
        const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
        outputs.finish(top, *source, sim_s, wall_s, !vcd_path.empty());
        out->commit();
        if (!args.quiet)
            std::cerr << fmt::format("sehdr: {} frames in {:.2f} s wall ({:.1f} frames/s); outputs in {}\n", frames,
                                     wall_s, frames / wall_s, out->target().string());
        return 0;
    });
}

}  // namespace sehdr::app
