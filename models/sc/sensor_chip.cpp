#include "sc/sensor_chip.hpp"

#include "kernels/adc_params.hpp"
#include "pixel/architecture_factory.hpp"
#include "pixel/pixel_architecture.hpp"
#include "switches/switch_kind.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace sehdr::sc {

using kernels::Segment;
constexpr double kInf = std::numeric_limits<double>::infinity();

sensor_chip::sensor_chip(sc_core::sc_module_name nm, const config::CoreConfig& cfg,
                         const stimuli::StimulusSource& source)
    : sc_core::sc_module(nm),
      rst("rst"),
      gl_en("gl_en"),
      read("read"),
      t_max_ps("t_max_ps"),
      linear_mode("linear_mode"),
      array("photodiode_array", cfg.array.width, cfg.array.height),
      switches("switch_network", array),
      buffers("threshold_buffers"),
      adc("column_adc"),
      cfg_(cfg),
      derived_(config::derive(cfg)),
      source_(source),
      mean_va_("mean_va", 0.0),
      v_mid_ref_("v_mid", cfg.pixel.v_mid_v)
{
    array.set_architecture(pixel::make_architecture(cfg.pixel.va_share, cfg.array.width, cfg.array.height));
    array.params = derived_;
    buffers.params = derived_;
    adc.params = derived_.adc;
    adc.t_row = sc_core::sc_time(cfg.sequencer.t_row_s, sc_core::SC_SEC);
    keep_va_plane = cfg.switches.model == switches::Kind::rc || cfg.output.dump_analog;
    array.on_segment = [this](const Segment& s) { mirror_segment(s); };
    array.on_va_jump = [this] { resync_probes(); };
    array.on_planes_advanced = [this] {  // open-switch model pass: probes take the planes' state
        for (auto& p : probes_) {
            p.v = array.planes().va_v(p.ny, p.nx);
            p.on = array.planes().on(p.ny, p.nx) != 0;
            p.q = array.planes().q_s(p.ny, p.nx);
        }
    };

    SC_METHOD(control);
    sensitive << rst << gl_en << read;
    dont_initialize();
    SC_METHOD(gain_breakpoint);
    sensitive << gain_ev_;
    dont_initialize();
    SC_METHOD(probe_breakpoint);
    sensitive << probe_ev_;
    dont_initialize();
    SC_METHOD(rc_settle);
    sensitive << settle_ev_;
    dont_initialize();
    SC_METHOD(post_jump);
    sensitive << post_jump_ev_;
    dont_initialize();
    SC_METHOD(rc_sample);
    sensitive << rc_sample_ev_;
    dont_initialize();
    SC_THREAD(sampler);
}

void sensor_chip::add_probe(const std::string& name, int x, int y)
{
    ProbeState p;
    p.name = name;
    p.index = probes_.size();
    p.x = x;
    p.y = y;
    p.nx = array.architecture().node_x(x);
    p.ny = array.architecture().node_y(y);
    p.a = p.b = 0;
    p.th = buffers.thresholds(buffers.uniform_threshold_v());
    p.on = true;
    p.v = derived_.electrical.v_reset_v;
    p.q = 0;
    probe_sigs_.emplace_back(fmt::format("{}_va", name).c_str(), v_power_up_v);
    p.va_sig = &probe_sigs_.back();
    probe_sigs_.emplace_back(fmt::format("{}_vpx", name).c_str(), v_power_up_v);
    p.vpx_sig = &probe_sigs_.back();
    p.va_held = p.vpx_held = v_power_up_v;
    p.buf_sig = &buffers.add_probe_output(fmt::format("{}_buf", name));
    probes_.push_back(p);
    std::vector<cv::Point> nodes;
    for (const auto& q : probes_) nodes.emplace_back(q.nx, q.ny);
    array.set_watched_nodes(std::move(nodes));
}

// An open stretch starts: with its end known, the array advances it ahead so
// that the probes follow the planes' own trajectory (track_at).
void sensor_chip::announce_open()
{
    if (probes_.empty() || !open_stretch_end || !array.open_model_acts()) return;
    const sc_core::sc_time te = open_stretch_end(sc_core::sc_time_stamp());
    if (te == sc_core::sc_max_time() || te < t_int0_) return;
    // The times the array will be given: now_s() at a rising edge, min(now_s(), T_max) at the readout.
    array.advance_open_ahead(std::min((te - t_int0_).to_seconds(), t_max_s_));
}

sensor_chip::TrackPoint sensor_chip::track_at(std::size_t probe, double t) const
{
    const auto& tr = (*array.open_tracks())[probe];
    const auto& R = tr.ramps;
    TrackPoint tp{{tr.v0_v, tr.on0, tr.q0_s}, tr.on0, tr.v0_v, 0.0, t, kInf};
    if (R.empty()) return tp;
    const auto it =
        std::upper_bound(R.begin(), R.end(), t, [](double tt, const switches::OpenRamp& r) { return tt < r.t0_s; });
    const std::size_t k = it == R.begin() ? 0 : std::size_t(it - R.begin()) - 1;
    const switches::OpenRamp& r = R[k];
    const double t_end = k + 1 < R.size() ? R[k + 1].t0_s : array.open_ahead_end_s();
    if (!(t < t_end)) {
        // The end of the ramp: the planes' own values.
        tp.n = {r.v1_v, r.on1, r.q1_s};
        tp.on_start = r.on1;
        tp.v0 = r.v1_v;
        return tp;
    }
    tp.on_start = k ? R[k - 1].on1 : tr.on0;
    const double q0 = k ? R[k - 1].q1_s : tr.q0_s;
    const double tau = std::max(t - r.t0_s, 0.0);
    const auto st = switches::open_ramp_step(tp.on_start, r, tau, probes_[probe].th, derived_.electrical.va_floor_v);
    tp.n = {st.v_after, st.on_after, q0 + r.gain * (linear_ ? std::min(r.window_s, tau) : st.on_time_s)};
    tp.v0 = r.v0_v;
    tp.slew = r.sigma_v_per_s;
    tp.t0 = r.t0_s;
    tp.t_end = t_end;
    return tp;
}

void sensor_chip::trace(sc_core::sc_trace_file* tf) const
{
    sc_core::sc_trace(tf, mean_va_, "chip.mean_va");
    sc_core::sc_trace(tf, v_mid_ref_, "chip.v_mid");
    for (const auto& p : probes_) {
        p.va_sig->trace(tf, "chip.probe." + p.name + ".va");
        p.vpx_sig->trace(tf, "chip.probe." + p.name + ".vpx");
        sc_core::sc_trace(tf, *p.buf_sig, "chip.probe." + p.name + ".buf");
    }
}

double sensor_chip::now_s() const { return (sc_core::sc_time_stamp() - t_int0_).to_seconds(); }

void sensor_chip::begin_frame()
{
    t_int0_ = sc_core::sc_time_stamp();
    t_max_s_ = double(t_max_ps.read()) / 1e12;
    linear_ = linear_mode.read();
    array.force_on = linear_;
    const auto stim = source_.frame(int(frame_), t_max_s_);
    const double window = derived_.window_end_s(t_max_s_);
    array.begin_frame(stim, window, keep_va_plane || switches.finite(),
                      effects_for_frame ? effects_for_frame(frame_) : kernels::FrameEffects{});
    // Illumination breakpoints inside the frame.
    gain_times_.clear();
    for (const auto& g : array.gain_segments())
        if (g.t_start_s > 0 && g.t_start_s < t_max_s_) gain_times_.push_back(g.t_start_s);
    next_gain_ = 0;
    if (!gain_times_.empty())
        gain_ev_.notify(t_int0_ + sc_core::sc_time(gain_times_[0], sc_core::SC_SEC) - sc_core::sc_time_stamp());
    for (auto& p : probes_) {
        p.a = array.slew_a(p.nx, p.ny);
        p.b = array.slew_px(p.x, p.y);
        p.th = buffers.thresholds(array.threshold_v(p.nx, p.ny));
        p.on = array.planes().on(p.ny, p.nx) != 0;
        p.v = derived_.electrical.v_reset_v;
        p.q = 0;
    }
    mean_va_.write(derived_.electrical.v_reset_v);
    in_frame_ = true;
    announce_open();
}

void sensor_chip::control()
{
    // The probes' values just before this edge: a jump is drawn from them.
    const auto left = samples_now();
    if (rst.event()) {
        if (rst.read()) {
            ++frame_;
            in_frame_ = false;
            // RST ties both nodes to Vrst while it is high.
            for (auto& p : probes_) p.va_held = p.vpx_held = derived_.electrical.v_reset_v;
        } else {
            begin_frame();
        }
    }
    if (gl_en.event() && in_frame_) {
        if (gl_en.read()) {
            mean_va_.write(switches.close(now_s()));
            const double te = array.rc_settle_end_s();
            if (std::isfinite(te) && te < t_max_s_) {
                // The first tick at or after the end of the RC transient.
                const double dt = te - now_s();
                const auto ticks = std::uint64_t(std::max(std::ceil(dt * 1e12), 0.0)) + 1;
                settle_ev_.notify(sc_core::sc_time::from_value(ticks));
            }
            // Display samples of the transient, evenly spaced over the shorter of
            // the pulse and the transient.
            rc_sample_times_.clear();
            next_rc_sample_ = 0;
            if (std::isfinite(te) && rc_transient_samples > 0 && !probes_.empty()) {
                const double t0 = now_s();
                const double span = std::min(te, std::min(t0 + cfg_.switches.pulse_width_s, t_max_s_)) - t0;
                for (int k = 1; k <= rc_transient_samples; ++k) {
                    const double ts = t0 + span * k / (rc_transient_samples + 1);
                    if (ts > t0 + 1e-12) rc_sample_times_.push_back(ts);
                }
                if (!rc_sample_times_.empty())
                    rc_sample_ev_.notify(sc_core::sc_time::from_value(
                        std::uint64_t(std::max(std::ceil((rc_sample_times_[0] - t0) * 1e12), 1.0))));
            }
        } else {
            settle_ev_.cancel();
            rc_sample_ev_.cancel();
            rc_sample_times_.clear();
            const double vc = array.common_v(now_s());
            switches.open(now_s());
            if (!std::isnan(vc)) mean_va_.write(vc);
            announce_open();
        }
    }
    if (read.event() && read.read() && in_frame_) {
        const double t = std::min(now_s(), t_max_s_);
        const auto& vpx = array.finish(t);
        in_frame_ = false;
        gain_ev_.cancel();
        settle_ev_.cancel();
        ++frames_done_;
        if (on_analog_frame)
            on_analog_frame(AnalogFrame{frame_, vpx, array.pixel_planes(), derived_.electrical.buffer_delay_s,
                                        array.activity(), array.vpx_bound()});
        adc.start_readout(vpx);
        for (std::size_t i = 0; i < probes_.size(); ++i) {
            // Integration has ended: both nodes are held until the next RST.
            probes_[i].va_held = left[i].va;
            probes_[i].vpx_held = vpx(probes_[i].y, probes_[i].x);  // exact final value
        }
        probe_ev_.cancel();
        refresh_probes(false, &left);
        return;
    }
    refresh_probes(true, &left);
}

// The finite-RC transient has decayed: the nodes continue as the common ramp
// plus their own offsets (a settled segment), which probes can follow.
void sensor_chip::rc_settle()
{
    if (!in_frame_) return;
    const auto left = samples_now();
    array.settle_rc(std::max(now_s(), array.rc_settle_end_s()));
    refresh_probes(true, &left);
}

// Va jumped outside a segment (charge injection, kTC when the switches open).
void sensor_chip::resync_probes()
{
    for (auto& p : probes_) {
        p.v = array.planes().va_v(p.ny, p.nx);
        p.on = kernels::decide_after_jump(p.on, p.v, p.th);
    }
}

void sensor_chip::gain_breakpoint()
{
    if (!in_frame_ || next_gain_ >= gain_times_.size()) return;
    const auto left = samples_now();
    array.split(gain_times_[next_gain_]);
    ++next_gain_;
    if (next_gain_ < gain_times_.size())
        gain_ev_.notify(t_int0_ + sc_core::sc_time(gain_times_[next_gain_], sc_core::SC_SEC) -
                        sc_core::sc_time_stamp());
    refresh_probes(true, &left);
}

// Segment closed by the array: advance each probe with the pass's function.
void sensor_chip::mirror_segment(const Segment& s)
{
    const kernels::AdvanceContext ctx{derived_.window_end_s(t_max_s_), derived_.electrical.va_floor_v, linear_};
    const bool transient = s.kind == Segment::Kind::transient;
    if (s.kind == Segment::Kind::separate && array.open_tracks()) {
        // A stretch advanced ahead: the planes' trajectory.
        for (std::size_t i = 0; i < probes_.size(); ++i) {
            const auto n = track_at(i, s.t1_s).n;
            probes_[i].v = n.v;
            probes_[i].on = n.on;
            probes_[i].q = n.q;
        }
        return;
    }
    for (auto& p : probes_) {
        kernels::NodeState n{p.v, p.on, p.q};
        kernels::advance(n, s, p.a, p.th, ctx, transient ? &array.rc_transient_end_v()(p.ny, p.nx) : nullptr);
        p.v = n.v;
        p.on = n.on;
        p.q = n.q;
    }
}

// Va, Vpx and buffer state of a probe at time t inside the open segment,
// and the start voltage and slew of that segment for this probe.  The open
// segment, cut at t, is advanced with the pass's function; inside a finite-RC
// transient the switch model gives Va only at its end, so the display holds
// the buffer state (transient_va draws Va).
void sensor_chip::live(const ProbeState& p, double t, double& va, double& vpx, bool& on, double& v0, double& slew,
                       double& t0, double* knot) const
{
    Segment s = array.open_segment(t);
    s.t1_s = std::max(s.t1_s, s.t0_s);
    if (knot) *knot = kInf;
    if (s.kind == Segment::Kind::separate && array.open_tracks()) {
        // Between pulses, advanced ahead: the planes' own trajectory (the solver's sub-step ramps).
        const TrackPoint tp = track_at(p.index, s.t1_s);
        va = tp.n.v;
        on = tp.n.on || linear_;
        vpx = std::max(derived_.electrical.v_reset_v - p.b * tp.n.q, derived_.electrical.vpx_floor_v);
        v0 = tp.v0;
        slew = tp.slew;
        t0 = tp.t0;
        if (knot) *knot = tp.t_end;
        return;
    }
    t0 = s.t0_s;
    const double dt = s.t1_s - s.t0_s;
    const double win = std::clamp(derived_.window_end_s(t_max_s_) - t0, 0.0, dt);
    if (s.kind == Segment::Kind::transient) {
        v0 = p.v;
        slew = 0;
        va = transient_va(p, t);
        on = p.on || linear_;
        const double ton = (linear_ || p.on) ? win : 0.0;
        vpx = std::max(derived_.electrical.v_reset_v - p.b * (p.q + s.gain * ton), derived_.electrical.vpx_floor_v);
        return;
    }
    // A common segment starts from the common voltage (also after a split).
    kernels::NodeState n{s.kind == Segment::Kind::common ? s.v0_common_v : p.v, p.on, p.q};
    const kernels::AdvanceContext ctx{derived_.window_end_s(t_max_s_), derived_.electrical.va_floor_v, linear_};
    v0 = n.v;
    slew = kernels::segment_slew(s, p.a);
    const auto r = kernels::advance(n, s, p.a, p.th, ctx, nullptr);
    va = n.v;
    on = (r.on_start && !(r.on_time_s < dt)) || linear_;
    vpx = std::max(derived_.electrical.v_reset_v - p.b * n.q, derived_.electrical.vpx_floor_v);
}

std::vector<sensor_chip::Sample> sensor_chip::samples_now() const
{
    std::vector<Sample> out;
    out.reserve(probes_.size());
    const double t = now_s();
    for (const auto& p : probes_) {
        if (!in_frame_) {
            out.push_back({p.va_held, p.vpx_held});
            continue;
        }
        double va, vpx, v0, slew, t0;
        bool on;
        live(p, t, va, vpx, on, v0, slew, t0);
        out.push_back({va, vpx});
    }
    return out;
}

// Records every probe at this tick.  With `left` (the values just before an
// edge), a probe whose value jumps keeps its left limit at this tick and gets
// its new value one tick later (post_jump), so that straight lines between the
// records are the exact waveform up to the 1 ps resolution.
void sensor_chip::refresh_probes(bool schedule, const std::vector<Sample>* left)
{
    const auto tick = sc_core::sc_time_stamp();
    const double t = now_s();
    double next = kInf;
    // While the nodes are one (ideal switches) the mean is known exactly at
    // any time; between pulses it is held at the last pulse's value.
    if (in_frame_ && array.connected() && !switches.finite()) mean_va_.write(array.common_v(t));
    bool jumped = false;
    for (std::size_t i = 0; i < probes_.size(); ++i) {
        auto& p = probes_[i];
        double va = p.va_held, vpx = p.vpx_held, v0 = 0, slew = 0, t0 = 0, knot = kInf;
        bool on = p.buf_sig->read();
        if (in_frame_) {
            live(p, t, va, vpx, on, v0, slew, t0, &knot);
            p.buf_sig->write(on);
        }
        p.va_held = va;
        p.vpx_held = vpx;
        ++p.breakpoints;
        constexpr double kJumpV = 1e-12;
        if (left && (std::abs((*left)[i].va - va) > kJumpV || std::abs((*left)[i].vpx - vpx) > kJumpV)) {
            if (p.jump_at != tick) {
                p.va_sig->record((*left)[i].va);
                p.vpx_sig->record((*left)[i].vpx);
                p.jump_at = tick;
            }
            jumped = true;
        } else if (p.jump_at != tick) {
            p.va_sig->record(va);
            p.vpx_sig->record(vpx);
        } else {
            jumped = true;  // an earlier delta of this tick holds the left limit
        }
        if (!in_frame_ || !schedule) continue;
        // Next breakpoints of this probe: its buffer crossing, its Va reaching
        // the rail, its Vpx reaching the rail and the end of the integration window.
        if (slew > 0) {
            const double t_clip = t0 + (v0 - derived_.electrical.va_floor_v) / slew;
            const double t_cross = t0 +
                                   kernels::fall_crossing_s(v0, slew, p.th.fall_v, derived_.electrical.va_floor_v) +
                                   derived_.electrical.buffer_delay_s;
            for (double tb : {t_clip, t_cross})
                if (tb > t && tb < t_max_s_) next = std::min(next, tb);
        } else if (slew < 0 && !on) {
            // Rising between pulses (off-leakage inflow): off -> on at the rise point.
            const double t_rise = t0 + std::max((p.th.rise_v - v0) / (-slew), 0.0) + derived_.electrical.buffer_delay_s;
            if (t_rise > t && t_rise < t_max_s_) next = std::min(next, t_rise);
        }
        // The end of the solver's sub-step: the slew changes there.
        if (knot > t && knot < t_max_s_) next = std::min(next, knot);
        const auto os = array.open_segment(t);
        const bool held = os.kind == Segment::Kind::transient;
        const double g = os.gain;
        const double t_win = derived_.window_end_s(t_max_s_);
        if ((on || linear_) && !held && p.b * g > 0 && vpx > derived_.electrical.vpx_floor_v) {
            const double t_px = t + (vpx - derived_.electrical.vpx_floor_v) / (p.b * g);
            if (t_px > t && t_px < std::min(t_max_s_, t_win)) next = std::min(next, t_px);
        }
        if (derived_.electrical.buffer_delay_s > 0 && t_win > t && t_win < t_max_s_) next = std::min(next, t_win);
    }
    if (jumped) post_jump_ev_.notify(sc_core::sc_time::from_value(1));
    if (schedule && in_frame_ && next < kInf) {
        // The first tick after the breakpoint (1 ps resolution), when the crossing is done.
        const auto ticks = std::uint64_t(std::floor((next - t) * 1e12)) + 1;
        probe_ev_.notify(sc_core::sc_time::from_value(ticks));
    }
}

void sensor_chip::post_jump() { refresh_probes(true); }

void sensor_chip::rc_sample()
{
    if (!in_frame_ || next_rc_sample_ >= rc_sample_times_.size()) return;
    refresh_probes(false);
    ++next_rc_sample_;
    if (next_rc_sample_ < rc_sample_times_.size()) {
        const double dt = rc_sample_times_[next_rc_sample_] - now_s();
        rc_sample_ev_.notify(sc_core::sc_time::from_value(std::uint64_t(std::max(std::ceil(dt * 1e12), 1.0))));
    }
}

// Va of a probe inside the RC transient in progress: the solver's exact value
// when display samples are on (one grid solve per tick, shared by the probes),
// else the value at the transient's start (drawn flat).
double sensor_chip::transient_va(const ProbeState& p, double t) const
{
    if (rc_transient_samples <= 0) return p.v;
    const auto tick = sc_core::sc_time_stamp();
    if (tick != rc_cache_tick_) {
        rc_cache_va_ = array.rc_transient_va(t);
        rc_cache_tick_ = tick;
    }
    return rc_cache_va_.empty() ? p.v : rc_cache_va_(p.ny, p.nx);
}

void sensor_chip::probe_breakpoint() { refresh_probes(true); }

void sensor_chip::sampler()
{
    if (vcd_sample_period_s <= 0 || probes_.empty()) return;
    const sc_core::sc_time period(vcd_sample_period_s, sc_core::SC_SEC);
    for (;;) {
        sc_core::wait(period);
        refresh_probes(false);
    }
}

std::vector<sensor_chip::ProbeView> sensor_chip::probes() const
{
    std::vector<ProbeView> out;
    for (const auto& p : probes_)
        out.push_back({p.name, p.x, p.y, p.va_sig->exact(), p.vpx_sig->exact(), p.buf_sig->read(), p.breakpoints});
    return out;
}

}  // namespace sehdr::sc
