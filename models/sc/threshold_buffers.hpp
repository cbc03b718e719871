// threshold_buffers: the per-pixel digital buffers watching Va.
//
// Each buffer is an inverter-type comparator with threshold Vth_i = Vmid +
// offset (+ a per-pixel part under mismatch), optional hysteresis and
// propagation delay.  Their state lives in the array's `on` plane and is
// advanced by the plane pass; this module holds the parameters and the
// outputs of probed pixels, which are real signals for the VCD.
#pragma once

#include "kernels/derived_params.hpp"

#include <systemc>

#include <deque>
#include <string>

namespace sehdr::sc {

class threshold_buffers : public sc_core::sc_module {
public:
    // Properties: the derived parameters (uniform threshold, hysteresis, delay).
    kernels::DerivedParams params;

    explicit threshold_buffers(sc_core::sc_module_name nm) : sc_core::sc_module(nm) {}

    double uniform_threshold_v() const { return params.vth_uniform_v; }
    kernels::Thresholds thresholds(double vth_v) const { return params.thresholds(vth_v); }

    // Output of a probed pixel's buffer (after its delay), traced in the VCD.
    sc_core::sc_signal<bool, sc_core::SC_UNCHECKED_WRITERS>& add_probe_output(const std::string& name)
    {
        outputs_.emplace_back(name.c_str(), true);
        return outputs_.back();
    }

private:
    // Written by the chip's edge, breakpoint and sampling processes (never two
    // different values in one delta: they all evaluate the same exact state).
    std::deque<sc_core::sc_signal<bool, sc_core::SC_UNCHECKED_WRITERS>> outputs_;
};

}  // namespace sehdr::sc
