#include "app/sehdr_system.hpp"

#include "app/startup_cache.hpp"

#include "kernels/closed_form.hpp"
#include "kernels/frame_effects.hpp"
#include "kernels/pixel_model.hpp"
#include "noise/noise_config.hpp"
#include "noise/noise_model.hpp"
#include "pixel/pixel_architecture.hpp"
#include "rc/charge_injection.hpp"
#include "rc/mismatch_redistributor.hpp"
#include "rc/rc_config.hpp"
#include "sc/column_adc.hpp"
#include "sc/fpga_register_bank.hpp"
#include "sc/photodiode_array.hpp"
#include "sc/switch_network.hpp"
#include "switches/switch_factory.hpp"
#include "tuner/criterion.hpp"
#include "tuner/metrics_engine.hpp"
#include "tuner/policy.hpp"
#include "tuner/tuner_config.hpp"

#include <fmt/format.h>
#include <opencv2/core.hpp>
#include <tlm_utils/simple_initiator_socket.h>
#include <tlm_utils/simple_target_socket.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <initializer_list>
#include <limits>
#include <memory>
#include <numeric>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace sehdr::app {

namespace {
std::uint64_t to_ps(double s) { return std::uint64_t(std::llround(s * 1e9)) * 1000u; }

std::unique_ptr<tuner::Policy> policy_for(const FullConfig& c)
{
    return tuner::make_policy(c.tuner, std::int64_t(c.core.array.width) * c.core.array.height, c.core.sequencer.t_max_s,
                              c.core.sequencer.t_adj_s);
}
}  // namespace

fpga::FrameSettings frame_settings_from(const config::CoreConfig& c)
{
    fpga::FrameSettings s;
    s.t_adj_ps = to_ps(c.sequencer.t_adj_s);
    s.t_max_ps = to_ps(c.sequencer.t_max_s);
    s.pulse_width_ps = to_ps(c.switches.pulse_width_s);
    s.frame_period_ps = to_ps(c.sequencer.frame_period_s);
    s.linear_test_mode = c.sequencer.linear_test_mode;
    return s;
}

sehdr_system::sehdr_system(sc_core::sc_module_name nm, const FullConfig& cfg, const stimuli::StimulusSource& source)
    : sc_core::sc_module(nm),
      rst("RST"),
      gl_en("GL_EN"),
      read("READ"),
      frame_irq("FRAME_IRQ"),
      linear_mode("LINEAR_MODE"),
      t_max_ps("T_MAX_PS"),
      fpga("fpga", frame_settings_from(cfg.core), cfg.core.array.width, cfg.core.array.height, cfg.core.adc.bits,
           sc_core::sc_time(cfg.core.sequencer.t_reset_s, sc_core::SC_SEC),
           sc_core::sc_time(cfg.core.sequencer.t_row_s, sc_core::SC_SEC)),
      chip("chip", cfg.core, source),
      host("host",
           std::make_unique<tuner::MetricsEngine>(cfg.core.adc.bits, cfg.tuner.histogram_bins,
                                                  tuner::make_criterion(cfg.tuner.criterion),
                                                  cfg.tuner.histogram_threads),
           policy_for(cfg)),
      cfg_(cfg)
{
    fpga.rst(rst);
    fpga.gl_en(gl_en);
    fpga.read(read);
    fpga.frame_irq(frame_irq);
    fpga.t_max_ps(t_max_ps);
    fpga.linear_mode(linear_mode);
    chip.rst(rst);
    chip.gl_en(gl_en);
    chip.read(read);
    chip.t_max_ps(t_max_ps);
    chip.linear_mode(linear_mode);
    host.frame_irq(frame_irq);
    chip.adc.socket.bind(fpga.pixels);
    fpga.host.bind(host.frames);
    host.regs.bind(fpga.regs);

    fpga.link.latency_ps = to_ps(cfg.host.link_latency_s);
    fpga.link.bandwidth_bytes_per_s = cfg.host.link_bandwidth_bps;
    host.link_latency = sc_core::sc_time(cfg.host.link_latency_s, sc_core::SC_SEC);
    host.compute_time = sc_core::sc_time(cfg.host.compute_time_s, sc_core::SC_SEC);

    // The C_a mismatch plane (mismatch.c_a_sigma_rel, mismatch.rc_seed), made once on the pixel
    // architecture's node grid: the RC solver, charge injection and the noise model (the array's
    // weighted mean) all use it.
    const auto& arch = chip.array.architecture();
    const int node_w = arch.node_width(), node_h = arch.node_height();
    const bool c_a_mismatch = cfg.core.effects.mismatch_enabled && cfg.rc.mismatch.c_a_sigma_rel > 0;
    cv::Mat_<double> c_a_plane;
    if (c_a_mismatch)
        c_a_plane = rc::make_c_a_plane(node_w, node_h, cfg.core.pixel.c_a_f, cfg.rc.mismatch.c_a_sigma_rel,
                                       cfg.rc.mismatch.seed);
    {
        // Finite switches, their mismatch and charge injection (docs/models/switch_network_rc.md).
        // Everything on the Va nodes lives on the pixel architecture's node grid.
        switches::NodeGrid grid{node_w, node_h, cfg.core.pixel.c_a_f, c_a_plane, cfg.core.pixel.va_floor_v};
        chip.switches.set_model(switches::make_switch_model(
            cfg.core.switches.model, grid, cfg.rc, cfg.core.effects.mismatch_enabled, cfg.noise.noise.temperature_k));
        const auto& ci = cfg.rc.charge_injection;
        if (ci.enabled) {
            const rc::ChargeInjectionParams p{ci.q_per_switch_c, ci.sigma_c, ci.seed};
            chip.array.switch_open_dv_v = c_a_mismatch
                                              ? rc::charge_injection_dv(c_a_plane, p)
                                              : rc::charge_injection_dv(node_w, node_h, cfg.core.pixel.c_a_f, p);
        }
    }
    if (cfg.core.effects.noise_enabled || cfg.core.effects.mismatch_enabled) {
        // Noise and mismatch (models/noise); C_a mismatch shares the rc area's keys and plane.
        auto nm = std::make_shared<noise::NoiseModel>(cfg.core, cfg.noise, c_a_plane, node_w, node_h);
        chip.effects_for_frame = [nm](std::int64_t frame) { return nm->frame(frame); };
    }
    chip.open_stretch_end = [this](const sc_core::sc_time& now) { return fpga.open_stretch_end(now); };
    chip.rc_transient_samples = chip.switches.finite() ? cfg.core.output.vcd_rc_samples : 0;
    if (cfg.core.output.vcd_samples_per_frame > 0)
        chip.vcd_sample_period_s = cfg.core.sequencer.t_max_s / cfg.core.output.vcd_samples_per_frame;
}

void sehdr_system::add_default_probes(const stimuli::StimulusSource& source, double t_max_s)
{
    if (!cfg_.core.output.probes.empty()) {
        for (const auto& p : cfg_.core.output.probes) chip.add_probe(p.name, p.x, p.y);
        return;
    }
    // Dark, mid and bright pixels as the paper's Figs. 2 and 3 show them,
    // chosen from the exact integration times of frame 0 (closed form, ideal
    // pixels) under global adaptation (T_adj = 0) and under a tuned T_adj:
    //  - dark: two stops or more below the mean (else below it), the largest
    //    Vpx swing gained by extra integration time, I·(T_int,tuned − T_int,global)/C_px;
    //  - mid: the photocurrent closest to the mean (adequate under both);
    //  - bright: the brightest pixel the tuned frame keeps below the top code,
    //    whose gain falls pulse by pulse (else the brightest pixel).
    // Ties go to the first pixel in raster order, so the choice is stable.
    // Above QVGA the choice is made on a regular subgrid of about QVGA size
    // (every s-th pixel, its own mean): two closed-form frames of a large array
    // would cost more start-up than a whole run of a few frames.
    const auto stim = source.frame(0, t_max_s);
    const cv::Mat_<double>& full = stim.photocurrent_a;
    const int s = std::max(1, int(std::ceil(std::sqrt(double(full.total()) / (320.0 * 240.0)))));
    cv::Mat_<double> I = full;
    if (s > 1) {
        I.create((full.rows + s - 1) / s, (full.cols + s - 1) / s);
        for (int y = 0; y < I.rows; ++y)
            for (int x = 0; x < I.cols; ++x) I(y, x) = full(y * s, x * s);
    }
    const auto t_tuned = default_probe_t_adj_s(cfg_);
    kernels::ClosedFormInput in;
    in.i_px_a = I;
    in.e = config::electrical_params(cfg_.core);
    in.e.hysteresis_v = 0;
    in.e.buffer_delay_s = 0;
    in.e.v_mid_v = config::uniform_threshold_v(cfg_.core);
    in.t_max_s = t_max_s;
    in.pulse_width_s = cfg_.core.switches.pulse_width_s;
    in.va_share = s == 1 ? cfg_.core.pixel.va_share : 1;  // blocks only on the full grid
    in.gain.clear();
    for (const auto& g : stim.gain) in.gain.emplace_back(g.t_start_s, g.gain);
    if (in.gain.empty() || in.gain.front().first > 0) in.gain.insert(in.gain.begin(), {0.0, 1.0});
    const double v_top = cfg_.core.adc.v_sat_v;  // Vpx at or below it reads the top code
    // The choice is a pure function of these inputs: a sweep's points share it
    // through the start-up cache (app/startup_cache.hpp).
    std::string key;
    const auto& cache = startup_cache();
    if (cache.enabled()) {
        const auto& e = in.e;
        static_assert(sizeof(kernels::ElectricalParams) == 9 * sizeof(double),
                      "a new ElectricalParams field belongs in the probe cache key");
        key = fmt::format(
            "default probes v1 plane={} step={} t_tuned={} t_max={} pulse={} v_top={} c_px={} e={},{},{},{},"
            "{},{},{},{},{} gain=",
            key_plane(I), s, key_real(t_tuned), key_real(in.t_max_s), key_real(in.pulse_width_s), key_real(v_top),
            key_real(cfg_.core.pixel.c_px_f), key_real(e.v_reset_v), key_real(e.v_mid_v), key_real(e.va_floor_v),
            key_real(e.vpx_floor_v), key_real(e.c_px_f), key_real(e.c_a_f), key_real(e.m), key_real(e.hysteresis_v),
            key_real(e.buffer_delay_s));
        for (const auto& [t, g] : in.gain) key += key_real(t) + ":" + key_real(g) + ";";
        if (const auto hit = cache.get(key)) {
            std::istringstream ss(*hit);
            int d = -1, m = -1, b = -1;
            if (ss >> d >> m >> b && d >= 0 && m >= 0 && b >= 0 && std::max({d, m, b}) < int(I.total())) {
                for (const auto& [name, i] : {std::pair<const char*, int>{"dark", d}, {"mid", m}, {"bright", b}})
                    chip.add_probe(name, (i % I.cols) * s, (i / I.cols) * s);
                return;
            }
        }
    }
    in.t_adj_s = 0;
    const auto global = kernels::closed_form_frame(in);
    in.t_adj_s = t_tuned;
    const auto tuned = kernels::closed_form_frame(in);
    const double mean = cv::mean(I)[0];
    int dark = -1, dark_any = 0, mid = 0, bright = -1, brightest = 0;
    double best_gain = -1, best_gain_any = -1, best_dist = std::numeric_limits<double>::infinity();
    const double* v = I[0];  // continuous plane
    for (int i = 0; i < int(I.total()); ++i) {
        const int y = i / I.cols, x = i % I.cols;
        const double gain_v = v[i] * (tuned.tint_s(y, x) - global.tint_s(y, x)) / cfg_.core.pixel.c_px_f;
        if (v[i] < 0.25 * mean && gain_v > best_gain) best_gain = gain_v, dark = i;
        if (v[i] < mean && gain_v > best_gain_any) best_gain_any = gain_v, dark_any = i;
        if (std::abs(v[i] - mean) < best_dist) best_dist = std::abs(v[i] - mean), mid = i;
        if (v[i] > v[brightest]) brightest = i;
        if (v[i] > mean && tuned.vpx_v(y, x) > v_top && (bright < 0 || v[i] > v[bright])) bright = i;
    }
    if (dark < 0) dark = dark_any;
    if (bright < 0) bright = brightest;
    if (!key.empty()) cache.put(key, fmt::format("{} {} {}\n", dark, mid, bright));
    for (const auto& [name, i] : {std::pair<const char*, int>{"dark", dark}, {"mid", mid}, {"bright", bright}})
        chip.add_probe(name, (i % I.cols) * s, (i / I.cols) * s);
}

double default_probe_t_adj_s(const FullConfig& c)
{
    // The configured T_adj when it is tuned already, else seven flowchart steps
    // (the paper's first optimum: 7 x 0.8 ms = 5.6 ms), below T_max.
    const double t = c.core.sequencer.t_adj_s > 0 ? c.core.sequencer.t_adj_s : 7 * c.tuner.delta_t_adj_s;
    return std::min(t, 0.5 * c.core.sequencer.t_max_s);
}

void sehdr_system::trace(sc_core::sc_trace_file* tf) const
{
    sc_core::sc_trace(tf, rst, "RST");
    sc_core::sc_trace(tf, gl_en, "GL_EN");
    sc_core::sc_trace(tf, read, "READ");
    sc_core::sc_trace(tf, frame_irq, "FRAME_IRQ");
    fpga.trace(tf);
    chip.trace(tf);
    host.trace(tf);
}

}  // namespace sehdr::app
