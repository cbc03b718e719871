#include "app/run_outputs.hpp"
#include "pixel/pixel_area.hpp"

#include "app/sehdr_system.hpp"
#include "app/subprocess.hpp"
#include "config/name_table.hpp"
#include "config/sim_config.hpp"
#include "kernels/adc_params.hpp"
#include "kernels/interval_update.hpp"
#include "noise/noise_config.hpp"
#include "pixel/pixel_architecture.hpp"
#include "sc/frame_info.hpp"
#include "sc/photodiode_array.hpp"
#include "sc/switch_network.hpp"
#include "stimuli/stimulus.hpp"
#include "switches/switch_model.hpp"
#include "tuner/metrics_engine.hpp"
#include "tuner/policy.hpp"
#include "tuner/tuner_config.hpp"
#include "tuner/tuner_variants.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <opencv2/core/version.hpp>
#include <opencv2/imgcodecs.hpp>
#include <systemc>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <optional>
#include <sstream>
#include <stdexcept>

#ifndef SEHDR_SOURCE_DIR
#define SEHDR_SOURCE_DIR "."
#endif
#ifndef SEHDR_VERSION
#define SEHDR_VERSION "0.0.0"
#endif

namespace sehdr::app {

namespace {

void write_image(const std::filesystem::path& p, const cv::Mat& m)
{
    if (!cv::imwrite(p.string(), m)) throw std::runtime_error(fmt::format("cannot write {}", p.string()));
}

// Shortest text that reads back to the same double.
std::string csv_real(double v) { return fmt::format("{}", v); }

// The per-pixel Vpx bound (V) of the last integration, summarised.  Its largest
// value alone says little: a few buffers that graze their threshold count their
// whole window.  |ΔVpx| < 1 LSB means the noise-free code is within 1 of the
// exact network's (the ADC's quantiser and clamps are 1-Lipschitz).
nlohmann::json vpx_bound_summary(const cv::Mat_<double>& bound_v, double lsb_v, std::int64_t pixels)
{
    std::vector<double> v;  // empty: no open stretch ran, no error
    if (!bound_v.empty()) v.assign(bound_v.begin(), bound_v.end());
    if (!v.empty()) pixels = std::int64_t(v.size());
    std::sort(v.begin(), v.end());
    // Nearest rank: the smallest value at or above which (1 − p) of the pixels lie.
    auto pct = [&](double p) {
        return v.empty() ? 0.0 : v[std::size_t(std::max(std::ceil(p * double(v.size())) - 1.0, 0.0))];
    };
    const auto below = v.empty() ? pixels : std::int64_t(std::lower_bound(v.begin(), v.end(), lsb_v) - v.begin());
    return {{"max_vpx_bound_v", v.empty() ? 0.0 : v.back()},
            {"vpx_bound_percentiles_v", {{"p50", pct(0.5)}, {"p90", pct(0.9)}, {"p99", pct(0.99)}}},
            {"lsb_v", lsb_v},
            {"pixels_below_1_lsb", below},
            {"pixels", pixels}};
}

}  // namespace

void copy_vcd_normalised(const std::filesystem::path& raw, const std::filesystem::path& out)
{
    std::ifstream in(raw, std::ios::binary);
    if (!in) throw std::runtime_error(fmt::format("cannot read {}", raw.string()));
    std::ofstream o(out, std::ios::binary | std::ios::trunc);
    if (!o) throw std::runtime_error(fmt::format("cannot write {}", out.string()));
    // The $date block sits in the first lines of the header: read the header
    // up to its end marker (bounded), rewrite it, then copy the rest in blocks.
    constexpr std::size_t header_limit = 1 << 16;
    std::string head;
    std::string line;
    bool replaced = false;
    while (head.size() < header_limit && std::getline(in, line)) {
        head += line;
        head += '\n';
        const auto d0 = head.find("$date");
        const auto d1 = d0 == std::string::npos ? d0 : head.find("$end", d0);
        if (d1 != std::string::npos) {
            head.replace(d0, d1 + 4 - d0, "$date\n     (omitted: sehdr outputs are reproducible)\n$end");
            replaced = true;
            break;
        }
        if (line.find("$enddefinitions") != std::string::npos) break;
    }
    (void)replaced;
    o << head;
    std::vector<char> buf(1 << 20);
    while (in.read(buf.data(), std::streamsize(buf.size())) || in.gcount() > 0) o.write(buf.data(), in.gcount());
    if (in.bad()) throw std::runtime_error(fmt::format("cannot read {}", raw.string()));
    o.close();
    if (!o) throw std::runtime_error(fmt::format("cannot write {} (disk full?)", out.string()));
}

cv::Mat codes_to_8bit(const cv::Mat& codes, int bits)
{
    cv::Mat out;
    if (bits == 8) return codes.clone();
    codes.convertTo(out, CV_8U, 255.0 / double((1 << bits) - 1));
    return out;
}

const char* RunOutputs::csv_header()
{
    return "frame,t_adj_s,sat_pixels,corr,tuner_phase,mean_code,tuner_event,next_t_adj_s,t_prev_s,prev_sat,"
           "prev_corr,capture_start_s,capture_end_s,host_arrival_s,t_adj_written_s,energy_j";
}

RunOutputs::RunOutputs(OutputDir& dir, const FullConfig& cfg, const config::Registry& reg)
    : dir_(dir), cfg_(cfg), reg_(reg)
{
    csv_.open(dir_.path("frames.csv"));
    csv_ << csv_header() << "\n";
    if (!csv_) throw std::runtime_error("cannot write frames.csv");
}

std::filesystem::path RunOutputs::vcd_raw_path() const { return dir_.path(".trace-raw.vcd"); }

void RunOutputs::stage_vcd(const std::string& final_path)
{
    vcd_staged_ = dir_.stage_file(final_path, "output.vcd (--vcd)");
    if (cfg_.core.output.fst)
        fst_staged_ = dir_.stage_file(std::filesystem::path(final_path).replace_extension(".fst"), "output.fst");
}

void RunOutputs::analog_frame(const sc::AnalogFrame& a)
{
    energy::FrameActivity act;
    act.width = cfg_.core.array.width;
    act.height = cfg_.core.array.height;
    act.adc_bits = cfg_.core.adc.bits;
    act.pulses = a.activity.pulses;
    act.sharing_loss_j = a.activity.sharing_loss_j;
    act.buffer_toggles = a.activity.buffer_toggles;
    act.reset_charge_c = a.activity.reset_charge_c;
    act.v_reset_v = cfg_.core.pixel.v_reset_v;
    act.conversions = std::int64_t(act.width) * act.height;
    act.readout_bytes = act.conversions * (act.adc_bits <= 8 ? 1 : 2);
    act.host_bytes = act.readout_bytes;
    energy_[a.frame] = energy::frame_energy(act, cfg_.energy);
    if (!cfg_.core.output.dump_analog) return;
    const std::string stem = fmt::format("analog/frame_{:04d}", a.frame);
    cv::Mat f;
    a.vpx_v.convertTo(f, CV_32F);
    write_image(dir_.path(stem + "_vpx.exr"), f);
    if (!a.planes.va_v.empty()) {
        a.planes.va_v.convertTo(f, CV_32F);
        write_image(dir_.path(stem + "_va.exr"), f);
    }
    // Real integration time: the buffer delay adds d to every pixel.
    const cv::Mat_<double>& t = a.planes.tint_s.empty() ? a.planes.q_s : a.planes.tint_s;
    cv::Mat_<double> tint = t + a.buffer_delay_s;
    tint.convertTo(f, CV_32F);
    write_image(dir_.path(stem + "_tint.exr"), f);
    if (!a.vpx_bound_v.empty()) {
        a.vpx_bound_v.convertTo(f, CV_32F);
        write_image(dir_.path(stem + "_vpx_bound.exr"), f);
    }
}

void RunOutputs::frame(const sc::TunedFrame& t, const cv::Mat& codes)
{
    const auto& d = t.decision;
    csv_ << t.info.frame << ',' << csv_real(double(t.info.t_adj_ps) / 1e12) << ',' << t.metrics.sat_pixels << ','
         << csv_real(t.metrics.corr) << ',' << tuner::name(d.phase) << ',' << csv_real(t.mean_code) << ',' << d.event
         << ',' << csv_real(d.next_t_adj_s) << ',' << csv_real(d.t_prev_s) << ',' << d.prev_sat << ','
         << csv_real(d.prev_corr) << ',' << csv_real(t.info.capture_start.to_seconds()) << ','
         << csv_real(t.info.capture_end.to_seconds()) << ',' << csv_real(t.arrived.to_seconds()) << ','
         << csv_real(t.t_adj_written.to_seconds()) << ',';
    const auto e = energy_.find(t.info.frame);
    const double ej = e == energy_.end() ? std::nan("") : e->second.total_j();
    if (e != energy_.end()) {
        last_breakdown_ = e->second;
        energy_.erase(e);
    }
    csv_ << csv_real(ej) << "\n";
    energy_per_frame_j_.push_back(ej);
    if (!csv_) throw std::runtime_error("cannot write frames.csv");
    const int every = cfg_.core.output.png_every;
    if (every > 0 && t.info.frame % every == 0) {
        write_image(dir_.path(fmt::format("frame_{:04d}.png", t.info.frame)), codes_to_8bit(codes, cfg_.core.adc.bits));
        if (cfg_.core.adc.bits > 8) {
            // The 8-bit picture rescales; the raw codes keep every ADC level.
            cv::Mat raw;
            codes.convertTo(raw, CV_16U);
            write_image(dir_.path(fmt::format("frame_{:04d}_raw.png", t.info.frame)), raw);
        }
    }
    t_adj_s_per_frame_.push_back(double(t.info.t_adj_ps) / 1e12);
    last_.info = t.info;
    last_.decision = t.decision;
}

void RunOutputs::finish(const sehdr_system& top, const stimuli::StimulusSource& source, double sim_s, double wall_s,
                        bool have_vcd)
{
    csv_.close();
    if (!csv_) throw std::runtime_error("cannot write frames.csv");
    if (have_vcd) {
        copy_vcd_normalised(vcd_raw_path(), vcd_staged_);
        std::filesystem::remove(vcd_raw_path());
    }
    if (have_vcd && cfg_.core.output.fst) {
        // FST loads long runs in GTKWave without parsing the whole VCD.
        SpawnOptions opt;
        opt.stdout_file = opt.stderr_file = dir_.path("vcd2fst.log");
        const auto res = run_process({"vcd2fst", vcd_staged_.string(), fst_staged_.string()}, opt);
        if (!res.ok())
            throw std::runtime_error(fmt::format("vcd2fst failed converting {} ({}; see vcd2fst.log)",
                                                 cfg_.core.output.vcd, res.describe()));
        std::filesystem::remove(dir_.path("vcd2fst.log"));
    }

    nlohmann::json j;
    j["sehdr_version"] = SEHDR_VERSION;
    j["versions"] = {{"systemc", sc_core::sc_version()}, {"opencv", CV_VERSION}};
    j["config"] = reg_.to_json();
    j["scene"] = {{"describe", source.describe()},
                  {"span_db_frame0", stimuli::span_db(source.frame(0, cfg_.core.sequencer.t_max_s).photocurrent_a)}};
    nlohmann::json probes = nlohmann::json::array();
    for (const auto& p : top.chip.probes()) probes.push_back({{"name", p.name}, {"x", p.x}, {"y", p.y}});
    j["probes"] = probes;
    {
        // The area the pixel architecture gives its large photodiodes (docs/models/pixel_architectures.md,
        // "Area"), for every k, so that a run of the paper's pixel (k = 1) shows the figure sharing is
        // measured against.
        const pixel::AreaInputs ai = area_inputs(cfg_);
        const auto& arch = top.chip.array.architecture();
        nlohmann::json pa = {{"architecture", arch.name()}, {"va_share", ai.va_share}};
        try {
            const auto a = pixel::estimate_area(ai);
            pa["fill_factor_unshared"] = a.fill_factor_unshared;
            pa["fill_factor_shared"] = a.fill_factor_shared;
            pa["freed_per_pixel_m2"] = a.freed_per_pixel_m2;
            pa["per_node_m2"] = a.per_node_m2;
        } catch (const std::invalid_argument& e) {
            // Only the paper's pixel gets here (validation refuses k > 1 when the pixel does not
            // fit): its fill factor is the configured one, nothing is freed.
            pa["fill_factor_unshared"] = ai.fill_factor;
            pa["fill_factor_shared"] = ai.fill_factor;
            pa["note"] = e.what();
        }
        pa["nodes"] = arch.node_width() * arch.node_height();
        j["pixel_area"] = pa;
    }
    nlohmann::json seq = nlohmann::json::array();
    for (const double t : t_adj_s_per_frame_) seq.push_back(t);
    j["t_adj_s_per_frame"] = seq;
    if (!t_adj_s_per_frame_.empty()) {
        const auto& d = last_.decision;
        j["final_tuner_state"] = {
            {"policy", tuner::name(cfg_.tuner.policy)},
            {"phase", tuner::name(d.phase)},
            {"event", d.event},
            {"next_t_adj_s", d.next_t_adj_s},
            {"t_prev_s", d.t_prev_s},
            {"prev_sat", d.prev_sat},
            {"prev_corr", std::isfinite(d.prev_corr) ? nlohmann::json(d.prev_corr) : nlohmann::json("-inf")}};
    }
    j["energy_j_per_frame"] = energy_per_frame_j_;
    double etot = 0;
    for (double e : energy_per_frame_j_) etot += std::isfinite(e) ? e : 0.0;
    j["energy_j"] = {{"total", etot},
                     {"per_frame_mean", energy_per_frame_j_.empty() ? 0.0 : etot / double(energy_per_frame_j_.size())},
                     {"last_frame", energy_per_frame_j_.empty() ? 0.0 : energy_per_frame_j_.back()},
                     {"last_frame_breakdown",
                      {{"gl_en_gate", last_breakdown_.gl_en_gate_j},
                       {"charge_sharing", last_breakdown_.charge_sharing_j},
                       {"buffers", last_breakdown_.buffers_j},
                       {"reset", last_breakdown_.reset_j},
                       {"adc", last_breakdown_.adc_j},
                       {"readout", last_breakdown_.readout_j},
                       {"host_link", last_breakdown_.host_link_j}}},
                     {"model", "docs/models/energy.md; coefficients under config.energy"}};
    j["frames"] = t_adj_s_per_frame_.size();
    j["simulated_time_s"] = sim_s;
    j["kernel_passes"] = top.chip.array.passes_run();
    j["gl_en_pulses"] = top.chip.switches.pulses();
    j["register_writes"] = top.host.register_writes();
    if (const auto* os = top.chip.switches.model().open_stats()) {
        // switches.r_off finite (docs/models/switch_off_leakage.md): the solver's bounds of the last
        // integration; |ΔVpx| <= I_px * q_error / C_px per pixel (q_error of its node).
        const cv::Mat_<double>& vb = top.chip.array.vpx_bound();
        const double lsb_v =
            kernels::AdcParams{cfg_.core.adc.bits, cfg_.core.adc.v_dark_v, cfg_.core.adc.v_sat_v}.lsb_v();
        nlohmann::json last = nlohmann::json::object();
        last["substeps"] = os->substeps;
        last["va_bound_v"] = os->va_bound_v;
        last["max_q_error_s"] = os->max_q_error_s;
        last.update(vpx_bound_summary(vb, lsb_v, std::int64_t(cfg_.core.array.width) * cfg_.core.array.height));
        last["clipped_charge_c"] = os->clipped_charge_c;
        // The bounds are certified but can be vacuous on HDR scenes (first order where nodes reach
        // the rail, the whole window where a buffer grazes its threshold): say so next to them,
        // how many pixels they do certify, and how to measure the actual error.
        last["note"] = "va_bound_v, max_q_error_s and max_vpx_bound_v are certified worst-case bounds, "
                       "on HDR scenes often far above the actual error (they can exceed the pixel swing); "
                       "pixels_below_1_lsb counts the pixels whose noise-free code they certify to within "
                       "1 LSB of the exact network's; to measure the actual error, rerun with a smaller "
                       "switches.r_off_step and compare (docs/models/switch_off_leakage.md, section 3)";
        nlohmann::json ol = nlohmann::json::object();
        ol["r_off_ohm"] = os->r_off_ohm;
        ol["temperature_k"] = cfg_.noise.noise.temperature_k;
        ol["last_integration"] = last;
        // Probes between pulses (docs/models/switch_off_leakage.md, section 4): stretches whose end the
        // sequencer announced follow the solver's own trajectory; the others follow the probe's own ramp
        // between two passes.
        const auto& ac = top.chip.array.open_ahead_counts();
        ol["probe_stretches"] = {{"exact", ac.exact},
                                 {"undone", ac.undone},
                                 {"unannounced", ac.unannounced},
                                 {"note", "GL_EN-low stretches with probes, whole run: exact = probes on the solver's "
                                          "trajectory; undone / unannounced = probes on their own ramp between "
                                          "passes (exact at every pass)"}};
        j["off_leakage"] = ol;
    }
    // Wall-clock figures vary run to run; everything else in the outputs is reproducible.
    j["timing"] = {{"wall_s", wall_s},
                   {"frames_per_wall_s", double(t_adj_s_per_frame_.size()) / wall_s},
                   {"note", "wall-clock: the only non-reproducible entries of the outputs"}};
    for (const auto& [phase, t] : phase_wall_s) j["timing"][phase] = t;
    const auto write_summary = [&] {
        std::ofstream f(dir_.path("summary.json"));
        f << j.dump(2) << "\n";
        if (!f) throw std::runtime_error("cannot write summary.json");
    };
    j["plots"] = "off (output.plots = false)";
    write_summary();                      // the plot script reads it
    if (!cfg_.core.output.plots) return;  // complete: written once (a lean sweep point)
    const std::string script = std::string(SEHDR_SOURCE_DIR) + "/scripts/plot_run.py";
    SpawnOptions opt;
    opt.stdout_file = opt.stderr_file = dir_.path("plots.log");
    const auto res = run_process({"/usr/bin/python3", script, dir_.path("frames.csv").parent_path().string()}, opt);
    if (!res.ok()) {
        // The plots are part of the run's outputs: without them the run failed.
        std::string last;
        std::ifstream log(*opt.stderr_file);
        for (std::string l; std::getline(log, l);)
            if (!l.empty()) last = l;
        throw std::runtime_error(fmt::format("plot script {} failed ({}){}{}", script,
                                             res.started ? res.describe() : res.error, last.empty() ? "" : ": ", last));
    }
    j["plots"] = "rendered: index.md, plots/*.png";
    write_summary();
}

}  // namespace sehdr::app
