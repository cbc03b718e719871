// Finite-R_on switches (docs/models/switch_models.md): the exact RC
// redistribution of models/rc on the node grid, uniform (DCT / mirrored DFT)
// or with C_a / R_on mismatch (DCT-preconditioned CG).
#pragma once

#include "switches/switch_model.hpp"

#include <memory>

namespace sehdr::switches {

template <class Solver>
class RcSwitches final : public SwitchModel {
public:
    RcSwitches(std::unique_ptr<Solver> solver, double va_floor_v) : solver_(std::move(solver))
    {
        solver_->set_va_floor(va_floor_v);
    }
    Kind kind() const override { return Kind::rc; }
    bool finite() const override { return true; }
    void apply_closed(cv::Mat_<double>& va, const cv::Mat_<double>& slew, double gain, double duration_s) const override
    {
        solver_->apply(va, slew, gain, duration_s);
    }
    double settle_time_s(const cv::Mat_<double>& va, const cv::Mat_<double>& slew, double gain) const override
    {
        return solver_->settle_time_s(va, slew, gain);
    }
    Solver& solver() const { return *solver_; }

private:
    std::unique_ptr<Solver> solver_;  // its workspaces change on every solve
};

}  // namespace sehdr::switches
