#include "app/spice_command.hpp"

#include "app/exit_codes.hpp"
#include "app/full_config.hpp"
#include "app/output_dir.hpp"
#include "app/run_command.hpp"
#include "app/sehdr_system.hpp"
#include "app/spice_netlist.hpp"
#include "app/spice_raw.hpp"
#include "app/spice_runner.hpp"
#include "app/subprocess.hpp"
#include "config/name_table.hpp"
#include "config/param_registry.hpp"
#include "config/sim_config.hpp"
#include "kernels/interval_update.hpp"
#include "noise/noise_config.hpp"
#include "rc/mismatch_redistributor.hpp"
#include "rc/rc_config.hpp"
#include "sc/photodiode_array.hpp"
#include "sc/sensor_chip.hpp"
#include "stimuli/scene_config.hpp"
#include "stimuli/sequence_spec.hpp"
#include "stimuli/stimulus.hpp"
#include "switches/switch_kind.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <fstream>
#include <functional>
#include <initializer_list>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <utility>

#include <opencv2/core.hpp>
#include <sys/resource.h>
#include <systemc>

#ifndef SEHDR_SOURCE_DIR
#define SEHDR_SOURCE_DIR "."
#endif

namespace sehdr::app {

namespace {

constexpr const char* kRawName = "spice.raw";
constexpr int kOutPointsPerFrame = 2000;

struct WindowRect {
    int x, y, w, h;
};

WindowRect parse_window(const std::string& s, int array_w, int array_h)
{
    WindowRect r{};
    char c1 = 0, c2 = 0, c3 = 0;
    std::istringstream in(s);
    std::string rest;
    if (!(in >> r.x >> c1 >> r.y >> c2 >> r.w >> c3 >> r.h) || c1 != ',' || c2 != ',' || c3 != ',' || (in >> rest))
        throw config::ConfigError(fmt::format("--window '{}': expected X,Y,W,H (integers, pixels)", s));
    if (r.x < 0 || r.y < 0 || r.w < 1 || r.h < 1)
        throw config::ConfigError(fmt::format("--window '{}': X and Y must be >= 0, W and H >= 1", s));
    if (r.x + r.w > array_w || r.y + r.h > array_h)
        throw config::ConfigError(fmt::format(
            "--window '{}' does not fit in the {}x{} array (array.width, array.height)", s, array_w, array_h));
    // ngspice's cost grows with the pixel count (about 1.5 s per pixel and 100 ms frame here).
    if (std::int64_t(r.w) * r.h > 4096)
        throw config::ConfigError(fmt::format("--window '{}': {} pixels; at most 4096 (64x64) are simulated in ngspice",
                                              s, std::int64_t(r.w) * r.h));
    return r;
}

// The window of a source, as an array of its own.
class WindowSource : public stimuli::StimulusSource {
public:
    WindowSource(const stimuli::StimulusSource& full, WindowRect r) : full_(full), r_(r) {}
    int width() const override { return r_.w; }
    int height() const override { return r_.h; }
    stimuli::FrameStimulus frame(int index, double t_max_s) const override
    {
        auto f = full_.frame(index, t_max_s);
        f.photocurrent_a = f.photocurrent_a(cv::Rect(r_.x, r_.y, r_.w, r_.h)).clone();
        return f;
    }
    std::string describe() const override
    {
        return fmt::format("{}x{} window at ({}, {}) of {}", r_.w, r_.h, r_.x, r_.y, full_.describe());
    }

private:
    const stimuli::StimulusSource& full_;
    WindowRect r_;
};

// Records the control lines as the sequencer drives them, and samples the
// probed pixels for the overlay plot.
struct ProbeSample {
    double t_s;
    std::string name;
    double va_v, vpx_v;
    bool buf;
};

// One buffer transition of a window pixel (model: the probe's buffer output).
struct BufferEvent {
    std::uint64_t t_ps;
    bool on;
};

class spice_recorder : public sc_core::sc_module {
public:
    sc_core::sc_in<bool> rst, gl_en;
    ControlEdges rst_edges, gl_edges;
    std::vector<ProbeSample> samples;
    std::vector<std::vector<BufferEvent>> events;  // per event probe (raster order of the window)

    SC_HAS_PROCESS(spice_recorder);
    // Probes [0, shown) are sampled for the overlay; probes [shown, shown + n_events) are one per
    // window pixel, whose buffer transitions are recorded.
    spice_recorder(sc_core::sc_module_name nm, const sc::sensor_chip& chip, double sample_period_s, std::size_t shown,
                   std::size_t n_events)
        : sc_core::sc_module(nm),
          rst("rst"),
          gl_en("gl_en"),
          events(n_events),
          chip_(chip),
          period_(sample_period_s),
          shown_(shown)
    {
        SC_METHOD(on_rst);
        sensitive << rst;
        dont_initialize();
        SC_METHOD(on_gl);
        sensitive << gl_en;
        dont_initialize();
        SC_METHOD(on_buffers);
        for (std::size_t i = 0; i < n_events; ++i) sensitive << chip.probe_buffer(shown + i);
        dont_initialize();
        SC_THREAD(sampler);
    }

private:
    static std::uint64_t now_ps() { return sc_core::sc_time_stamp().value(); }  // resolution is 1 ps
    void on_rst() { rst_edges.edges.emplace_back(now_ps(), rst.read()); }
    void on_gl() { gl_edges.edges.emplace_back(now_ps(), gl_en.read()); }
    void on_buffers()
    {
        for (std::size_t i = 0; i < events.size(); ++i) {
            const auto& b = chip_.probe_buffer(shown_ + i);
            if (b.event()) events[i].push_back({now_ps(), b.read()});
        }
    }
    void sampler()
    {
        const sc_core::sc_time period(period_, sc_core::SC_SEC);
        for (;;) {
            // Two deltas after the chip's own display sample: its signals are updated.
            sc_core::wait(period);
            sc_core::wait(sc_core::SC_ZERO_TIME);
            sc_core::wait(sc_core::SC_ZERO_TIME);
            const double t = sc_core::sc_time_stamp().to_seconds();
            const auto all = chip_.probes();
            for (std::size_t i = 0; i < std::min(shown_, all.size()); ++i)
                samples.push_back({t, all[i].name, all[i].va_v, all[i].vpx_v, all[i].buffer_on});
        }
    }
    const sc::sensor_chip& chip_;
    double period_;
    std::size_t shown_;
};

double self_cpu_s()
{
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

struct ModelResult {
    double wall_s = 0, cpu_s = 0;
    double t_stop_s = 0;
    std::vector<double> frame_ends_s;
    cv::Mat_<double> vpx, va, tint, i_px, i_a, c_a, vth;
    ControlEdges rst, gl;
    std::vector<ProbeSample> samples;
    std::vector<std::vector<BufferEvent>> events;  // per window pixel, raster order
    std::vector<sc::sensor_chip::ProbeView> probes;
};

ModelResult simulate_model(const FullConfig& cfg, const stimuli::StimulusSource& source, int frames)
{
    const auto t0 = std::chrono::steady_clock::now();
    const double cpu0 = self_cpu_s();
    ModelResult m;
    sehdr_system top("sehdr", cfg, source);
    top.chip.keep_va_plane = true;
    top.add_default_probes(source, cfg.core.sequencer.t_max_s);
    const std::size_t shown = top.chip.probes().size();
    const int w = cfg.core.array.width, h = cfg.core.array.height;
    // One more probe per pixel: probes mirror the plane pass exactly and their buffer outputs
    // switch at the exact crossing times (1 ps), so they time every pixel's transitions.
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) top.chip.add_probe(fmt::format("ev_{}_{}", x, y), x, y);
    const double sample_s = cfg.core.sequencer.t_max_s / kOutPointsPerFrame;
    top.chip.vcd_sample_period_s = sample_s;
    spice_recorder rec("spice_recorder", top.chip, sample_s, shown, std::size_t(w) * std::size_t(h));
    rec.rst(top.rst);
    rec.gl_en(top.gl_en);
    int done = 0;
    top.chip.on_analog_frame = [&](const sc::AnalogFrame& a) {
        const double t = sc_core::sc_time_stamp().to_seconds();
        m.frame_ends_s.push_back(t);
        if (++done < frames) return;
        m.t_stop_s = t;
        const auto& pl = a.planes;
        m.vpx = a.vpx_v.clone();
        m.va = pl.va_v.clone();
        m.tint = (pl.tint_s.empty() ? pl.q_s : pl.tint_s) + a.buffer_delay_s;
        m.i_px.create(h, w);
        m.i_a.create(h, w);
        m.c_a.create(h, w);
        m.vth.create(h, w);
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                const double ca = pl.c_a_f.empty() ? cfg.core.pixel.c_a_f : pl.c_a_f(y, x);
                m.c_a(y, x) = ca;
                m.i_px(y, x) = top.chip.array.slew_px(x, y) * cfg.core.pixel.c_px_f;
                m.i_a(y, x) = top.chip.array.slew_a(x, y) * ca;
                m.vth(y, x) = top.chip.array.threshold_v(x, y);
            }
        sc_core::sc_stop();
    };
    const double limit_s = (frames + 2) * 4.2 + 1.0;  // frame period is at most 4.2 s
    sc_core::sc_start(sc_core::sc_time(limit_s, sc_core::SC_SEC));
    if (done < frames) throw std::runtime_error(fmt::format("the model integrated {} of {} frames", done, frames));
    if (m.va.empty()) throw std::runtime_error("the model kept no Va plane");
    m.rst = rec.rst_edges;
    m.gl = rec.gl_edges;
    m.samples = std::move(rec.samples);
    m.events = std::move(rec.events);
    m.probes = top.chip.probes();
    m.probes.resize(shown);
    m.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    m.cpu_s = self_cpu_s() - cpu0;
    return m;
}

// GL_EN on-resistance standing in for ideal switches (docs/models/spice.md):
//  - complete redistribution: the slowest mode of the window decays by e^-40 within one pulse;
//  - one node: while the switches are closed, photocurrent differences spread the nodes by about
//    I*R_on; keep that below 1 uV for the brightest pixel, so that buffers see the common voltage;
//  - between 100 Ohm and 10 kOhm (below, the network is stiff for no gain).
double ideal_r_on(int w, int h, double c_a_max_f, double i_a_max_a, double pulse_s)
{
    const int n = std::max(w, h);
    const double lam = n > 1 ? 4.0 * std::pow(std::sin(M_PI / (2.0 * n)), 2) : 1.0;
    double r = std::min(10e3, pulse_s * lam / (40.0 * c_a_max_f));
    if (i_a_max_a > 0) r = std::min(r, 1e-6 / i_a_max_a);
    return std::max(r, 100.0);
}

void write_plane_csv(const std::filesystem::path& p, const cv::Mat_<double>& m)
{
    std::ofstream f(p);
    for (int y = 0; y < m.rows; ++y)
        for (int x = 0; x < m.cols; ++x) f << fmt::format("{:.17g}", m(y, x)) << (x + 1 < m.cols ? "," : "\n");
    if (!f) throw std::runtime_error(fmt::format("cannot write {}", p.string()));
}

void write_final_csv(const std::filesystem::path& p, const cv::Mat_<double>& vpx, const cv::Mat_<double>& va,
                     const cv::Mat_<double>& tint)
{
    std::ofstream f(p);
    f << "x,y,vpx,va,t_int_s\n";
    for (int y = 0; y < vpx.rows; ++y)
        for (int x = 0; x < vpx.cols; ++x)
            f << fmt::format("{},{},{:.17g},{:.17g},{:.17g}\n", x, y, vpx(y, x), va(y, x), tint(y, x));
    if (!f) throw std::runtime_error(fmt::format("cannot write {}", p.string()));
}

struct Diff {
    double max_abs = 0, rms = 0;
    int x = 0, y = 0;
};

Diff compare(const cv::Mat_<double>& a, const cv::Mat_<double>& b)
{
    Diff d;
    double s2 = 0;
    for (int y = 0; y < a.rows; ++y)
        for (int x = 0; x < a.cols; ++x) {
            const double e = std::fabs(a(y, x) - b(y, x));
            s2 += e * e;
            if (e > d.max_abs || std::isnan(e)) d = {std::isnan(e) ? INFINITY : e, 0, x, y};
        }
    d.rms = std::sqrt(s2 / double(a.total()));
    return d;
}

// Buffer transitions of one pixel in ngspice, from the output grid: each grid interval in which
// the buffer output `en` passes 1/2 holds one transition.  It is dated where Va passes the
// threshold of that direction inside the interval: Va is a ramp there, or two ramps meeting at a
// GL_EN falling edge (the left one extended from the previous interval).  At a jump (a rising
// edge of GL_EN or RST inside the interval: Va reaches the mean or Vrst within nanoseconds) it
// is dated at the edge.
std::vector<double> spice_transitions(const std::vector<double>& t, const std::vector<double>& en,
                                      const std::vector<double>& va, double fall_v, double rise_v,
                                      const std::vector<double>& jumps_s, const std::vector<double>& kinks_s,
                                      double edge_s, std::vector<bool>& on_after)
{
    std::vector<double> out;
    on_after.clear();
    const auto crossing = [](double t0, double v0, double t1, double v1, double v) {
        const double d = v0 - v1;
        const double f = d != 0 ? (v0 - v) / d : -1;
        return (f >= 0 && f <= 1) ? t0 + f * (t1 - t0) : NAN;
    };
    for (std::size_t k = 1; k < t.size(); ++k) {
        const bool a = en[k - 1] >= 0.5, b = en[k] >= 0.5;
        if (a == b) continue;
        const double v = b ? rise_v : fall_v;
        double tc = NAN;
        for (double te : jumps_s)
            if (te > t[k - 1] - edge_s && te <= t[k] + edge_s) tc = te;  // the ramp may start before t[k]
        for (double te : kinks_s)
            if (std::isnan(tc) && k >= 2 && te > t[k - 1] && te < t[k]) {
                const double v_te = va[k - 1] + (va[k - 1] - va[k - 2]) / (t[k - 1] - t[k - 2]) * (te - t[k - 1]);
                tc = crossing(t[k - 1], va[k - 1], te, v_te, v);
                if (std::isnan(tc)) tc = crossing(te, v_te, t[k], va[k], v);
            }
        if (std::isnan(tc)) tc = crossing(t[k - 1], va[k - 1], t[k], va[k], v);
        // Va does not pass the threshold in this interval: date the output's own crossing.
        if (std::isnan(tc)) tc = t[k - 1] + (en[k - 1] - 0.5) / (en[k - 1] - en[k]) * (t[k] - t[k - 1]);
        out.push_back(tc);
        on_after.push_back(b);
    }
    return out;
}

}  // namespace

int run_spice_command(const SpiceArgs& args)
{
    config::Registry reg;
    FullConfig cfg;
    std::unique_ptr<stimuli::StimulusSource> full;
    std::unique_ptr<WindowSource> win_src;
    std::unique_ptr<OutputDir> out;
    WindowRect win{};
    FullConfig wcfg;
    std::vector<std::string> notes;
    cv::Mat_<double> f0_window;  // the scene's photocurrents at the window (A)
    const int rc = report_failures([&] {
        register_all(reg, cfg);
        load_config_source(reg, args.config_file);
        for (const auto& s : args.sets) reg.set_assignment(s);
        {
            // The configured sensor's checks apply (its timeline is the netlist's: readout of all
            // rows included), except the host link's throughput: only the window is simulated, and
            // the link carries the window's frames; it is checked on the window below.
            FullConfig sensor = cfg;
            sensor.host.link_latency_s = 0;
            sensor.host.link_bandwidth_bps = INFINITY;
            validate_all(sensor);
        }
        apply_scenario_extras(cfg);
        if (args.window.empty()) throw config::ConfigError("--window X,Y,W,H is required");
        win = parse_window(args.window, cfg.core.array.width, cfg.core.array.height);
        if (args.frames < 1 || args.frames > 100)
            throw config::ConfigError(fmt::format("--frames {}: 1 to 100 frames", args.frames));
        if (!(args.max_step_s >= 0) || !std::isfinite(args.max_step_s))
            throw config::ConfigError(fmt::format("--max-step {}: must be >= 0 s (0 = automatic)", args.max_step_s));
        if (!(args.timeout_s > 0))
            throw config::ConfigError(fmt::format("--timeout {}: must be > 0 s", args.timeout_s));
        if (!args.cells.empty() && !std::ifstream(args.cells))
            throw config::ConfigError(fmt::format("--cells {}: cannot read the cell library", args.cells));
        // What the netlist does not represent is refused rather than silently dropped.
        if (cfg.rc.charge_injection.enabled)
            throw config::ConfigError(
                "switches.charge_injection.enabled = true: charge injection is not represented in the netlist");
        if (cfg.core.sequencer.linear_test_mode)
            throw config::ConfigError("sequencer.linear_test_mode = true: the netlist has no linear test mode");
        if (cfg.core.effects.noise_enabled) {
            // Dark currents stay (DC sources); temporal noise has no deterministic counterpart.
            auto& n = cfg.noise.noise;
            n.photon_shot = n.va_shot = n.reset_ktc = n.pulse_ktc = false;
            n.read_sigma_v = 0;
            notes.emplace_back("noise.enabled: temporal noise (photon_shot, va_shot, reset_ktc, pulse_ktc, read_sigma) "
                               "switched off in both simulations; dark currents kept");
        }
        if (cfg.scene.sequence.frame_period_s == 0)
            cfg.scene.sequence.frame_period_s = cfg.core.sequencer.frame_period_s;
        full = stimuli::make_stimulus(cfg.scene, cfg.core.array.width, cfg.core.array.height);
        win_src = std::make_unique<WindowSource>(*full, win);
        // The netlist's sources are DC: the window's light must not change over the simulated frames.
        const auto f0 = win_src->frame(0, cfg.core.sequencer.t_max_s);
        f0_window = f0.photocurrent_a.clone();
        for (int k = 0; k < args.frames; ++k) {
            const auto fk = k == 0 ? f0 : win_src->frame(k, cfg.core.sequencer.t_max_s);
            if (fk.gain.size() != 1 || fk.gain[0].gain != 1.0)
                throw config::ConfigError(fmt::format(
                    "frame {}: the illumination varies within the frame (sequence flicker): the netlist has DC "
                    "photocurrents",
                    k));
            if (cv::norm(fk.photocurrent_a, f0.photocurrent_a, cv::NORM_INF) != 0)
                throw config::ConfigError(fmt::format(
                    "frame {}: the window's photocurrents differ from frame 0 (scene sequence): choose --frames "
                    "before the change",
                    k));
        }
        wcfg = cfg;
        wcfg.core.array.width = win.w;
        wcfg.core.array.height = win.h;
        wcfg.core.output.vcd.clear();
        wcfg.core.output.plots = false;
        wcfg.core.run.frames = args.frames;
        wcfg.core.output.probes.clear();
        for (const auto& p : cfg.core.output.probes)
            if (p.x >= win.x && p.x < win.x + win.w && p.y >= win.y && p.y < win.y + win.h)
                wcfg.core.output.probes.push_back({p.name, p.x - win.x, p.y - win.y});
        try {
            validate_all(wcfg);
        } catch (const config::ConfigError& e) {
            throw config::ConfigError(fmt::format("the simulated {}x{} window: {}", win.w, win.h, e.what()));
        }
        out = std::make_unique<OutputDir>(args.out_dir);
        return -1;
    });
    if (rc >= 0) return rc;

    return report_failures([&] {
        const std::string what = fmt::format("the {}x{} window at ({}, {})", win.w, win.h, win.x, win.y);
        if (!args.quiet) std::cerr << fmt::format("sehdr spice: model of {} ...\n", what);
        ModelResult m = simulate_model(wcfg, *win_src, args.frames);

        // The netlist from the model's own per-pixel values and the sequencer's edges.
        SpiceWindow sw;
        sw.width = win.w;
        sw.height = win.h;
        sw.x0 = win.x;
        sw.y0 = win.y;
        sw.i_px_a = m.i_px;
        sw.i_a_a = m.i_a;
        sw.c_a_f = m.c_a;
        sw.vth_v = m.vth;
        sw.c_px_f = wcfg.core.pixel.c_px_f;
        sw.v_reset_v = wcfg.core.pixel.v_reset_v;
        sw.va_floor_v = wcfg.core.pixel.va_floor_v;
        sw.vpx_floor_v = wcfg.core.pixel.vpx_floor_v;
        sw.hysteresis_v = wcfg.core.buffers.hysteresis_v;
        sw.delay_s = wcfg.core.buffers.delay_s;
        sw.rst = m.rst;
        sw.gl_en = m.gl;
        sw.t_stop_s = m.t_stop_s;
        sw.frame_ends_s = m.frame_ends_s;
        // switches.r_off at noise.temperature: the same open-switch resistance as the model's.
        const double r_off = rc::effective_r_off_ohm(wcfg.rc.off, wcfg.noise.noise.temperature_k);
        if (std::isfinite(r_off)) sw.r_off_ohm = r_off;
        const double pulse_s =
            wcfg.core.sequencer.t_adj_s == 0 ? wcfg.core.sequencer.t_max_s : wcfg.core.switches.pulse_width_s;
        double c_a_max = 0;
        cv::minMaxLoc(m.c_a, nullptr, &c_a_max);
        nlohmann::json sw_json;
        const bool rc_model = wcfg.core.switches.model == switches::Kind::rc;
        double r_on = wcfg.rc.r_on_ohm;
        if (rc_model && wcfg.core.effects.mismatch_enabled) {
            const auto g = rc::make_conductances(win.w, win.h, wcfg.rc.r_on_ohm, wcfg.rc.mismatch.r_on_sigma_rel,
                                                 wcfg.rc.mismatch.seed);
            sw.r_right_ohm = cv::Mat_<double>(win.h, std::max(win.w - 1, 0));
            sw.r_down_ohm = cv::Mat_<double>(std::max(win.h - 1, 0), win.w);
            for (int y = 0; y < sw.r_right_ohm.rows; ++y)
                for (int x = 0; x < sw.r_right_ohm.cols; ++x) sw.r_right_ohm(y, x) = 1.0 / g.right_s(y, x);
            for (int y = 0; y < sw.r_down_ohm.rows; ++y)
                for (int x = 0; x < sw.r_down_ohm.cols; ++x) sw.r_down_ohm(y, x) = 1.0 / g.down_s(y, x);
            sw_json = {{"model", "rc"}, {"r_on_ohm", r_on}, {"r_on_sigma_rel", wcfg.rc.mismatch.r_on_sigma_rel}};
        } else {
            if (!rc_model) {
                double i_a_max = 0;
                cv::minMaxLoc(m.i_a, nullptr, &i_a_max);
                r_on = ideal_r_on(win.w, win.h, c_a_max, i_a_max, pulse_s);
            }
            sw.r_right_ohm = cv::Mat_<double>(win.h, std::max(win.w - 1, 0), r_on);
            sw.r_down_ohm = cv::Mat_<double>(std::max(win.h - 1, 0), win.w, r_on);
            const int n = std::max(win.w, win.h);
            const double lam = n > 1 ? 4.0 * std::pow(std::sin(M_PI / (2.0 * n)), 2) : 1.0;
            const double tau_slow = r_on * c_a_max / lam;
            sw_json = {{"model", switches::name(wcfg.core.switches.model)},
                       {"r_on_ohm", r_on},
                       {"slowest_mode_tau_s", tau_slow},
                       {"residual_after_pulse", std::exp(-pulse_s / tau_slow)}};
            if (!rc_model)
                sw_json["note"] =
                    "ideal switches stand in as R_on = the largest of 100 Ohm and min(10 kOhm, 1 uV / brightest "
                    "I_a, value whose slowest mode decays by e^-40 within the pulse)";
        }

        SpiceNumerics num;
        const double t_adj = wcfg.core.sequencer.t_adj_s, t_max = wcfg.core.sequencer.t_max_s;
        const bool pulses = t_adj > 0 && t_adj < t_max;
        num.max_step_s = args.max_step_s > 0
                             ? args.max_step_s
                             : std::min(t_max / 1000.0, pulses ? wcfg.core.switches.pulse_width_s / 2 : INFINITY);
        // ngspice's interpolated output drops grid points when one step spans several of them
        // (ngspice 39): the output grid is at least twice the maximum step.
        num.out_step_s = std::max(m.t_stop_s / (double(kOutPointsPerFrame) * args.frames), 2.0 * num.max_step_s);
        num.edge_s =
            std::min(num.edge_s, 0.01 * std::min(wcfg.core.switches.pulse_width_s, wcfg.core.sequencer.t_reset_s));

        const std::string cells_name = "sehdr_cells.lib";
        {
            std::ofstream f(out->path(cells_name));
            f << cell_library(num);
            if (!f) throw std::runtime_error("cannot write sehdr_cells.lib");
        }
        const std::string include = args.cells.empty() ? cells_name : std::filesystem::absolute(args.cells).string();
        {
            std::ofstream f(out->path("array.cir"));
            f << array_netlist(sw, num, include, kRawName);
            if (!f) throw std::runtime_error("cannot write array.cir");
        }
        write_plane_csv(out->path("window_i_px.csv"), f0_window);
        write_final_csv(out->path("model_final.csv"), m.vpx, m.va, m.tint);

        if (!args.quiet)
            std::cerr << fmt::format("sehdr spice: model {:.3f} s; ngspice on {} ({:.4g} s simulated) ...\n", m.wall_s,
                                     what, m.t_stop_s);
        const NgspiceRun sp =
            run_ngspice(out->path("array.cir").parent_path(), "array.cir", kRawName, args.timeout_s, what);
        const RawData& raw = sp.raw;
        if (raw.points() == 0) throw std::runtime_error("ngspice wrote no points");
        const auto& time = raw.at("time");
        if (std::fabs(time.back() - m.t_stop_s) > 1e-9 * m.t_stop_s + 1e-12)
            throw std::runtime_error(
                fmt::format("ngspice on {} stopped at t = {} s, before the end of integration {} s", what, time.back(),
                            m.t_stop_s));
        const double expect_points = std::floor(m.t_stop_s / num.out_step_s * (1 + 1e-12)) + 1;
        if (std::fabs(double(raw.points()) - expect_points) > 1.5)
            throw std::runtime_error(fmt::format(
                "ngspice wrote {} output points, expected {} (interpolated output grid)", raw.points(), expect_points));
        cv::Mat_<double> s_vpx(win.h, win.w), s_va(win.h, win.w), s_tint(win.h, win.w);
        for (int y = 0; y < win.h; ++y)
            for (int x = 0; x < win.w; ++x) {
                s_vpx(y, x) = raw.at(vpx_node(x, y)).back();
                s_va(y, x) = raw.at(va_node(x, y)).back();
                s_tint(y, x) = raw.at(ton_node(x, y)).back();
            }
        write_final_csv(out->path("spice_final.csv"), s_vpx, s_va, s_tint);

        // Probe waveforms of both, for the overlay plot.
        {
            std::ofstream f(out->path("model_probes.csv"));
            f << "t_s,probe,x,y,va,vpx,buf\n";
            std::map<std::string, std::pair<int, int>> where;
            for (const auto& p : m.probes) where[p.name] = {p.x, p.y};
            for (const auto& s : m.samples)
                if (s.t_s <= m.t_stop_s)
                    f << fmt::format("{:.12g},{},{},{},{:.12g},{:.12g},{}\n", s.t_s, s.name, where[s.name].first,
                                     where[s.name].second, s.va_v, s.vpx_v, s.buf ? 1 : 0);
            for (const auto& p : m.probes)
                f << fmt::format("{:.12g},{},{},{},{:.12g},{:.12g},{}\n", m.t_stop_s, p.name, p.x, p.y, m.va(p.y, p.x),
                                 m.vpx(p.y, p.x), p.buffer_on ? 1 : 0);
            std::ofstream g(out->path("spice_probes.csv"));
            g << "t_s,probe,x,y,va,vpx,en,gl_en\n";
            const auto& gl = raw.at("gl");
            for (const auto& p : m.probes) {
                const auto &va = raw.at(va_node(p.x, p.y)), &vpx = raw.at(vpx_node(p.x, p.y)),
                           &en = raw.at(en_node(p.x, p.y));
                for (std::size_t k = 0; k < raw.points(); ++k)
                    g << fmt::format("{:.12g},{},{},{},{:.12g},{:.12g},{:.6g},{:.6g}\n", time[k], p.name, p.x, p.y,
                                     va[k], vpx[k], en[k], gl[k]);
            }
            if (!f || !g) throw std::runtime_error("cannot write the probe waveforms");
        }

        const Diff dvpx = compare(s_vpx, m.vpx), dva = compare(s_va, m.va), dt = compare(s_tint, m.tint);

        // Buffer transitions event by event (docs/models/spice.md, "Buffer crossing times").
        nlohmann::json ev_json;
        if (sw.delay_s > 0) {
            ev_json = {{"compared", false},
                       {"reason", "buffers.delay > 0: the model's probe buffer outputs show the comparator's state at "
                                  "their breakpoints, not its delayed output, so their transition times are not the "
                                  "delayed crossings; on-times (max_abs_dt_int_s) are compared"}};
        } else {
            std::vector<double> jumps_s, kinks_s;
            // Rising edges: every Va jumps (to the mean, to Vrst); GL_EN falling edges: slews change.
            for (const auto* line : {&m.gl, &m.rst})
                for (const auto& e : line->edges) (e.second ? jumps_s : kinks_s).push_back(double(e.first) * 1e-12);
            std::ofstream f(out->path("buffer_events.csv"));
            f << "x,y,k,on_after,model_t_s,spice_t_s\n";
            std::int64_t n_model = 0, n_spice = 0, mismatched = 0, paired = 0, ties_model = 0, ties_spice = 0;
            constexpr double kTieV = 1e-4;
            double max_dt = 0, sum_dt2 = 0;
            nlohmann::json worst = nullptr;
            const double grid_s = num.out_step_s;
            for (int y = 0; y < win.h; ++y)
                for (int x = 0; x < win.w; ++x) {
                    const auto& me = m.events[std::size_t(y) * std::size_t(win.w) + std::size_t(x)];
                    std::vector<bool> on_after;
                    const double h2 = 0.5 * sw.hysteresis_v;
                    const auto st =
                        spice_transitions(time, raw.at(en_node(x, y)), raw.at(va_node(x, y)), m.vth(y, x) - h2,
                                          m.vth(y, x) + h2, jumps_s, kinks_s, num.edge_s, on_after);
                    // Model transitions at t_stop belong to the end of integration, not to a crossing.
                    std::vector<BufferEvent> mv;
                    for (const auto& e : me)
                        if (double(e.t_ps) * 1e-12 < m.t_stop_s - 0.5 * grid_s) mv.push_back(e);
                    std::vector<double> sv;
                    std::vector<bool> son;
                    for (std::size_t k = 0; k < st.size(); ++k)
                        if (st[k] < m.t_stop_s - 0.5 * grid_s) sv.push_back(st[k]), son.push_back(on_after[k]);
                    // A near tie: Va passed a threshold by less than kTieV before a jump re-armed the
                    // buffer (a fall, then a rise at a GL_EN/RST rising edge).  Either simulation may
                    // show it or not within their agreement in Va; such pairs are counted, not paired.
                    const double slew_a = m.i_a(y, x) / m.c_a(y, x);
                    const auto at_jump = [&](double tt) {
                        for (double te : jumps_s)
                            if (std::fabs(tt - te) <= 2 * num.edge_s) return true;
                        return false;
                    };
                    const auto drop_ties = [&](std::vector<double>& tv, std::vector<bool>& onv) {
                        std::int64_t n = 0;
                        for (std::size_t k = 0; k + 1 < tv.size();) {
                            if (!onv[k] && onv[k + 1] && at_jump(tv[k + 1]) && slew_a * (tv[k + 1] - tv[k]) < kTieV) {
                                tv.erase(tv.begin() + std::ptrdiff_t(k), tv.begin() + std::ptrdiff_t(k + 2));
                                onv.erase(onv.begin() + std::ptrdiff_t(k), onv.begin() + std::ptrdiff_t(k + 2));
                                ++n;
                            } else {
                                ++k;
                            }
                        }
                        return n;
                    };
                    {
                        std::vector<double> tv;
                        std::vector<bool> onv;
                        for (const auto& e : mv) tv.push_back(double(e.t_ps) * 1e-12), onv.push_back(e.on);
                        ties_model += drop_ties(tv, onv);
                        mv.clear();
                        for (std::size_t k = 0; k < tv.size(); ++k)
                            mv.push_back({std::uint64_t(std::llround(tv[k] * 1e12)), bool(onv[k])});
                    }
                    ties_spice += drop_ties(sv, son);
                    n_model += std::int64_t(mv.size());
                    n_spice += std::int64_t(sv.size());
                    bool same = mv.size() == sv.size();
                    for (std::size_t k = 0; same && k < mv.size(); ++k) same = mv[k].on == son[k];
                    if (!same) ++mismatched;
                    for (std::size_t k = 0; k < std::max(mv.size(), sv.size()); ++k) {
                        const bool hm = k < mv.size(), hs = k < sv.size();
                        const double tm = hm ? double(mv[k].t_ps) * 1e-12 : NAN, ts = hs ? sv[k] : NAN;
                        f << fmt::format("{},{},{},{},{},{}\n", x, y, k, hm ? (mv[k].on ? 1 : 0) : (son[k] ? 1 : 0),
                                         hm ? fmt::format("{:.15g}", tm) : "", hs ? fmt::format("{:.15g}", ts) : "");
                        if (!same || !hm || !hs) continue;
                        const double e = std::fabs(tm - ts);
                        ++paired;
                        sum_dt2 += e * e;
                        if (e >= max_dt) {
                            max_dt = e;
                            worst = {{"x", x},        {"y", y},       {"k", k}, {"on_after", mv[k].on},
                                     {"model_s", tm}, {"spice_s", ts}};
                        }
                    }
                }
            if (!f) throw std::runtime_error("cannot write buffer_events.csv");
            ev_json = {{"compared", true},
                       {"file", "buffer_events.csv"},
                       {"model_transitions", n_model},
                       {"spice_transitions", n_spice},
                       {"pixels_with_different_transitions", mismatched},
                       {"paired_transitions", paired},
                       {"near_tie_pairs_model", ties_model},
                       {"near_tie_pairs_spice", ties_spice},
                       {"near_tie_v", kTieV},
                       {"max_abs_dt_s", max_dt},
                       {"rms_dt_s", paired ? std::sqrt(sum_dt2 / double(paired)) : 0.0},
                       {"worst", worst},
                       {"method",
                        "model: each pixel's probe buffer output (exact crossing times, 1 ps); ngspice: the grid "
                        "interval in which V(en) passes 1/2, dated where Va passes that direction's threshold inside "
                        "it (linear, or two ramps meeting at a GL_EN falling edge), or at a GL_EN/RST rising edge "
                        "inside it (Va jumps there)"}};
        }
        double b_max = 0;
        cv::minMaxLoc(m.i_px, nullptr, &b_max);
        b_max /= wcfg.core.pixel.c_px_f;
        nlohmann::json j;
        j["pixels"] = win.w * win.h;
        j["window"] = {{"x", win.x}, {"y", win.y}, {"width", win.w}, {"height", win.h}};
        j["frames"] = args.frames;
        j["t_stop_s"] = m.t_stop_s;
        j["max_abs_dvpx_v"] = dvpx.max_abs;
        j["max_abs_dva_v"] = dva.max_abs;
        j["rms_dvpx_v"] = dvpx.rms;
        j["rms_dva_v"] = dva.rms;
        j["max_abs_dt_int_s"] = dt.max_abs;
        j["worst_vpx_pixel"] = {
            {"x", dvpx.x}, {"y", dvpx.y}, {"spice_v", s_vpx(dvpx.y, dvpx.x)}, {"model_v", m.vpx(dvpx.y, dvpx.x)}};
        j["buffer_events"] = ev_json;
        j["worst_t_int_pixel"] = {
            {"x", dt.x}, {"y", dt.y}, {"spice_s", s_tint(dt.y, dt.x)}, {"model_s", m.tint(dt.y, dt.x)}};
        j["ngspice_wall_s"] = sp.wall_s;
        j["model_wall_s"] = m.wall_s;
        j["wall_ratio_ngspice_over_model"] = sp.wall_s / m.wall_s;
        j["ngspice_cpu_s"] = sp.cpu_s;
        j["model_cpu_s"] = m.cpu_s;
        j["ngspice_output_points"] = raw.points();
        j["switches"] = sw_json;
        if (sw.r_off_ohm)
            j["r_off"] = {{"r_off_ohm", *sw.r_off_ohm}, {"temperature_k", wcfg.noise.noise.temperature_k}};
        else
            j["r_off"] = "none (open switches do not conduct)";
        j["numerics"] = {{"method", "gear, order 2"},
                         {"reltol", num.reltol},
                         {"abstol_a", num.abstol_a},
                         {"vntol_v", num.vntol_v},
                         {"chgtol_c", num.chgtol_c},
                         {"max_step_s", num.max_step_s},
                         {"breakpoints_per_pulse", num.pulse_breakpoints},
                         {"output_step_s", num.out_step_s},
                         {"control_edge_s", num.edge_s},
                         {"rail_clamp_v", num.clamp_v},
                         {"comparator_smoothing_v", num.comparator_v},
                         {"buffer_lag_s", std::max(sw.delay_s, num.min_lag_s)}};
        // First-order bounds of what the behavioural netlist adds (docs/models/spice.md).
        // Each term bounds what one choice of the netlist adds, for the brightest pixel (slew b_max of
        // Vpx, a_max of Va); the model's own approximation (RC pulses) is listed apart.
        double a_max = 0;
        {
            cv::Mat_<double> a = m.i_a / m.c_a;
            cv::minMaxLoc(a, nullptr, &a_max);
        }
        const double lag = std::max(sw.delay_s, num.min_lag_s);
        nlohmann::json budget = {
            {"rail_clamp", num.clamp_v},
            {"edge_ramps", b_max * 0.5 * num.edge_s},
            {"buffer_lag_beyond_delay", b_max * (lag - sw.delay_s)},
            {"comparator_ramp", a_max > 0 ? b_max * std::sqrt(2.0 * num.comparator_v * num.min_lag_s / a_max) : 0.0},
            {"brightest_slew_v_per_s", b_max}};
        nlohmann::json budget_notes = {
            {"rail_clamp",
             "a clipped node sits at most rail_clamp_v above its rail (photocurrent falling linearly to 0 "
             "over it) and enters the next capacitance-weighted mean with that residual; only nodes "
             "that reach a rail"},
            {"edge_ramps", "control edges are ramps of control_edge_s centred on the sequencer's edges: b * edge / 2"},
            {"buffer_lag_beyond_delay", "the buffer's state lag (buffer_lag_s) beyond buffers.delay: b * lag"},
            {"comparator_ramp", "the latch's set/reset rate rises over comparator_smoothing_v beyond a threshold: it "
                                "switches about sqrt(2 s lag / a) after the crossing, b * that"},
            {"ngspice_time_step", "not bounded a priori: gear order 2 at reltol with a breakpoint grid inside every "
                                  "pulse; measured: < 2 uV of Va on the finite-R_on case (0.22 mV without the grid)"}};
        if (!rc_model) {
            budget["ideal_switch_spread"] = [&] {
                double i_a_max = 0;
                cv::minMaxLoc(m.i_a, nullptr, &i_a_max);
                return i_a_max * r_on;
            }();
            budget_notes["ideal_switch_spread"] = "ideal switches stand in as R_on: while closed, the nodes spread by "
                                                  "about I_a * R_on around the common voltage (the residual of the "
                                                  "redistribution itself is switches.residual_after_pulse)";
        } else {
            budget["model_rc_pulse_buffer_line"] = b_max * pulse_s;
            budget_notes["model_rc_pulse_buffer_line"] =
                "model side, not the netlist: inside a finite-RC pulse the model's buffers follow the straight line "
                "between the two ends of the transient; at most b * t_pw for a pixel whose buffer crosses inside a "
                "pulse (0 when none does)";
        }
        j["error_budget_v"] = budget;
        j["error_budget_notes"] = budget_notes;
        j["cells"] = include;
        j["notes"] = notes;
        j["ngspice_log"] = "ngspice.log";
        {
            std::ofstream f(out->path("spice_compare.json"));
            f << j.dump(2) << "\n";
            if (!f) throw std::runtime_error("cannot write spice_compare.json");
        }
        const std::string script = std::string(SEHDR_SOURCE_DIR) + "/scripts/plot_spice.py";
        if (std::filesystem::exists(script) && std::filesystem::exists("/usr/bin/python3")) {
            SpawnOptions opt;
            opt.stdout_file = opt.stderr_file = out->path("plot.log");
            const auto res = run_process({"/usr/bin/python3", script, out->path("x").parent_path().string()}, opt);
            if (!res.ok() && !args.quiet)
                std::cerr << "sehdr spice: warning: overlay plot not rendered (see plot.log)\n";
        }
        out->commit();
        if (!args.quiet)
            std::cerr << fmt::format(
                "sehdr spice: {} pixels, max |dVpx| {:.3g} mV, max |dVa| {:.3g} mV, max |dT_int| {:.3g} us; "
                "ngspice {:.2f} s, model {:.3f} s (x{:.0f}); outputs in {}\n",
                win.w * win.h, dvpx.max_abs * 1e3, dva.max_abs * 1e3, dt.max_abs * 1e6, sp.wall_s, m.wall_s,
                sp.wall_s / m.wall_s, out->target().string());
        return 0;
    });
}

}  // namespace sehdr::app
