#include "switches/switch_factory.hpp"

#include "rc/mismatch_redistributor.hpp"
#include "rc/rc_redistributor.hpp"
#include "switches/rc_switches.hpp"

#include <stdexcept>

namespace sehdr::switches {

std::unique_ptr<SwitchModel> make_switch_model(Kind kind, const NodeGrid& g, const rc::RcConfig& rc, bool mismatch)
{
    switch (kind) {
    case Kind::ideal: return std::make_unique<IdealSwitches>();
    case Kind::rc:
        if (mismatch) {
            auto s = std::make_unique<rc::MismatchedRcRedistributor>(
                g.c_a_plane.empty() ? cv::Mat_<double>(g.height, g.width, g.c_a_f) : g.c_a_plane,
                rc::make_conductances(g.width, g.height, rc.r_on_ohm, rc.mismatch.r_on_sigma_rel, rc.mismatch.seed),
                rc.mismatch_tolerance_v);
            return std::make_unique<RcSwitches<rc::MismatchedRcRedistributor>>(std::move(s), g.va_floor_v);
        }
        return std::make_unique<RcSwitches<rc::RcRedistributor>>(
            std::make_unique<rc::RcRedistributor>(g.width, g.height, rc.r_on_ohm, g.c_a_f), g.va_floor_v);
    }
    throw std::logic_error("make_switch_model: unknown switch model");
}

}  // namespace sehdr::switches
