// Switches with a finite off-resistance (switches.r_off, docs/models/switch_off_leakage.md):
// any switch model's closed behaviour, and between pulses the Va nodes of the
// node grid stay tied to their neighbours through R_off, advanced by the
// certified solver of rc/off_leakage.hpp.
//
// While GL_EN is high R_off is in parallel with R_on (ideal: an ideal short)
// and is neglected there: R_on/R_off < 1e-6 for every value of interest.
#pragma once

#include "rc/off_leakage.hpp"
#include "switches/switch_model.hpp"

#include <algorithm>
#include <memory>
#include <utility>
#include <vector>

namespace sehdr::switches {

class LeakySwitches final : public SwitchModel {
public:
    LeakySwitches(std::unique_ptr<SwitchModel> closed, std::unique_ptr<rc::OffLeakageSolver> open)
        : closed_(std::move(closed)), open_(std::move(open)), stats_(std::make_unique<OpenStats>())
    {
        stats_->r_off_ohm = open_->r_off_ohm();
    }
    Kind kind() const override { return closed_->kind(); }
    bool finite() const override { return closed_->finite(); }
    void apply_closed(cv::Mat_<double>& va, const cv::Mat_<double>& slew, double gain, double duration_s) const override
    {
        closed_->apply_closed(va, slew, gain, duration_s);
    }
    double settle_time_s(const cv::Mat_<double>& va, const cv::Mat_<double>& slew, double gain) const override
    {
        return closed_->settle_time_s(va, slew, gain);
    }
    bool acts_when_open() const override { return true; }
    void advance_open(const OpenStretch& run) const override
    {
        kernels::ArrayPlanes& P = run.planes;
        std::vector<rc::LeakageStretch> st;
        st.reserve(run.segments.size());
        for (const auto& s : run.segments) st.push_back({s.t1_s - s.t0_s, s.gain, run.window_end_s - s.t0_s});
        OpenStats& S = *stats_;
        if (S.q_error_s.rows != P.height() || S.q_error_s.cols != P.width())
            S.q_error_s = cv::Mat_<double>(P.height(), P.width(), 0.0);
        const rc::LeakagePlanes lp{&P.va_v, &P.on, &P.q_s, P.tint_s.empty() ? nullptr : &P.tint_s, &S.q_error_s};
        const rc::LeakageInputs in{&run.slew_v_per_s, P.vth_v.empty() ? nullptr : &P.vth_v,
                                   run.vth_uniform_v, run.hysteresis_v,
                                   run.va_floor_v,    run.force_on};
        if (run.watch && run.tracks) {
            // The watched nodes' start state, then every sub-step the planes follow.
            open_->set_watched(*run.watch);
            run.tracks->assign(run.watch->size(), {});
            for (std::size_t k = 0; k < run.watch->size(); ++k) {
                const cv::Point n = (*run.watch)[k];
                (*run.tracks)[k].v0_v = P.va_v(n.y, n.x);
                (*run.tracks)[k].q0_s = P.q_s(n.y, n.x);
                (*run.tracks)[k].on0 = P.on(n.y, n.x) != 0;
            }
        } else if (!open_->watched_steps().empty()) {
            open_->set_watched({});
        }
        const rc::LeakageReport rep =
            open_->advance(lp, in, st, run.after_common ? rc::BoundStart::weighted_mean : rc::BoundStart::max);
        if (run.watch && run.tracks)
            for (std::size_t k = 0; k < run.watch->size(); ++k) {
                auto& ramps = (*run.tracks)[k].ramps;
                ramps.reserve(open_->watched_steps()[k].size());
                for (const rc::WatchedStep& w : open_->watched_steps()[k])
                    ramps.push_back({run.segments[std::size_t(w.stretch)].t0_s + w.t_s, w.h_s, w.gain, w.window_s,
                                     w.v0_v, w.sigma_v_per_s, w.v1_v, w.q1_s, w.on1});
            }
        S.substeps += rep.substeps;
        S.va_bound_v = rep.va_bound_v;
        S.max_q_error_s = std::max(S.max_q_error_s, rep.max_q_error_s);
        S.clipped_charge_c += rep.clipped_charge_c;
    }
    void begin_open_frame() const override
    {
        open_->reset_bound();
        OpenStats& S = *stats_;
        S.substeps = 0;
        S.va_bound_v = S.max_q_error_s = S.clipped_charge_c = 0;
        if (!S.q_error_s.empty()) S.q_error_s.setTo(0.0);
    }
    const OpenStats* open_stats() const override { return stats_.get(); }
    std::unique_ptr<OpenCarry> save_open() const override
    {
        auto c = std::make_unique<Carry>();
        c->stats = *stats_;
        c->stats.q_error_s = stats_->q_error_s.clone();
        c->solver = open_->carry();
        return c;
    }
    void restore_open(const OpenCarry& carry) const override
    {
        const auto& c = dynamic_cast<const Carry&>(carry);
        *stats_ = c.stats;
        stats_->q_error_s = c.stats.q_error_s.clone();
        open_->restore(c.solver);
    }

    const SwitchModel& closed_model() const { return *closed_; }
    rc::OffLeakageSolver& solver() const { return *open_; }

private:
    struct Carry final : OpenCarry {
        OpenStats stats;
        rc::OffLeakageSolver::Carry solver;
    };
    std::unique_ptr<SwitchModel> closed_;
    std::unique_ptr<rc::OffLeakageSolver> open_;  // its bound and workspaces change on every stretch
    std::unique_ptr<OpenStats> stats_;
};

}  // namespace sehdr::switches
