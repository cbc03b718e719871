#include "system_harness.hpp"

#include "app/sehdr_system.hpp"
#include "config/param_registry.hpp"
#include "switches/switch_model.hpp"

#include <random>

namespace sehdr::testing {

app::FullConfig test_config(int w, int h)
{
    config::Registry reg;
    app::FullConfig cfg;
    app::register_all(reg, cfg);
    cfg.core.array.width = w;
    cfg.core.array.height = h;
    cfg.core.sequencer.t_row_s = 1e-6;
    cfg.core.output.vcd_samples_per_frame = 50;
    cfg.tuner.policy = sehdr::tuner::PolicyKind::fixed;
    return cfg;
}

SystemRun run_system(const app::FullConfig& cfg, const cv::Mat_<double>& plane, int frames, const std::string& vcd_name,
                     const std::vector<std::array<int, 2>>& probes, const std::vector<stimuli::GainSegment>& gain)
{
    app::validate_all(cfg);
    PlaneSource src(plane, gain);
    SystemRun out;
    app::sehdr_system top("sehdr", cfg, src);
    for (std::size_t i = 0; i < probes.size(); ++i)
        top.chip.add_probe("p" + std::to_string(i), probes[i][0], probes[i][1]);
    sc_core::sc_trace_file* tf = nullptr;
    if (!vcd_name.empty()) {
        out.vcd = std::filesystem::temp_directory_path() / (vcd_name + ".vcd");
        tf = sc_core::sc_create_vcd_trace_file((std::filesystem::temp_directory_path() / vcd_name).string().c_str());
        tf->set_time_unit(1, sc_core::SC_PS);
        top.trace(tf);
    }
    top.chip.on_analog_frame = [&](const sc::AnalogFrame& a) {
        const switches::OpenStats* os = top.chip.switches.model().open_stats();
        out.frames.push_back({a.vpx_v.clone(), a.planes.q_s.clone(),
                              a.planes.tint_s.empty() ? a.planes.q_s.clone() : a.planes.tint_s.clone(),
                              os ? os->va_bound_v : -1.0});
    };
    top.host.on_frame = [&](const sc::TunedFrame& t, const cv::Mat&) {
        out.tuned.push_back(t);
        if (int(out.tuned.size()) >= frames) sc_core::sc_stop();
    };
    sc_core::sc_start(sc_core::sc_time((frames + 2) * cfg.core.sequencer.frame_period_s + 1.0, sc_core::SC_SEC));
    if (tf) sc_core::sc_close_vcd_trace_file(tf);
    for (const auto& p : top.chip.probes()) out.probes.push_back({p.name, p.x, p.y, p.vpx_v});
    return out;
}

kernels::ClosedFormResult closed_form_for(const app::FullConfig& cfg, const cv::Mat_<double>& plane, double t_adj_s,
                                          const std::vector<stimuli::GainSegment>& gain)
{
    kernels::ClosedFormInput in;
    in.i_px_a = plane;
    in.e = config::electrical_params(cfg.core);  // hysteresis and delay stay 0: ideal buffers
    in.e.v_mid_v = config::uniform_threshold_v(cfg.core);
    in.t_adj_s = t_adj_s;
    in.t_max_s = cfg.core.sequencer.t_max_s;
    in.pulse_width_s = cfg.core.switches.pulse_width_s;
    in.va_share = cfg.core.pixel.va_share;
    in.gain.clear();
    for (const auto& g : gain) in.gain.emplace_back(g.t_start_s, g.gain);
    return kernels::closed_form_frame(in);
}

}  // namespace sehdr::testing
