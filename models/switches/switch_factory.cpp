#include "switches/switch_factory.hpp"

#include "rc/mismatch_redistributor.hpp"
#include "rc/rc_redistributor.hpp"
#include "switches/leaky_switches.hpp"
#include "switches/rc_switches.hpp"

#include <cmath>
#include <stdexcept>

namespace sehdr::switches {

namespace {

std::unique_ptr<SwitchModel> closed_model(Kind kind, const NodeGrid& g, const rc::RcConfig& rc, bool mismatch)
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

}  // namespace

std::unique_ptr<SwitchModel> make_switch_model(Kind kind, const NodeGrid& g, const rc::RcConfig& rc, bool mismatch,
                                               double die_temperature_k)
{
    auto closed = closed_model(kind, g, rc, mismatch);
    const double r_off = rc::effective_r_off_ohm(rc.off, die_temperature_k);
    if (!std::isfinite(r_off)) return closed;
    rc::OffLeakageNetwork net{g.width, g.height, r_off, g.c_a_f, mismatch ? g.c_a_plane : cv::Mat_<double>(), {}};
    auto solver = std::make_unique<rc::OffLeakageSolver>(std::move(net), rc::OffLeakageOptions{rc.off.step_rel});
    return std::make_unique<LeakySwitches>(std::move(closed), std::move(solver));
}

}  // namespace sehdr::switches
