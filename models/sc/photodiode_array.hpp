// photodiode_array: both photodiodes' planes of the whole array.
//
// Owns the state planes and advances them analytically.  Segments (stretches
// with constant control state and illumination) are recorded as control
// edges arrive and applied lazily in one pass when a value is needed, see
// kernels/interval_update.hpp.  No process, no signal per pixel.
#pragma once

#include "kernels/derived_params.hpp"
#include "kernels/frame_effects.hpp"
#include "kernels/interval_update.hpp"
#include "pixel/pixel_architecture.hpp"
#include "stimuli/stimulus.hpp"
#include "switches/switch_model.hpp"

#include <systemc>

#include <functional>
#include <memory>
#include <vector>

namespace sehdr::sc {

// What the planes did in the frame in progress, for the energy model
// (models/energy): counted exactly at every pass, see docs/models/energy.md.
struct PlaneActivity {
    std::int64_t pulses = 0;
    double sharing_loss_j = 0;        // switch dissipation of every pulse (J)
    std::int64_t buffer_toggles = 0;  // changes of the enabled-buffer count between exact evaluations
    double reset_charge_c = 0;        // charge the next reset restores on both nodes (C), set by finish()
};

class photodiode_array : public sc_core::sc_module {
public:
    // Properties (set by sensor_chip before the first frame): the derived
    // parameters (config::derive), electrical constants and the uniform threshold.
    kernels::DerivedParams params;

    // Charge injection / clock feedthrough at every switch opening (falling
    // edge of GL_EN), as a fixed ΔV plane (V) added to Va; empty = off.
    cv::Mat_<double> switch_open_dv_v;

    // The paper's pixel (1x1) until set_architecture.
    explicit photodiode_array(sc_core::sc_module_name nm, int width, int height);

    // Pixel architecture (models/pixel): node grid, node drive, gating.
    void set_architecture(std::shared_ptr<const pixel::PixelArchitecture> arch);
    const pixel::PixelArchitecture& architecture() const { return *arch_; }

    int width() const { return arch_->pixel_width(); }  // pixel grid
    int height() const { return arch_->pixel_height(); }

    // RST falling edge: loads the frame's photocurrent and resets every node.
    // `window_end_s` = T_max - buffer delay (on-time counts before it).
    void begin_frame(const stimuli::FrameStimulus& stim, double window_end_s, bool keep_va_plane,
                     const kernels::FrameEffects& fx = {});
    // Times below are seconds from the start of integration.
    // Illumination breakpoint: closes the open segment at t and reopens it
    // with the new gain (sensor_chip calls it at every gain segment start).
    void split(double t_s);
    // GL_EN rising edge with ideal switches: applies pending segments, returns
    // the capacitance-weighted mean of Va that every node now takes.
    double connect(double t_s);
    // GL_EN falling edge with ideal switches: the nodes separate.
    void disconnect(double t_s);
    // Finite switches (docs/models/switch_network_rc.md, section 4): at the
    // rising edge Va is materialised and the RC phase starts; while its modes
    // decay (at most settle time, 1e-12 V) it is a `transient` segment whose
    // end Va the switch model gives exactly and whose buffers follow the
    // straight line between the two ends; after that a `settled` segment (each
    // node at the common ramp plus its quasi-static offset, exact).  At the
    // falling edge the charge-injection ΔV and at_pulse_end are applied to Va.
    // The switch model belongs to switch_network; the array uses it for the
    // phase (it must outlive the phase).
    void connect_rc(double t_s, const switches::SwitchModel& model);
    void disconnect_rc(double t_s);
    // End of the transient of the RC phase in progress (s from the start of
    // integration; +inf when none is in progress), and the call that ends it
    // (sensor_chip schedules it so probes see the settled ramp; every other
    // entry point also ends it lazily).
    double rc_settle_end_s() const;
    void settle_rc(double t_s);
    // Va of the whole grid at t_s inside the RC transient in progress (the
    // solver's exact modal solution from the transient's start; one solve per
    // call), for display samples of probes.  Empty when no transient is open.
    cv::Mat_<double> rc_transient_va(double t_s) const;
    // Va at the end of the transient just closed (probes mirror it).
    const cv::Mat_<double>& rc_transient_end_v() const { return va_end_; }
    // Statistics of the last RC phase: transient length actually simulated
    // and its settle time (s).
    double last_rc_transient_s() const { return last_transient_s_; }
    double last_rc_settle_s() const { return rc_settle_s_; }
    // Called whenever Va jumps outside a segment (charge injection, kTC at a
    // falling edge): probes re-read their node and re-decide their buffer.
    std::function<void()> on_va_jump;
    // End of integration: applies everything up to t_end, returns Vpx.
    const cv::Mat_<double>& finish(double t_end_s);

    // The segment in progress, as it would close at t_s (for probes' live values).
    kernels::Segment open_segment(double t_s) const;
    // Characterization mode: every buffer forced to enable integration.
    bool force_on = false;
    // Current common voltage while connected (ideal), for traces and probes.
    bool connected() const { return connected_; }
    double common_v(double t_s) const;
    double last_mean_v() const { return last_mean_v_; }
    double mean_slew_a_v_per_s() const { return mean_slew_a_; }
    double gain_at(double t_s) const;
    const std::vector<stimuli::GainSegment>& gain_segments() const { return gain_; }

    // Values probes need (gain 1): the Va node's slew and threshold (node
    // coordinates) and the large photodiode's slew (pixel coordinates).
    double slew_a(int nx, int ny) const
    {
        return planes_.i_px_a(ny, nx) * (planes_.k_a.empty() ? k_a_ : planes_.k_a(ny, nx));
    }
    double slew_px(int x, int y) const { return i_pix_(y, x) / params.electrical.c_px_f; }
    double threshold_v(int nx, int ny) const
    {
        return planes_.vth_v.empty() ? params.vth_uniform_v : planes_.vth_v(ny, nx);
    }

    // Read access for dumps and tests (valid after finish()): the node-grid
    // state, and its pixel-grid view (i_px_a, q_s, tint_s, va_v of each
    // pixel's node; the node planes themselves for the paper's pixel).
    const kernels::ArrayPlanes& planes() const { return planes_; }
    const kernels::ArrayPlanes& pixel_planes() const { return arch_->identity() ? planes_ : pixel_view_; }
    const cv::Mat_<double>& pixel_current() const { return i_pix_; }
    kernels::ArrayPlanes& planes_mut() { return planes_; }
    const cv::Mat_<double>& vpx() const { return vpx_; }
    // Per pixel, the certified bound of |ΔVpx| (V) that the open-switch
    // model's on-time bound gives, I_px·q_error/C_px: of the noise-free Vpx
    // (shot noise is drawn on the model's q); 0 before any open stretch.
    // Empty when the open switches do not act (switches.r_off = inf).  Valid
    // after finish().
    const cv::Mat_<double>& vpx_bound() const { return vpx_bound_; }
    std::int64_t passes_run() const { return passes_; }
    const PlaneActivity& activity() const { return act_; }
    // Segments closed since the last pass, for probes that mirror the pass.
    const std::vector<kernels::Segment>& pending() const { return pending_; }

    // Called for every closed segment (probes follow the same arithmetic).
    std::function<void(const kernels::Segment&)> on_segment;

    // The switch model's open-switch behaviour (SwitchModel::acts_when_open,
    // e.g. off-leakage): when it acts, runs of between-pulse segments are
    // advanced by the model instead of the per-node ramps, and the Va plane is
    // kept.  switch_network sets it with its model (it must outlive the array's use).
    void set_open_model(const switches::SwitchModel* m) { open_model_ = m; }
    bool open_model_acts() const { return open_model_ && open_model_->acts_when_open(); }
    // Called after a pass in which the open-switch model advanced the planes:
    // probes take the planes' state (their own ramps do not see the coupling).
    std::function<void()> on_planes_advanced;

    // Nodes (node grid, e.g. the probes') whose trajectory between pulses the
    // open-switch model reports (switches::OpenTrack), in this order.
    void set_watched_nodes(std::vector<cv::Point> nodes) { watched_ = std::move(nodes); }
    // The open stretch in progress (GL_EN low since the last falling edge or
    // the frame start) will end at t_end_s (the next GL_EN rising edge or the
    // readout, from the sequencer's fixed schedule).  With an open-switch
    // model that acts and watched nodes, the planes are advanced over it now
    // by the same pass the next GL_EN rising edge would run (so the planes are
    // bit for bit the same) and open_tracks() gives the watched nodes' exact
    // trajectory before SystemC time reaches its events.  If the stretch does
    // not end as announced (other segments, another end time), the planes go
    // back to their state here and the pass runs lazily, as without it.
    // Returns whether the stretch was advanced ahead.
    bool advance_open_ahead(double t_end_s);
    // The watched nodes' tracks while a stretch advanced ahead is in progress; null otherwise.
    const std::vector<switches::OpenTrack>* open_tracks() const { return ahead_ ? &tracks_ : nullptr; }
    double open_ahead_end_s() const { return ahead_end_s_; }
    // Open stretches with watched nodes: advanced ahead and confirmed (exact
    // probes), advanced ahead but ended otherwise (undone, lazy), and never
    // announced (lazy: probes follow their own ramp between passes).
    struct OpenAheadCounts {
        std::int64_t exact = 0, undone = 0, unannounced = 0;
    };
    const OpenAheadCounts& open_ahead_counts() const { return ahead_counts_; }

private:
    kernels::PassResult flush(bool store_va, const cv::Mat_<double>* va_end = nullptr);
    kernels::PassResult flush_open_model(const cv::Mat_<double>* va_end);
    kernels::PassResult run_open_model(const std::vector<kernels::Segment>& segs, const cv::Mat_<double>* va_end,
                                       bool watch);
    void undo_open_ahead();
    kernels::PassSpec pass_spec(bool store_va, const cv::Mat_<double>* va_end) const;
    void close_open(double t_s);
    const cv::Mat_<double>& slew_plane();
    void begin_rc_phase(double t_s);
    void end_rc_transient(double t_end_s);
    void materialise_rc(double t_s);
    void apply_switch_open();
    void open(kernels::Segment::Kind kind, double t_s, double v0, bool jump);

    void count_buffers(std::int64_t on_now);
    void add_sharing_loss(const kernels::PassResult& r);

    kernels::FrameEffects effects_;
    PlaneActivity act_;
    std::int64_t on_count_ = 0;  // enabled buffers at the last exact evaluation
    std::shared_ptr<const pixel::PixelArchitecture> arch_;
    kernels::ArrayPlanes planes_;      // node grid (planes_.i_px_a: node current)
    cv::Mat_<double> i_pix_;           // large photodiodes' effective current (A), pixel grid
    kernels::ArrayPlanes pixel_view_;  // pixel-grid view when the node grid differs
    cv::Mat_<double> vpx_;
    cv::Mat_<double> vpx_bound_;  // see vpx_bound()
    std::vector<stimuli::GainSegment> gain_{{0.0, 1.0}};
    std::vector<kernels::Segment> pending_;
    double k_a_ = 0;          // 1/(m*C_a)
    double mean_slew_a_ = 0;  // V/s at gain 1
    const double* last_i_data_ = nullptr;
    // Open segment.
    kernels::Segment::Kind open_kind_ = kernels::Segment::Kind::separate;
    double open_t0_ = 0;
    double open_v0_ = 0;  // common: node voltage at open_t0_
    bool open_jump_ = false;
    bool connected_ = false;
    // Start of the next pass.
    bool start_uniform_ = true;
    double start_v_ = 0;
    bool start_jump_ = true;
    double last_mean_v_ = 0;
    double window_end_s_ = 0;
    std::int64_t passes_ = 0;
    // Finite RC.
    const switches::SwitchModel* rc_ = nullptr;  // switch_network's model, during an RC phase
    bool rc_phase_ = false;                      // an RC phase (GL_EN high, rc) is in progress
    double rc_t0_ = 0, rc_gain_ = 1, rc_settle_s_ = 0, last_transient_s_ = 0;
    cv::Mat_<double> va_end_;  // Va at the end of the transient (solver output)
    cv::Mat_<double> slew_;    // gain-1 slew plane a_i (V/s), built once per frame
    bool slew_valid_ = false;
    const switches::SwitchModel* open_model_ = nullptr;  // switch_network's model
    // Open stretch advanced ahead (advance_open_ahead).
    std::vector<cv::Point> watched_;
    bool ahead_ = false;
    double ahead_end_s_ = 0;
    std::vector<kernels::Segment> ahead_segs_;    // the separate segments announced
    std::vector<kernels::Segment> ahead_before_;  // pending segments the ahead pass consumed
    // The last segment run was `common` (every Va one node): the open model's
    // error bound may restart from its weighted mean (switches::OpenStretch).
    bool common_before_open_ = false;
    kernels::PassResult ahead_result_;
    std::vector<switches::OpenTrack> tracks_;
    struct AheadUndo {
        cv::Mat_<double> va, q, tint;
        cv::Mat_<std::uint8_t> on;
        PlaneActivity act;
        std::int64_t on_count = 0, passes = 0;
        bool common_before_open = false;
        std::unique_ptr<switches::OpenCarry> carry;
    } undo_;
    OpenAheadCounts ahead_counts_;
};

}  // namespace sehdr::sc
