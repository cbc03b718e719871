#include "tuner/fixed_policy.hpp"

#include <cmath>
#include <stdexcept>

namespace sehdr::tuner {

FixedPolicy::FixedPolicy(double t_adj_s) : t_adj_s_(t_adj_s)
{
    if (!(t_adj_s >= 0.0) || !std::isfinite(t_adj_s))
        throw std::invalid_argument("FixedPolicy: T_adj must be a finite time >= 0 s");
}

Decision FixedPolicy::observe(const Observation& obs)
{
    Decision d;
    d.next_t_adj_s = t_adj_s_;
    d.phase = Phase::fixed;
    d.event = "fixed";
    d.t_prev_s = t_adj_s_;
    d.prev_sat = obs.sat_pixels;
    d.prev_corr = obs.corr;
    return d;
}

}  // namespace sehdr::tuner
