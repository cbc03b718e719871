// SwitchModel: the behaviour of the GL_EN switches joining neighbouring Va
// nodes, as a strategy owned by sc::switch_network (docs/models/switch_models.md).
//
// The photodiode array asks the model only what its planes need:
//  - closed switches: either the ideal limit (every node at the weighted mean
//    at once, `finite() == false`, handled by the array's exact common segment)
//    or the exact solution of the node grid's RC network over a stretch of
//    time (`apply_closed`) and the time after which its transient is below
//    1e-12 V (`settle_time_s`);
//  - open switches: a model may act on Va between pulses too (finite R_off,
//    off-leakage); `acts_when_open()` says whether it does and
//    `apply_open` advances Va over an open stretch.  The models here do not.
// Planes are on the node grid of the pixel architecture (one Va per node).
// Plain C++: no SystemC.
#pragma once

#include "switches/switch_kind.hpp"

#include <opencv2/core.hpp>

namespace sehdr::switches {

class SwitchModel {
public:
    virtual ~SwitchModel() = default;
    virtual Kind kind() const = 0;
    // False for ideal switches (instant weighted mean); true when closing them
    // starts an RC transient that apply_closed / settle_time_s describe.
    virtual bool finite() const = 0;
    // Replaces va (V) by its exact value after duration_s with closed switches,
    // the nodes slewing at gain * slew (V/s) meanwhile.
    virtual void apply_closed(cv::Mat_<double>& va, const cv::Mat_<double>& slew, double gain,
                              double duration_s) const = 0;
    // Duration after which every transient from va is below 1e-12 V (s).
    virtual double settle_time_s(const cv::Mat_<double>& va, const cv::Mat_<double>& slew, double gain) const = 0;
    // Open switches: whether the model changes Va between pulses, and how.
    virtual bool acts_when_open() const { return false; }
    virtual void apply_open(cv::Mat_<double>& /*va*/, const cv::Mat_<double>& /*slew*/, double /*gain*/,
                            double /*duration_s*/) const
    {}
};

// Ideal switches.
class IdealSwitches final : public SwitchModel {
public:
    Kind kind() const override { return Kind::ideal; }
    bool finite() const override { return false; }
    void apply_closed(cv::Mat_<double>&, const cv::Mat_<double>&, double, double) const override {}
    double settle_time_s(const cv::Mat_<double>&, const cv::Mat_<double>&, double) const override { return 0; }
};

}  // namespace sehdr::switches
