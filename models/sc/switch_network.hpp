// switch_network: the GL_EN-controlled switches joining every Va node to
// its four neighbours.
//
// It owns the switch model (models/switches: ideal, rc, rc with mismatch) and
// drives the array's planes through it.  `ideal`: closing them makes all Va
// one node at the capacitance-weighted mean at once.  `rc`: finite R_on,
// solved exactly (models/rc) while the modes decay, then each node is the
// common ramp plus its quasi-static offset; buffers follow the straight line
// between the transient's two ends (error bound in
// docs/models/switch_network_rc.md, section 4).
#pragma once

#include "sc/photodiode_array.hpp"
#include "switches/switch_model.hpp"

#include <systemc>

#include <memory>

namespace sehdr::sc {

class switch_network : public sc_core::sc_module {
public:
    switch_network(sc_core::sc_module_name nm, photodiode_array& array);

    // The switch model (switches::make_switch_model); ideal until set.
    void set_model(std::unique_ptr<switches::SwitchModel> m);
    const switches::SwitchModel& model() const { return *model_; }
    switches::Kind model_kind() const { return model_->kind(); }
    bool finite() const { return model_->finite(); }

    // GL_EN edges (seconds from the start of integration).  Returns the mean
    // the nodes take at a rising edge.
    double close(double t_s);
    void open(double t_s);
    std::int64_t pulses() const { return pulses_; }

private:
    photodiode_array& array_;
    std::unique_ptr<switches::SwitchModel> model_;
    std::int64_t pulses_ = 0;
};

}  // namespace sehdr::sc
