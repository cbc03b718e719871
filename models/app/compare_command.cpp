#include "app/compare_command.hpp"
#include "pixel/pixel_area.hpp"

#include "app/compare_variants.hpp"
#include "app/exit_codes.hpp"
#include "app/full_config.hpp"
#include "app/output_dir.hpp"
#include "app/run_command.hpp"
#include "app/subprocess.hpp"
#include "config/name_table.hpp"
#include "config/param_registry.hpp"
#include "config/sim_config.hpp"
#include "quality/image_metrics.hpp"
#include "quality/tmqi.hpp"
#include "stimuli/scene_config.hpp"
#include "stimuli/sequence_spec.hpp"
#include "stimuli/stimulus.hpp"
#include "tuner/criterion.hpp"
#include "tuner/metrics_engine.hpp"
#include "tuner/policy.hpp"
#include "tuner/tuner_config.hpp"
#include "tuner/tuner_variants.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/photo.hpp>
#include <systemc>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <type_traits>
#include <utility>

#ifndef SEHDR_SOURCE_DIR
#define SEHDR_SOURCE_DIR "."
#endif

namespace sehdr::app {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Bounds of the option values (docs/reliability.md, "Limits").
constexpr std::size_t kMaxExposures = 64;
constexpr int kMaxMotionFrame = 1000000;
constexpr int kMaxGrid = 24;

struct Technique {
    std::string name;
    TechniqueKind kind = TechniqueKind::sensor;
    std::string description;
    cv::Mat img;  // CV_8UC1
    int captures = 0, readouts = 0;
    double energy_j = kNaN;            // energy of the delivered frame(s)
    double energy_to_result_j = kNaN;  // including the frames a loop needed to get there
    double latency_s = kNaN;           // first integration start to the result at the host
    double t_adj_s = kNaN;
    int frames_to_result = 0;
    double motion_artefact = kNaN;
};

// A CSV file read into rows of named cells.
struct Csv {
    std::vector<std::string> header;
    std::vector<std::vector<std::string>> rows;
    int col(const std::string& name) const
    {
        for (std::size_t i = 0; i < header.size(); ++i)
            if (header[i] == name) return int(i);
        throw std::runtime_error("frames.csv has no column " + name);
    }
    double real(std::size_t row, const std::string& name) const
    {
        return std::stod(rows.at(row).at(std::size_t(col(name))));
    }
};

std::vector<std::string> split(const std::string& s, char sep)
{
    std::vector<std::string> out;
    std::stringstream ss(s);
    std::string item;
    while (std::getline(ss, item, sep)) out.push_back(item);
    return out;
}

Csv read_csv(const std::filesystem::path& p)
{
    std::ifstream f(p);
    if (!f) throw std::runtime_error("cannot read " + p.string());
    Csv c;
    std::string line;
    std::getline(f, line);
    c.header = split(line, ',');
    while (std::getline(f, line))
        if (!line.empty()) c.rows.push_back(split(line, ','));
    return c;
}

cv::Mat read_gray8(const std::filesystem::path& p)
{
    cv::Mat m = cv::imread(p.string(), cv::IMREAD_GRAYSCALE);
    if (m.empty()) throw std::runtime_error("cannot read " + p.string());
    return m;
}

void write_image(const std::filesystem::path& p, const cv::Mat& m)
{
    if (!cv::imwrite(p.string(), m)) throw std::runtime_error("cannot write " + p.string());
}

std::string real_text(double v) { return std::isfinite(v) ? fmt::format("{}", v) : "nan"; }
nlohmann::json real_json(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

// float [0, 1]-ish 1- or 3-channel image -> 8-bit gray.
cv::Mat float_to_gray8(const cv::Mat& f)
{
    cv::Mat g = f;
    if (f.channels() == 3) cv::cvtColor(f, g, cv::COLOR_BGR2GRAY);
    cv::Mat clean;
    g.convertTo(clean, CV_32F);
    cv::patchNaNs(clean, 0.0);
    cv::Mat out;
    clean.convertTo(out, CV_8U, 255.0);
    return out;
}

cv::Mat gray_to_bgr_float(const cv::Mat& lum)
{
    cv::Mat f, c3;
    lum.convertTo(f, CV_32F);
    cv::cvtColor(f, c3, cv::COLOR_GRAY2BGR);
    return c3;
}

// The display tone maps of OpenCV's photo module, with a display gamma of 2.2.
cv::Mat tonemap(ToneMap op, const cv::Mat& radiance)
{
    double mx;
    cv::minMaxLoc(radiance, nullptr, &mx);
    const cv::Mat in = gray_to_bgr_float(radiance / (mx > 0 ? mx : 1.0));
    cv::Mat out;
    switch (op) {
    case ToneMap::reinhard: cv::createTonemapReinhard(2.2f, 0.0f, 0.0f, 0.0f)->process(in, out); break;
    case ToneMap::drago: cv::createTonemapDrago(2.2f, 1.0f, 0.85f)->process(in, out); break;
    case ToneMap::mantiuk: cv::createTonemapMantiuk(2.2f, 0.7f, 1.0f)->process(in, out); break;
    }
    return float_to_gray8(out);
}

cv::Mat merge_mertens(const std::vector<cv::Mat>& gray8)
{
    std::vector<cv::Mat> bgr;
    for (const auto& g : gray8) {
        cv::Mat c;
        cv::cvtColor(g, c, cv::COLOR_GRAY2BGR);
        bgr.push_back(c);
    }
    cv::Mat fused;
    cv::createMergeMertens()->process(bgr, fused);
    return float_to_gray8(fused);
}

// Debevec merge of linear captures (the sensor's response is linear in the
// ADC range: a straight response curve), then the Reinhard display map.
cv::Mat merge_debevec_linear(const std::vector<cv::Mat>& gray8, const std::vector<float>& times_s, cv::Mat* radiance)
{
    std::vector<cv::Mat> bgr;
    for (const auto& g : gray8) {
        cv::Mat c;
        cv::cvtColor(g, c, cv::COLOR_GRAY2BGR);
        bgr.push_back(c);
    }
    cv::Mat response(256, 1, CV_32FC3);
    for (int z = 0; z < 256; ++z) response.at<cv::Vec3f>(z) = cv::Vec3f::all(float(std::max(z, 1)) / 255.0f);
    cv::Mat hdr;
    cv::createMergeDebevec()->process(bgr, hdr, times_s, response);
    cv::Mat lum;
    cv::cvtColor(hdr, lum, cv::COLOR_BGR2GRAY);
    if (radiance) *radiance = lum;
    return tonemap(ToneMap::reinhard, lum);
}

// A display encoding of linear codes: code' = 255·(code/255)^(1/γ).
cv::Mat display_encode(const cv::Mat& img8, double gamma)
{
    if (gamma == 1.0) return img8;
    cv::Mat lut(1, 256, CV_8U);
    for (int c = 0; c < 256; ++c)
        lut.at<std::uint8_t>(c) = cv::saturate_cast<std::uint8_t>(255.0 * std::pow(c / 255.0, 1.0 / gamma));
    cv::Mat out;
    cv::LUT(img8, lut, out);
    return out;
}

struct Child {
    std::filesystem::path dir;
    Csv frames;
};

}  // namespace

int run_compare(const CompareArgs& args)
{
    config::Registry reg;
    FullConfig cfg;
    std::unique_ptr<stimuli::StimulusSource> source;
    std::unique_ptr<OutputDir> out;
    YAML::Node base;
    const int rc0 = report_failures([&] {
        register_all(reg, cfg);
        load_config_source(reg, args.config_file);
        // The children's configuration starts from the same text (validated above).
        base = args.config_file.empty() ? YAML::Load(default_scenario_yaml()) : YAML::LoadFile(args.config_file);
        for (const auto& s : args.sets) reg.set_assignment(s);
        validate_all(cfg);
        apply_scenario_extras(cfg);  // the default scenario's window light is part of frame 0
        if (cfg.scene.sequence.frame_period_s == 0)
            cfg.scene.sequence.frame_period_s = cfg.core.sequencer.frame_period_s;
        source = stimuli::make_stimulus(cfg.scene, cfg.core.array.width, cfg.core.array.height);
        if (args.exposure_ratios.empty()) throw config::ConfigError("--exposure-ratios: give at least one ratio");
        // Each ratio is a simulated capture (two with a moving scene): bounded.
        if (args.exposure_ratios.size() > kMaxExposures)
            throw config::ConfigError(fmt::format("--exposure-ratios: {} ratios; at most {} exposures in a burst",
                                                  args.exposure_ratios.size(), kMaxExposures));
        for (double r : args.exposure_ratios)
            if (!(r > 0) || !std::isfinite(r))
                throw config::ConfigError(fmt::format("--exposure-ratios: {} is not a positive ratio", r));
        if (!(args.display_gamma >= 0.1 && args.display_gamma <= 10))
            throw config::ConfigError(fmt::format("--display-gamma {} is outside [0.1, 10]", args.display_gamma));
        if (!(args.dual_ratio > 1)) throw config::ConfigError("--dual-ratio must be above 1");
        if (args.motion_frame < 0 || args.motion_frame > kMaxMotionFrame)
            throw config::ConfigError(
                fmt::format("--motion-frame {}: must be a frame from 0 to {}", args.motion_frame, kMaxMotionFrame));
        // Point k > 0 is T_max / 2^(grid-1-k), rounded to 1 us: beyond 24 points even
        // the longest T_max (4 s) adds points that round to 0 again (each one a simulation).
        if (args.grid < 2 || args.grid > kMaxGrid)
            throw config::ConfigError(fmt::format("--grid {}: 2 to {} points", args.grid, kMaxGrid));
        if (!args.stack_dir.empty() &&
            !std::filesystem::exists(std::filesystem::path(args.stack_dir) / "exposures.txt"))
            throw config::ConfigError(fmt::format("--stack {}: no exposures.txt there", args.stack_dir));
        out = std::make_unique<OutputDir>(args.out_dir);
        return -1;
    });
    if (rc0 >= 0) return rc0;

    return report_failures([&] {
        // OpenCV's photo module warns about its own multi-channel expressions.
        cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_ERROR);
        const int W = cfg.core.array.width, H = cfg.core.array.height;
        const double t_max = cfg.core.sequencer.t_max_s;
        auto log = [&](const std::string& m) {
            if (!args.quiet) std::cerr << "sehdr compare: " << m << "\n";
        };

        // ---- the scene: frame 0 of the stimulus, or the radiance of a real stack
        cv::Mat_<double> scene = source->frame(0, t_max).photocurrent_a.clone();
        const auto& sq = cfg.scene.sequence;
        const bool moving =
            args.stack_dir.empty() && (!sq.spots.empty() || sq.pan.enabled || sq.files.paths.size() > 1);
        std::vector<cv::Mat> stack_imgs;
        std::vector<float> stack_times;
        std::string scene_note = source->describe() + ", frame 0";
        if (!args.stack_dir.empty()) {
            std::ifstream f(std::filesystem::path(args.stack_dir) / "exposures.txt");
            std::string line;
            std::vector<cv::Mat> color;
            while (std::getline(f, line)) {
                if (line.empty() || line[0] == '#') continue;
                std::istringstream ls(line);
                std::string file;
                double t = 0;
                ls >> file >> t;
                cv::Mat im = cv::imread((std::filesystem::path(args.stack_dir) / file).string(), cv::IMREAD_COLOR);
                if (im.empty() || !(t > 0))
                    throw config::ConfigError(fmt::format("--stack: cannot use {} ({})", file, line));
                cv::Mat small;
                cv::resize(im, small, cv::Size(W, H), 0, 0, cv::INTER_AREA);
                color.push_back(small);
                stack_times.push_back(float(t));
            }
            if (color.size() < 2) throw config::ConfigError("--stack: need at least two exposures");
            // Radiance from the real captures (camera response calibrated from
            // them), its luminance scaled to the configured mean photocurrent.
            cv::Mat response, hdr, lum;
            cv::createCalibrateDebevec()->process(color, response, stack_times);
            cv::createMergeDebevec()->process(color, hdr, stack_times, response);
            cv::cvtColor(hdr, lum, cv::COLOR_BGR2GRAY);
            lum.convertTo(scene, CV_64F);
            cv::max(scene, 0.0, scene);
            scene *= cfg.scene.mean_photocurrent_a / cv::mean(scene)[0];
            for (const auto& c : color) {
                cv::Mat g;
                cv::cvtColor(c, g, cv::COLOR_BGR2GRAY);
                stack_imgs.push_back(g);
            }
            scene_note = fmt::format("exposure stack {} ({} captures, Debevec radiance, mean {} A)", args.stack_dir,
                                     color.size(), cfg.scene.mean_photocurrent_a);
        }
        cv::Mat scene32;
        scene.convertTo(scene32, CV_32F);
        const auto scene_file = out->path("scene_luminance.exr");
        write_image(scene_file, scene32);
        scene32.convertTo(scene, CV_64F);  // what the children read, exactly

        // ---- the children's configuration: the run's, scene frozen
        for (const char* k : {"scene", "sequence", "scenario", "run", "output"}) base.remove(k);
        base["scene"]["file"] = std::filesystem::absolute(scene_file).string();
        base["scene"]["units"] = "photocurrent";
        base["scene"]["fit"] = "exact";
        base["scene"]["scale"] = 1.0;
        std::filesystem::create_directories(out->path("runs"));
        const auto base_yaml = out->path("runs/base.yaml");
        {
            std::ofstream y(base_yaml);
            y << "# sehdr compare: the run's configuration with its scene frozen at frame 0\n"
              << YAML::Dump(base) << "\n";
            if (!y) throw std::runtime_error("cannot write " + base_yaml.string());
        }
        std::vector<std::string> user_sets;
        for (const auto& s : args.sets)
            if (s.rfind("scene.", 0) && s.rfind("sequence.", 0) && s.rfind("scenario.", 0) && s.rfind("run.", 0) &&
                s.rfind("output.", 0))
                user_sets.push_back(s);

        int children = 0;
        double child_wall_s = 0;
        auto run_child = [&](const std::string& name, int frames, const std::vector<std::string>& sets) {
            std::vector<std::string> argv{self_executable().string(), "run", "--config", base_yaml.string(), "--quiet"};
            for (const auto& s : user_sets) argv.insert(argv.end(), {"--set", s});
            for (const auto& s : sets) argv.insert(argv.end(), {"--set", s});
            argv.insert(argv.end(),
                        {"--set", "output.plots=false", "--set", "output.vcd=", "--set",
                         fmt::format("run.frames={}", frames), "--out", out->path("runs/" + name).string()});
            SpawnOptions opt;
            opt.stdout_file = opt.stderr_file = out->path("runs/" + name + ".log");
            opt.timeout = std::chrono::duration<double>(3600.0);
            const auto res = run_process(argv, opt);
            ++children;
            child_wall_s += res.wall_s;
            if (!res.ok())
                throw std::runtime_error(
                    fmt::format("technique capture '{}' failed ({}): see runs/{}.log", name, res.describe(), name));
            Child c{out->path("runs/" + name), {}};
            c.frames = read_csv(c.dir / "frames.csv");
            return c;
        };
        auto frame_png = [](const Child& c, int frame) {
            return read_gray8(c.dir / fmt::format("frame_{:04d}.png", frame));
        };
        auto shown = [&](const Child& c, int frame) { return display_encode(frame_png(c, frame), args.display_gamma); };
        auto latency = [](const Child& c, int row) {
            return c.frames.real(std::size_t(row), "host_arrival_s") - c.frames.real(0, "capture_start_s");
        };
        auto wanted = [&](const std::string& n) {
            return args.only.empty() || std::find(args.only.begin(), args.only.end(), n) != args.only.end();
        };

        std::vector<Technique> techs;
        const std::string tmqi_note =
            (W >= quality::kTmqiMinSide && H >= quality::kTmqiMinSide) ? "" : "array too small for TMQI";
        auto score = [&](const cv::Mat& img) { return tmqi_note.empty() ? quality::tmqi(scene, img).q : kNaN; };

        // ---- global and the fixed-T_adj grid (fixed_best)
        std::vector<std::pair<double, Technique>> grid;
        if (wanted("global") || wanted("fixed_best")) {
            for (int k = 0; k < args.grid; ++k) {
                if (k > 0 && !wanted("fixed_best")) break;
                // 0, then octaves up to T_max (T_max/2^(N-2), ..., T_max/2, T_max):
                // the loop's millisecond steps and the local end both covered.
                // Whole microseconds: the register holds nanoseconds.
                const double t = k == 0 ? 0.0 : std::round(t_max * std::ldexp(1.0, k - (args.grid - 1)) * 1e6) / 1e6;
                log(fmt::format("fixed T_adj = {} ms", t * 1e3));
                const auto c = run_child(fmt::format("fixed_{:02d}", k), 1,
                                         {"tuner.policy=fixed", fmt::format("sequencer.t_adj={}", t)});
                Technique tq;
                tq.kind = TechniqueKind::sensor;
                tq.img = shown(c, 0);
                tq.captures = tq.readouts = 1;
                tq.energy_j = tq.energy_to_result_j = c.frames.real(0, "energy_j");
                tq.latency_s = latency(c, 0);
                tq.t_adj_s = t;
                tq.frames_to_result = 1;
                tq.motion_artefact = moving ? 0.0 : kNaN;  // one capture: nothing to ghost
                grid.emplace_back(t, tq);
            }
            if (wanted("global")) {
                Technique g = grid.front().second;
                g.name = "global";
                g.description = "global adaptation (T_adj = 0)";
                techs.push_back(g);
            }
            if (wanted("fixed_best")) {
                std::size_t best = 0;
                double best_q = -1;
                for (std::size_t i = 0; i < grid.size(); ++i) {
                    const double q = score(grid[i].second.img);
                    if (q > best_q) best_q = q, best = i;
                }
                Technique b = grid[best].second;
                b.name = "fixed_best";
                b.description = fmt::format(
                    "best of {} fixed T_adj (0 and octaves up to T_max) by TMQI: {} ms (an oracle: it needs the true scene)",
                    args.grid, grid[best].first * 1e3);
                techs.push_back(b);
            }
        }

        // ---- the closed loop: the paper's flowchart and every other policy
        for (const auto& [kind, p] : tuner::names(tuner::PolicyKind{})) {
            if (kind == tuner::PolicyKind::fixed) continue;
            const std::string name = kind == tuner::PolicyKind::paper ? "paper" : "policy_" + p;
            if (!wanted(name)) continue;
            log(fmt::format("closed loop, policy {} ({} frames)", p, args.loop_frames));
            const auto c = run_child(name, args.loop_frames, {"tuner.policy=" + p, "sequencer.t_adj=0"});
            const int ph = c.frames.col("tuner_phase");
            int k = int(c.frames.rows.size()) - 1;
            for (std::size_t i = 0; i < c.frames.rows.size(); ++i)
                if (c.frames.rows[i][std::size_t(ph)] == config::name(tuner::Phase::locked)) {
                    k = int(i);
                    break;
                }
            Technique t;
            t.name = name;
            t.kind = TechniqueKind::sensor;
            const bool locked = c.frames.rows[std::size_t(k)][std::size_t(ph)] == config::name(tuner::Phase::locked);
            t.description = fmt::format("tuner.policy = {}: {} frame {} (T_adj {} ms)", p,
                                        locked ? "first locked" : "never locked; last", k,
                                        c.frames.real(std::size_t(k), "t_adj_s") * 1e3);
            t.img = shown(c, k);
            t.captures = t.readouts = 1;
            t.energy_j = c.frames.real(std::size_t(k), "energy_j");
            t.energy_to_result_j = 0;
            for (int i = 0; i <= k; ++i) t.energy_to_result_j += c.frames.real(std::size_t(i), "energy_j");
            t.latency_s = latency(c, k);
            t.t_adj_s = c.frames.real(std::size_t(k), "t_adj_s");
            t.frames_to_result = k + 1;
            t.motion_artefact = moving ? 0.0 : kNaN;
            techs.push_back(t);
        }

        // ---- linear captures: metering, multi-exposure, split pixel
        std::vector<double> sorted(scene.begin(), scene.end());
        std::nth_element(sorted.begin(), sorted.begin() + std::ptrdiff_t(sorted.size() / 2), sorted.end());
        const double i_med = std::max(sorted[sorted.size() / 2], 1e-30);
        const double v_mid_code = 0.5 * (cfg.core.adc.v_dark_v + cfg.core.adc.v_sat_v);
        // Auto-exposure of a conventional camera: the median pixel at mid-range.
        const double t_metered = cfg.core.pixel.c_px_f * (cfg.core.pixel.v_reset_v - v_mid_code) / i_med;
        // The same integration budget as the single-exposure sensor: no capture
        // longer than T_max (a dim scene gets the longest exposures allowed).
        const double r_max = *std::max_element(args.exposure_ratios.begin(), args.exposure_ratios.end());
        const double t0 = std::clamp(std::min(t_metered, t_max / std::max(r_max, 1.0)), 1e-6, 4.0);
        const double t_dual = std::clamp(std::min(t_metered, t_max), 1e-6, 4.0);
        const double readout = cfg.core.sequencer.t_row_s * H;
        auto linear_sets = [&](double t) {
            const double tr =
                std::clamp(std::round(t * 1e6) / 1e6, 1e-6, 4.0 - readout - cfg.core.sequencer.t_reset_s - 2e-3);
            return std::vector<std::string>{
                "tuner.policy=fixed", "sequencer.linear_test_mode=true", fmt::format("sequencer.t_max={}", tr),
                fmt::format("sequencer.t_adj={}", tr),
                fmt::format("sequencer.frame_period={}", tr + cfg.core.sequencer.t_reset_s + readout + 1e-3)};
        };
        auto exposure_of = [&](double t) {
            return std::clamp(std::round(t * 1e6) / 1e6, 1e-6, 4.0 - readout - cfg.core.sequencer.t_reset_s - 2e-3);
        };

        if (wanted("multi_exposure") || wanted("multi_exposure_debevec")) {
            std::vector<cv::Mat> caps, caps_shown;
            std::vector<float> times;
            double e = 0, lat = 0;
            for (std::size_t i = 0; i < args.exposure_ratios.size(); ++i) {
                const double t = t0 * args.exposure_ratios[i];
                log(fmt::format("linear capture {} ms", exposure_of(t) * 1e3));
                const auto c = run_child(fmt::format("linear_{:02d}", i), 1, linear_sets(t));
                caps.push_back(frame_png(c, 0));
                caps_shown.push_back(display_encode(caps.back(), args.display_gamma));
                times.push_back(float(exposure_of(t)));
                e += c.frames.real(0, "energy_j");
                lat += latency(c, 0) + cfg.core.sequencer.t_reset_s;
            }
            // A moving scene (spots, pan, a file sequence): capture k sees frame
            // k of the stimulus; the ghosting of the merge is its RMS difference
            // (code/255) from the merge of the frozen captures at the same
            // exposures, i.e. the motion-free render of the same instant.
            double ghost_mertens = kNaN, ghost_debevec = kNaN;
            if (moving) {
                std::vector<cv::Mat> mv, mv_shown, still = caps, still_shown = caps_shown;
                const int f0 = args.motion_frame;
                auto capture_frame = [&](int frame, std::size_t i, const std::string& name) {
                    cv::Mat f32;
                    source->frame(frame, t_max).photocurrent_a.convertTo(f32, CV_32F);
                    const auto p = out->path(fmt::format("runs/scene_frame_{:04d}.exr", frame));
                    write_image(p, f32);
                    auto sets = linear_sets(t0 * args.exposure_ratios[i]);
                    sets.push_back("scene.file=" + std::filesystem::absolute(p).string());
                    return frame_png(run_child(name, 1, sets), 0);
                };
                for (std::size_t i = 0; i < args.exposure_ratios.size(); ++i) {
                    mv.push_back(capture_frame(f0 + int(i), i, fmt::format("linear_moving_{:02d}", i)));
                    mv_shown.push_back(display_encode(mv.back(), args.display_gamma));
                    if (f0 != 0) {  // the motion-free render of frame f0 at the same exposure
                        still[i] = capture_frame(f0, i, fmt::format("linear_still_{:02d}", i));
                        still_shown[i] = display_encode(still[i], args.display_gamma);
                    }
                }
                auto rms = [](const cv::Mat& a, const cv::Mat& b) {
                    cv::Mat d;
                    cv::absdiff(a, b, d);
                    d.convertTo(d, CV_64F, 1.0 / 255.0);
                    return std::sqrt(cv::mean(d.mul(d))[0]);
                };
                const cv::Mat m_moving = merge_mertens(mv_shown);
                write_image(out->path("multi_exposure_moving.png"), m_moving);
                ghost_mertens = rms(m_moving, merge_mertens(still_shown));
                ghost_debevec =
                    rms(merge_debevec_linear(mv, times, nullptr), merge_debevec_linear(still, times, nullptr));
            }
            Technique m;
            m.kind = TechniqueKind::baseline;
            m.captures = m.readouts = int(caps.size());
            m.energy_j = m.energy_to_result_j = e;
            m.latency_s = lat;
            m.frames_to_result = int(caps.size());
            std::string ratios;
            for (double r : args.exposure_ratios) ratios += (ratios.empty() ? "" : ", ") + fmt::format("{}", r);
            if (wanted("multi_exposure")) {
                m.name = "multi_exposure";
                m.description =
                    fmt::format("{} linear captures at {} x {:.4g} ms, Mertens fusion", caps.size(), ratios, t0 * 1e3);
                m.img = merge_mertens(caps_shown);
                m.motion_artefact = ghost_mertens;
                techs.push_back(m);
            }
            if (wanted("multi_exposure_debevec")) {
                m.name = "multi_exposure_debevec";
                m.description = fmt::format("the same captures, Debevec merge (linear response) + Reinhard tone map");
                m.img = merge_debevec_linear(caps, times, nullptr);
                m.motion_artefact = ghost_debevec;
                techs.push_back(m);
            }
        }
        if (wanted("dual_exposure")) {
            log(fmt::format("split pixel, ratio {}", args.dual_ratio));
            const auto cl = run_child("dual_large", 1, linear_sets(t_dual));
            auto small_sets = linear_sets(t_dual);
            small_sets.push_back(fmt::format("scene.scale={}", 1.0 / args.dual_ratio));
            const auto cs = run_child("dual_small", 1, small_sets);
            const cv::Mat L = frame_png(cl, 0), S = frame_png(cs, 0);
            // Large photodiode where it is below 90 % of full scale, the small
            // one (× the sensitivity ratio) elsewhere: a split pixel's HDR merge.
            cv::Mat_<double> e(H, W);
            for (int y = 0; y < H; ++y)
                for (int x = 0; x < W; ++x) {
                    const double l = L.at<std::uint8_t>(y, x), s = S.at<std::uint8_t>(y, x);
                    e(y, x) = (l < 0.9 * 255 ? l : std::max(s * args.dual_ratio, l)) + 0.5;
                }
            Technique d;
            d.name = "dual_exposure";
            d.kind = TechniqueKind::baseline;
            d.description = fmt::format("split pixel: large and small photodiode (1/{}) read out at {:.4g} ms, "
                                        "combined, Reinhard tone map",
                                        args.dual_ratio, exposure_of(t_dual) * 1e3);
            d.img = tonemap(ToneMap::reinhard, e);
            d.captures = 1;
            d.readouts = 2;
            d.energy_j = d.energy_to_result_j = cl.frames.real(0, "energy_j") + cs.frames.real(0, "energy_j");
            d.latency_s = latency(cl, 0) + readout;
            d.frames_to_result = 1;
            d.motion_artefact = moving ? 0.0 : kNaN;  // both photodiodes integrate at once
            techs.push_back(d);
        }
        if (!stack_imgs.empty() && wanted("multi_exposure_real")) {
            Technique r;
            r.name = "multi_exposure_real";
            r.kind = TechniqueKind::baseline;
            r.description = fmt::format("the {} real captures of the stack, Mertens fusion", stack_imgs.size());
            r.img = merge_mertens(stack_imgs);
            r.captures = r.readouts = int(stack_imgs.size());
            double lat = 0;
            for (float t : stack_times) lat += t;
            r.latency_s = lat;
            r.frames_to_result = int(stack_imgs.size());
            techs.push_back(r);
        }

        // ---- references tone-mapped from the true scene
        for (const auto& [op, op_name] : names(ToneMap{})) {
            const std::string name = "tonemap_" + op_name;
            if (!wanted(name)) continue;
            Technique t;
            t.name = name;
            t.kind = TechniqueKind::reference;
            t.description =
                fmt::format("OpenCV {} tone map of the true scene luminance (gamma 2.2): an upper bound", op_name);
            t.img = tonemap(op, scene);
            techs.push_back(t);
        }
        if (techs.empty()) throw config::ConfigError("--techniques: none of the names is a technique");

        // ---- scores
        tuner::MetricsEngine corr_engine(8, 0, tuner::make_criterion(cfg.tuner.criterion), 1);
        nlohmann::json jt = nlohmann::json::array();
        // Fill factor of the sensor's pixel architecture (pixel_area.hpp: the area a shared Va
        // node gives back); nan for baselines and references.
        double ff_sensor = kNaN;
        try {
            ff_sensor = pixel::estimate_area(area_inputs(cfg)).fill_factor_shared;
        } catch (const std::invalid_argument&) {
            // Only the paper's pixel gets here (validation refuses k > 1 when it does not fit).
            ff_sensor = cfg.scene.radiometry.fill_factor;
        }
        std::ofstream csv(out->path("compare.csv"));
        csv << "technique,kind,tmqi,tmqi_s,tmqi_n,sat_pixels,ceiling_clip_pixels,corr,codes_used,entropy_bits,"
               "dark_rms_contrast,mean_code,clip_code,captures,readouts,energy_j,energy_to_result_j,latency_s,frames_to_result,"
               "t_adj_s,motion_artefact,fill_factor\n";
        for (const auto& t : techs) {
            log("scoring " + t.name);
            write_image(out->path(t.name + ".png"), t.img);
            quality::TmqiResult q;
            q.q = q.s = q.n = kNaN;
            if (tmqi_note.empty()) q = quality::tmqi(scene, t.img);
            const auto f = quality::image_figures(t.img, scene);
            const auto m = corr_engine.measure(t.img);
            csv << t.name << ',' << config::name(t.kind) << ',' << real_text(q.q) << ',' << real_text(q.s) << ','
                << real_text(q.n) << ',' << m.sat_pixels << ',' << f.ceiling_clip << ',' << real_text(m.corr) << ','
                << f.codes_used << ',' << real_text(f.entropy_bits) << ',' << real_text(f.dark_rms_contrast) << ','
                << real_text(f.mean_code) << ',' << f.clip_code << ',' << t.captures << ',' << t.readouts << ','
                << real_text(t.energy_j) << ',' << real_text(t.energy_to_result_j) << ',' << real_text(t.latency_s)
                << ',' << t.frames_to_result << ',' << real_text(t.t_adj_s) << ',' << real_text(t.motion_artefact)
                << ',' << real_text(t.kind == TechniqueKind::sensor ? ff_sensor : kNaN) << "\n";
            cv::Mat hist = cv::Mat::zeros(256, 1, CV_64F);
            for (int i = 0; i < int(t.img.total()); ++i) hist.at<double>(t.img.data[i]) += 1;
            std::vector<double> hv(hist.begin<double>(), hist.end<double>());
            jt.push_back({{"technique", t.name},
                          {"kind", config::name(t.kind)},
                          {"description", t.description},
                          {"image", t.name + ".png"},
                          {"tmqi", real_json(q.q)},
                          {"tmqi_s", real_json(q.s)},
                          {"tmqi_n", real_json(q.n)},
                          {"ceiling_clip_pixels", f.ceiling_clip},
                          {"clip_code", f.clip_code},
                          {"top_code", f.top_code},
                          {"sat_pixels", m.sat_pixels},
                          {"corr", real_json(m.corr)},
                          {"codes_used", f.codes_used},
                          {"entropy_bits", f.entropy_bits},
                          {"dark_rms_contrast", f.dark_rms_contrast},
                          {"mean_code", f.mean_code},
                          {"captures", t.captures},
                          {"readouts", t.readouts},
                          {"energy_j", real_json(t.energy_j)},
                          {"energy_to_result_j", real_json(t.energy_to_result_j)},
                          {"latency_s", real_json(t.latency_s)},
                          {"frames_to_result", t.frames_to_result},
                          {"t_adj_s", real_json(t.t_adj_s)},
                          {"motion_artefact", real_json(t.motion_artefact)},
                          {"fill_factor", real_json(t.kind == TechniqueKind::sensor ? ff_sensor : kNaN)},
                          {"histogram", hv}});
        }
        csv.close();
        if (!csv) throw std::runtime_error("cannot write compare.csv");
        nlohmann::json fixed = nlohmann::json::array();
        for (const auto& [t, g] : grid) fixed.push_back({{"t_adj_s", t}, {"tmqi", real_json(score(g.img))}});
        double smin, smax;
        cv::minMaxLoc(scene, &smin, &smax);
        nlohmann::json j{{"scene",
                          {{"describe", scene_note},
                           {"file", "scene_luminance.exr"},
                           {"unit", "A (large-photodiode photocurrent, proportional to luminance)"},
                           {"min", smin},
                           {"max", smax},
                           {"span_db", smin > 0 ? 20 * std::log10(smax / smin) : kNaN}}},
                         {"array", {{"width", W}, {"height", H}}},
                         {"metered_exposure_s", t_metered},
                         {"multi_exposure_base_s", t0},
                         {"dual_exposure_s", t_dual},
                         {"exposure_ratios", args.exposure_ratios},
                         {"dual_ratio", args.dual_ratio},
                         {"display_gamma", args.display_gamma},
                         {"moving_scene", moving},
                         {"motion_frame", args.motion_frame},
                         {"fixed_grid", fixed},
                         {"tmqi_note", tmqi_note},
                         {"child_runs", children},
                         {"child_wall_s", child_wall_s},
                         {"config", reg.to_json()},
                         {"techniques", jt}};
        {
            std::ofstream f(out->path("compare.json"));
            f << j.dump(2) << "\n";
            if (!f) throw std::runtime_error("cannot write compare.json");
        }
        if (cfg.core.output.plots) {
            SpawnOptions opt;
            opt.stdout_file = opt.stderr_file = out->path("plots.log");
            const auto res =
                run_process({"/usr/bin/python3", std::string(SEHDR_SOURCE_DIR) + "/scripts/plot_compare.py",
                             out->path("compare.json").parent_path().string()},
                            opt);
            if (!res.ok()) std::cerr << "sehdr compare: warning: plots not rendered (see plots.log)\n";
        }
        out->commit();
        log(fmt::format("{} techniques, {} child runs ({:.1f} s); outputs in {}", techs.size(), children, child_wall_s,
                        out->target().string()));
        return 0;
    });
}

}  // namespace sehdr::app
