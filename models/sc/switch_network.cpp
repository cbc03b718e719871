#include "sc/switch_network.hpp"

namespace sehdr::sc {

switch_network::switch_network(sc_core::sc_module_name nm, photodiode_array& array)
    : sc_core::sc_module(nm), array_(array), model_(std::make_unique<switches::IdealSwitches>())
{
    array_.set_open_model(model_.get());
}

void switch_network::set_model(std::unique_ptr<switches::SwitchModel> m)
{
    if (!m) SC_REPORT_ERROR("sehdr/switch_network", "null switch model");
    model_ = std::move(m);
    array_.set_open_model(model_.get());  // open-switch behaviour between pulses (off-leakage)
}

double switch_network::close(double t_s)
{
    ++pulses_;
    if (model_->finite()) {
        array_.connect_rc(t_s, *model_);
        return array_.last_mean_v();
    }
    return array_.connect(t_s);
}

void switch_network::open(double t_s)
{
    if (model_->finite())
        array_.disconnect_rc(t_s);
    else
        array_.disconnect(t_s);
}

}  // namespace sehdr::sc
