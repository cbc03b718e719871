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
        const rc::LeakageReport rep = open_->advance(lp, in, st);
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

    const SwitchModel& closed_model() const { return *closed_; }
    rc::OffLeakageSolver& solver() const { return *open_; }

private:
    std::unique_ptr<SwitchModel> closed_;
    std::unique_ptr<rc::OffLeakageSolver> open_;  // its bound and workspaces change on every stretch
    std::unique_ptr<OpenStats> stats_;
};

}  // namespace sehdr::switches
