#include "sc/photodiode_array.hpp"

#include "energy/energy_model.hpp"

#include <cmath>
#include <limits>

namespace sehdr::sc {

using kernels::Segment;

photodiode_array::photodiode_array(sc_core::sc_module_name nm, int width, int height) : sc_core::sc_module(nm)
{
    set_architecture(std::make_shared<pixel::PaperPixel>(width, height));
}

void photodiode_array::set_architecture(std::shared_ptr<const pixel::PixelArchitecture> arch)
{
    if (!arch) SC_REPORT_ERROR("sehdr/photodiode_array", "null pixel architecture");
    arch_ = std::move(arch);
    const int nh = arch_->node_height(), nw = arch_->node_width();
    i_pix_ = cv::Mat_<double>(arch_->pixel_height(), arch_->pixel_width(), 0.0);
    planes_ = kernels::ArrayPlanes{};
    planes_.i_px_a = arch_->node_current(i_pix_);
    planes_.q_s = cv::Mat_<double>(nh, nw, 0.0);
    planes_.on = cv::Mat_<std::uint8_t>(nh, nw, std::uint8_t(1));
    last_i_data_ = nullptr;
}

void photodiode_array::begin_frame(const stimuli::FrameStimulus& stim, double window_end_s, bool keep_va_plane,
                                   const kernels::FrameEffects& fx)
{
    if (stim.photocurrent_a.rows != height() || stim.photocurrent_a.cols != width())
        SC_REPORT_ERROR("sehdr/photodiode_array", "stimulus plane size differs from the array");
    effects_ = fx;
    const pixel::PixelArchitecture& A = *arch_;
    const int H = A.node_height(), W = A.node_width();
    k_a_ = params.k_a_uniform;
    const bool per_pixel_a = !fx.small_ratio_gain.empty() || !fx.dark_a_a.empty() || !fx.c_a_f.empty() ||
                             !fx.prnu_gain.empty() || !fx.dark_px_a.empty();
    // Large photodiodes (pixel grid): I_px,eff = I * PRNU + dark.
    if (fx.prnu_gain.empty() && fx.dark_px_a.empty()) {
        i_pix_ = stim.photocurrent_a;  // shared, not copied: a still scene costs nothing
    } else {
        i_pix_ = stim.photocurrent_a.clone();
        if (!fx.prnu_gain.empty()) i_pix_ = i_pix_.mul(fx.prnu_gain);
        if (!fx.dark_px_a.empty()) i_pix_ += fx.dark_px_a;
    }
    // Va nodes (node grid): driven by the architecture's node current.
    planes_.i_px_a = A.node_current(i_pix_);
    // The small photodiode's slew per unit of node current, per node:
    // a_i = I_node,i * k_a,i; k_a folds in its own dark current and ratio.
    if (per_pixel_a && (!fx.small_ratio_gain.empty() || !fx.dark_a_a.empty() || !fx.c_a_f.empty())) {
        const cv::Mat_<double> light = A.node_current(
            fx.prnu_gain.empty() ? stim.photocurrent_a : cv::Mat_<double>(stim.photocurrent_a.mul(fx.prnu_gain)));
        planes_.k_a.create(H, W);
        planes_.c_a_f.create(H, W);
        for (int y = 0; y < H; ++y)
            for (int x = 0; x < W; ++x) {
                const double c = fx.c_a_f.empty() ? params.electrical.c_a_f : fx.c_a_f(y, x);
                const double ia_light = light(y, x) * (fx.small_ratio_gain.empty() ? 1.0 : fx.small_ratio_gain(y, x));
                const double ia = (ia_light + (fx.dark_a_a.empty() ? 0.0 : fx.dark_a_a(y, x))) / params.electrical.m;
                const double ipx = planes_.i_px_a(y, x);
                // a = ia / c expressed per ampere of node current (0: keep the dark slew in k).
                planes_.k_a(y, x) = ipx > 0 ? ia / (c * ipx) : 0.0;
                planes_.c_a_f(y, x) = c;
            }
    } else {
        planes_.k_a.release();
        planes_.c_a_f.release();
    }
    if (!fx.vth_offset_v.empty()) {
        planes_.vth_v = fx.vth_offset_v + params.vth_uniform_v;
    } else {
        planes_.vth_v.release();
    }
    gain_ = stim.gain.empty() ? std::vector<stimuli::GainSegment>{{0.0, 1.0}} : stim.gain;
    // Real integration time differs from the gain-weighted one only when the gain varies.
    bool varies = false;
    for (const auto& g : gain_) varies |= g.gain != 1.0;
    if (varies && planes_.tint_s.empty()) planes_.tint_s.create(H, W);
    if (!varies) planes_.tint_s.release();
    const bool va = keep_va_plane || fx.needs_va_plane() || !switch_open_dv_v.empty() || open_model_acts();
    if (va && planes_.va_v.empty()) planes_.va_v.create(H, W);
    if (!va) planes_.va_v.release();

    // A plane rebuilt by PRNU / dark current may land at a freed address of an
    // earlier frame's: the pointer test alone would keep a stale mean slew.
    if (planes_.i_px_a.data != reinterpret_cast<const uchar*>(last_i_data_) || !planes_.k_a.empty() ||
        !fx.prnu_gain.empty() || !fx.dark_px_a.empty()) {
        mean_slew_a_ = kernels::mean_slew_a(planes_, k_a_);
        last_i_data_ = reinterpret_cast<const double*>(planes_.i_px_a.data);
    }
    kernels::reset_planes(planes_, params.electrical.v_reset_v, params.vth_uniform_v, params.electrical.hysteresis_v);
    act_ = PlaneActivity{};
    count_buffers(cv::countNonZero(planes_.on));
    window_end_s_ = window_end_s;
    pending_.clear();
    connected_ = false;
    start_uniform_ = true;
    start_v_ = params.electrical.v_reset_v;
    start_jump_ = false;  // reset_planes already decided every buffer on Vrst
    if (!fx.va_reset_noise_v.empty()) {
        planes_.va_v += fx.va_reset_noise_v;
        start_uniform_ = false;
        start_jump_ = true;  // the buffers see the noisy reset level
    }
    last_mean_v_ = params.electrical.v_reset_v;
    slew_valid_ = false;
    rc_phase_ = false;
    ahead_ = false;  // a stretch left open by an aborted frame
    if (open_model_acts()) open_model_->begin_open_frame();
    open(Segment::Kind::separate, 0.0, 0.0, false);
}

double photodiode_array::gain_at(double t_s) const
{
    double g = gain_.front().gain;
    for (const auto& s : gain_)
        if (s.t_start_s <= t_s) g = s.gain;
    return g;
}

void photodiode_array::open(Segment::Kind kind, double t_s, double v0, bool jump)
{
    open_kind_ = kind;
    open_t0_ = t_s;
    open_v0_ = v0;
    open_jump_ = jump;
}

double photodiode_array::common_v(double t_s) const
{
    if (!connected_ || open_kind_ != Segment::Kind::common) return std::numeric_limits<double>::quiet_NaN();
    return kernels::ramp_v(open_v0_, gain_at(open_t0_) * mean_slew_a_, t_s - open_t0_, params.electrical.va_floor_v);
}

kernels::Segment photodiode_array::open_segment(double t_s) const
{
    Segment s;
    s.kind = open_kind_;
    s.t0_s = open_t0_;
    s.t1_s = t_s;
    s.gain = gain_at(open_t0_);
    s.v0_common_v = open_v0_;
    s.slew_common_v_per_s = s.gain * mean_slew_a_;
    s.jump = open_jump_;
    return s;
}

void photodiode_array::close_open(double t_s)
{
    const Segment s = open_segment(t_s);
    // An empty separate stretch changes nothing; an empty common one with a
    // jump still re-decides the buffers, so it stays.
    if (t_s > open_t0_ || (s.kind == Segment::Kind::common && s.jump)) {
        pending_.push_back(s);
        if (on_segment) on_segment(s);
    }
}

void photodiode_array::split(double t_s)
{
    if (rc_phase_) {
        // The gain changes the quasi-static pattern: end this RC phase at t
        // and start a new one from the Va it leaves.
        materialise_rc(t_s);
        begin_rc_phase(t_s);
        return;
    }
    const double v = connected_ ? common_v(t_s) : 0.0;
    close_open(t_s);
    open(open_kind_, t_s, v, false);
}

kernels::PassSpec photodiode_array::pass_spec(bool store_va, const cv::Mat_<double>* va_end) const
{
    kernels::PassSpec spec;
    spec.load_va = !start_uniform_;
    spec.v_start_v = start_v_;
    spec.jump_at_start = start_jump_;
    spec.store_va = store_va;
    spec.window_end_s = window_end_s_;
    spec.va_floor_v = params.electrical.va_floor_v;
    spec.hysteresis_v = params.electrical.hysteresis_v;
    spec.v_mid_v = params.vth_uniform_v;
    spec.k_a_uniform = k_a_;
    spec.force_on = force_on;
    spec.va_end = va_end;
    return spec;
}

kernels::PassResult photodiode_array::flush(bool store_va, const cv::Mat_<double>* va_end)
{
    if (ahead_) {
        // The stretch advanced ahead ends here: as announced, or undone.
        ahead_ = false;
        bool same = va_end == nullptr && pending_.size() == ahead_segs_.size();
        for (std::size_t i = 0; same && i < pending_.size(); ++i) {
            const Segment &a = pending_[i], &b = ahead_segs_[i];
            same = a.kind == b.kind && a.t0_s == b.t0_s && a.t1_s == b.t1_s && a.gain == b.gain;
        }
        if (same) {
            pending_.clear();
            ++ahead_counts_.exact;
            if (on_planes_advanced) on_planes_advanced();
            return ahead_result_;
        }
        undo_open_ahead();
        ++ahead_counts_.undone;
    } else if (open_model_acts() && !watched_.empty()) {
        for (const Segment& s : pending_)
            if (s.kind == Segment::Kind::separate) {
                ++ahead_counts_.unannounced;
                break;
            }
    }
    if (open_model_acts()) {
        for (const Segment& s : pending_)
            if (s.kind == Segment::Kind::separate) return flush_open_model(va_end);
    }
    kernels::PassSpec spec = pass_spec(store_va, va_end);
    spec.segments = pending_;
    pending_.clear();
    ++passes_;
    const kernels::PassResult r = kernels::run_pass(planes_, spec);
    count_buffers(r.pixels_on);
    return r;
}

kernels::PassResult photodiode_array::flush_open_model(const cv::Mat_<double>* va_end)
{
    std::vector<Segment> segs;
    segs.swap(pending_);
    const kernels::PassResult r = run_open_model(segs, va_end, false);
    if (on_planes_advanced) on_planes_advanced();
    return r;
}

kernels::PassResult photodiode_array::run_open_model(const std::vector<Segment>& segs, const cv::Mat_<double>* va_end,
                                                     bool watch)
{
    // Runs of `separate` segments go to the switch model, everything else to
    // the plane pass, in order; Va is stored throughout.
    const cv::Mat_<double>& slew = slew_plane();
    bool first = true;
    bool last_was_pass = false;
    kernels::PassResult r;
    for (std::size_t i = 0; i < segs.size();) {
        const bool sep = segs[i].kind == Segment::Kind::separate;
        std::size_t j = i;
        while (j < segs.size() && (segs[j].kind == Segment::Kind::separate) == sep) ++j;
        kernels::PassSpec spec = pass_spec(true, va_end);
        if (!first) {
            spec.load_va = true;
            spec.jump_at_start = false;
        }
        if (!sep) spec.segments.assign(segs.begin() + std::ptrdiff_t(i), segs.begin() + std::ptrdiff_t(j));
        if (!sep || first) {
            // A run of the pass, or the materialisation of the start state
            // (common start voltage, buffer re-decision) before the open run.
            ++passes_;
            r = kernels::run_pass(planes_, spec);
            last_was_pass = !sep;
            if (!sep) common_before_open_ = segs[j - 1].kind == Segment::Kind::common;
        }
        if (sep) {
            const std::vector<Segment> run(segs.begin() + std::ptrdiff_t(i), segs.begin() + std::ptrdiff_t(j));
            open_model_->advance_open({planes_, slew, run, window_end_s_, params.vth_uniform_v,
                                       params.electrical.hysteresis_v, params.electrical.va_floor_v, force_on,
                                       watch ? &watched_ : nullptr, watch ? &tracks_ : nullptr, common_before_open_});
            common_before_open_ = false;
            last_was_pass = false;
        }
        first = false;
        i = j;
    }
    if (!last_was_pass) {
        // Sums of the end state (an empty pass changes nothing).
        kernels::PassSpec spec = pass_spec(true, nullptr);
        spec.load_va = true;
        spec.jump_at_start = false;
        r = kernels::run_pass(planes_, spec);
    }
    count_buffers(r.pixels_on);
    return r;
}

bool photodiode_array::advance_open_ahead(double t_end_s)
{
    if (ahead_ || !open_model_acts() || watched_.empty() || connected_ || rc_phase_ ||
        open_kind_ != Segment::Kind::separate || !(t_end_s > open_t0_))
        return false;
    // The segments the stretch will close: split at every gain breakpoint
    // inside it (sensor_chip::gain_breakpoint -> split), as close_open would.
    ahead_segs_.clear();
    Segment s = open_segment(t_end_s);
    for (const auto& g : gain_) {
        if (!(g.t_start_s > s.t0_s) || !(g.t_start_s < t_end_s)) continue;
        Segment c = s;
        c.t1_s = g.t_start_s;
        ahead_segs_.push_back(c);
        s.t0_s = g.t_start_s;
        s.gain = gain_at(s.t0_s);
        s.v0_common_v = 0.0;
        s.slew_common_v_per_s = s.gain * mean_slew_a_;
        s.jump = false;
    }
    ahead_segs_.push_back(s);
    // What the pass changes, to undo it if the stretch ends otherwise.
    planes_.va_v.copyTo(undo_.va);
    planes_.q_s.copyTo(undo_.q);
    planes_.on.copyTo(undo_.on);
    if (planes_.tint_s.empty())
        undo_.tint.release();
    else
        planes_.tint_s.copyTo(undo_.tint);
    undo_.act = act_;
    undo_.on_count = on_count_;
    undo_.passes = passes_;
    undo_.common_before_open = common_before_open_;
    undo_.carry = open_model_->save_open();
    ahead_before_ = pending_;
    std::vector<Segment> segs;
    segs.swap(pending_);
    segs.insert(segs.end(), ahead_segs_.begin(), ahead_segs_.end());
    ahead_result_ = run_open_model(segs, nullptr, true);
    ahead_ = true;
    ahead_end_s_ = t_end_s;
    return true;
}

void photodiode_array::undo_open_ahead()
{
    undo_.va.copyTo(planes_.va_v);
    undo_.q.copyTo(planes_.q_s);
    undo_.on.copyTo(planes_.on);
    if (!undo_.tint.empty()) undo_.tint.copyTo(planes_.tint_s);
    act_ = undo_.act;
    on_count_ = undo_.on_count;
    passes_ = undo_.passes;
    common_before_open_ = undo_.common_before_open;
    if (undo_.carry) open_model_->restore_open(*undo_.carry);
    pending_.insert(pending_.begin(), ahead_before_.begin(), ahead_before_.end());
}

void photodiode_array::count_buffers(std::int64_t on_now)
{
    act_.buffer_toggles += on_now > on_count_ ? on_now - on_count_ : on_count_ - on_now;
    on_count_ = on_now;
}

void photodiode_array::add_sharing_loss(const kernels::PassResult& r)
{
    // Weights are 1 with a uniform C_a, the node capacitances (F) otherwise.
    const double unit = planes_.c_a_f.empty() ? params.electrical.c_a_f : 1.0;
    act_.sharing_loss_j +=
        energy::sharing_loss_from_sums_j(r.weighted_va_sq_sum, r.weighted_va_sum, r.weight_sum, unit);
}

double photodiode_array::connect(double t_s)
{
    close_open(t_s);
    double mean;
    ++act_.pulses;
    if (pending_.empty() && start_uniform_ && !ahead_) {
        mean = start_v_;  // nothing happened since the last common start: no pass needed
    } else {
        const auto r = flush(!planes_.va_v.empty());
        add_sharing_loss(r);
        mean = r.mean_va();
    }
    // Every buffer now sees the mean (uniform threshold: each re-decides on it).
    const double h = 0.5 * params.electrical.hysteresis_v;
    const std::int64_t n = std::int64_t(planes_.width()) * planes_.height();
    if (mean > params.vth_uniform_v + h)
        count_buffers(n);
    else if (mean < params.vth_uniform_v - h)
        count_buffers(0);
    start_uniform_ = true;
    start_v_ = mean;
    start_jump_ = false;
    last_mean_v_ = mean;
    connected_ = true;
    open(Segment::Kind::common, t_s, mean, true);
    return mean;
}

void photodiode_array::disconnect(double t_s)
{
    const double v = common_v(t_s);
    close_open(t_s);
    connected_ = false;
    if (effects_.at_pulse_end || !switch_open_dv_v.empty()) {
        // kTC and charge injection: each node keeps its own noise / injected
        // charge when the switches open, so the planes are materialised here
        // and the next pass starts from them.
        flush(true);
        apply_switch_open();
    }
    open(Segment::Kind::separate, t_s, v, false);
}

void photodiode_array::apply_switch_open()
{
    if (!switch_open_dv_v.empty()) planes_.va_v += switch_open_dv_v;
    if (effects_.at_pulse_end) effects_.at_pulse_end(planes_.va_v);
    start_uniform_ = false;
    start_jump_ = true;  // the buffers see the jump
    if (on_va_jump) on_va_jump();
}

const cv::Mat_<double>& photodiode_array::slew_plane()
{
    // a_i = I_px,i * k_a,i at gain 1: constant within a frame, built once.
    if (!slew_valid_) {
        if (planes_.k_a.empty())
            cv::multiply(planes_.i_px_a, cv::Scalar(k_a_), slew_);
        else
            cv::multiply(planes_.i_px_a, planes_.k_a, slew_);
        slew_valid_ = true;
    }
    return slew_;
}

void photodiode_array::begin_rc_phase(double t_s)
{
    // Va is materialised in planes_.va_v at t_s.
    if (!rc_ || !rc_->finite()) SC_REPORT_ERROR("sehdr/photodiode_array", "RC phase without a finite switch model");
    rc_phase_ = true;
    rc_t0_ = t_s;
    rc_gain_ = gain_at(t_s);
    rc_settle_s_ = rc_->settle_time_s(planes_.va_v, slew_plane(), rc_gain_);
    last_transient_s_ = 0;
    open(Segment::Kind::transient, t_s, 0.0, false);
}

cv::Mat_<double> photodiode_array::rc_transient_va(double t_s) const
{
    if (!rc_phase_ || open_kind_ != Segment::Kind::transient) return {};
    cv::Mat_<double> va = planes_.va_v.clone();
    const double d = std::min(t_s, rc_t0_ + rc_settle_s_) - rc_t0_;
    if (d > 0) rc_->apply_closed(va, slew_, rc_gain_, d);
    return va;
}

double photodiode_array::rc_settle_end_s() const
{
    if (!rc_phase_ || open_kind_ != Segment::Kind::transient) return std::numeric_limits<double>::infinity();
    return rc_t0_ + rc_settle_s_;
}

void photodiode_array::end_rc_transient(double t_end_s)
{
    // Exact Va at t_end from the solver; the pass applies the transient
    // segment (buffers on the straight line between the two ends) and stores
    // the end Va.  pending_ is empty: the RC phase started on a flushed plane.
    const double d = t_end_s - rc_t0_;
    planes_.va_v.copyTo(va_end_);
    if (d > 0) rc_->apply_closed(va_end_, slew_plane(), rc_gain_, d);
    act_.sharing_loss_j +=
        energy::rc_dissipation_j(planes_.va_v, va_end_, params.electrical.c_a_f, slew_plane(), rc_gain_, d);
    last_transient_s_ = d;
    close_open(t_end_s);
    const auto r = flush(true, &va_end_);
    last_mean_v_ = r.mean_va();
    start_uniform_ = false;
    start_jump_ = false;
    // Settled: every node is the common ramp plus its own constant offset.
    open(Segment::Kind::settled, t_end_s, last_mean_v_, false);
}

void photodiode_array::settle_rc(double t_s)
{
    const double te = rc_settle_end_s();
    if (std::isfinite(te) && t_s >= te) end_rc_transient(te);
}

void photodiode_array::materialise_rc(double t_s)
{
    // Va at t_s in planes_.va_v, the RC phase closed.
    if (open_kind_ == Segment::Kind::transient) end_rc_transient(std::min(t_s, rc_t0_ + rc_settle_s_));
    close_open(t_s);  // the settled stretch (if any)
    if (!pending_.empty()) flush(true);
    start_uniform_ = false;
    start_jump_ = false;
    rc_phase_ = false;
}

void photodiode_array::connect_rc(double t_s, const switches::SwitchModel& model)
{
    rc_ = &model;
    close_open(t_s);
    ++act_.pulses;
    const auto r = flush(true);
    last_mean_v_ = r.mean_va();
    start_uniform_ = false;
    start_jump_ = false;
    connected_ = true;
    begin_rc_phase(t_s);
}

void photodiode_array::disconnect_rc(double t_s)
{
    materialise_rc(t_s);
    connected_ = false;
    if (effects_.at_pulse_end || !switch_open_dv_v.empty()) apply_switch_open();
    open(Segment::Kind::separate, t_s, 0.0, false);
}

const cv::Mat_<double>& photodiode_array::finish(double t_end_s)
{
    if (rc_phase_) {
        // GL_EN still high at readout: end the transient (if not yet done);
        // the settled stretch is applied by the pass below.
        if (open_kind_ == Segment::Kind::transient) end_rc_transient(std::min(t_end_s, rc_t0_ + rc_settle_s_));
        rc_phase_ = false;
    }
    close_open(t_end_s);
    const auto r = flush(!planes_.va_v.empty());
    // The buffer delay lets every pixel integrate d longer (see interval_update.hpp),
    // at the illumination of the start of the frame.
    const bool noisy = !effects_.vpx_reset_noise_v.empty() || bool(effects_.at_readout);
    // Each large photodiode integrates while its node's buffer is on: its q.
    const cv::Mat_<double> q_px = arch_->to_pixels(planes_.q_s);
    // With noise the rail is applied after it (the rail clips the noisy node).
    kernels::compute_vpx(i_pix_, q_px, params.electrical.v_reset_v, params.electrical.c_px_f,
                         noisy ? -std::numeric_limits<double>::infinity() : params.electrical.vpx_floor_v,
                         gain_.front().gain * params.electrical.buffer_delay_s, vpx_);
    vpx_bound_.release();
    if (open_model_acts()) {
        const auto* os = open_model_->open_stats();
        if (os && !os->q_error_s.empty())
            vpx_bound_ = i_pix_.mul(arch_->to_pixels(os->q_error_s)) / params.electrical.c_px_f;
        else
            vpx_bound_ = cv::Mat_<double>(i_pix_.size(), 0.0);  // no open stretch yet: nothing leaked
    }
    if (noisy) {
        if (!effects_.vpx_reset_noise_v.empty()) vpx_ += effects_.vpx_reset_noise_v;
        if (effects_.at_readout) effects_.at_readout(vpx_, q_px, i_pix_);
        cv::max(vpx_, params.electrical.vpx_floor_v, vpx_);
    }
    // Charge the next reset puts back: C_a·(Vrst − Va) per node and C_px·(Vrst − Vpx) per pixel.
    const double n = double(width()) * height();
    const double unit = planes_.c_a_f.empty() ? params.electrical.c_a_f : 1.0;
    const double qa = unit * (params.electrical.v_reset_v * r.weight_sum - r.weighted_va_sum);
    const double qpx = params.electrical.c_px_f * (params.electrical.v_reset_v * n - cv::sum(vpx_)[0]);
    act_.reset_charge_c = std::max(qa, 0.0) + std::max(qpx, 0.0);
    // The pixel-grid view of the node planes, for dumps and testbenches.
    if (!arch_->identity()) {
        pixel_view_.i_px_a = i_pix_;
        pixel_view_.q_s = q_px;
        pixel_view_.tint_s = planes_.tint_s.empty() ? cv::Mat_<double>() : arch_->to_pixels(planes_.tint_s);
        pixel_view_.va_v = planes_.va_v.empty() ? cv::Mat_<double>() : arch_->to_pixels(planes_.va_v);
    }
    open(Segment::Kind::separate, t_end_s, 0.0, false);
    return vpx_;
}

}  // namespace sehdr::sc
