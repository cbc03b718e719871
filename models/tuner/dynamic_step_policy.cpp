#include "tuner/dynamic_step_policy.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sehdr::tuner {

namespace {
constexpr double k_inf = std::numeric_limits<double>::infinity();
}

DynamicStepPolicy::DynamicStepPolicy(const TunerConfig& cfg, std::int64_t pixel_count, double t_max_s)
    : SearchPolicy(cfg, pixel_count, t_max_s)
{
    reset();
}

void DynamicStepPolicy::start_search(bool /*restart*/, double hint_s)
{
    step_s_ = dt_s_;
    dir_ = +1;
    lo_s_ = -k_inf;
    hi_s_ = k_inf;
    first_ = true;
    probe(hint_s);
}

bool DynamicStepPolicy::done(int dir) const
{
    // A small relative margin so that a bound exactly ΔT_adj away (after
    // rounding of the probe values) counts as reached.
    const double eps = 1e-9 * dt_s_;
    if (dir > 0) return best_t_s_ >= t_max_s_ || hi_s_ - best_t_s_ <= dt_s_ + eps;
    return best_t_s_ <= 0.0 || best_t_s_ - lo_s_ <= dt_s_ + eps;
}

bool DynamicStepPolicy::advance()
{
    for (int pass = 0; pass < 2; ++pass) {
        if (!done(dir_)) {
            const double bound = dir_ > 0 ? hi_s_ : lo_s_;
            double t = best_t_s_ + dir_ * step_s_;
            if (dir_ > 0 ? t >= bound : t <= bound) {  // never at or past a known-worse point
                step_s_ = 0.5 * std::abs(bound - best_t_s_);
                t = best_t_s_ + dir_ * step_s_;
            }
            if (probe(t)) {
                from_s_ = best_t_s_;
                return true;
            }
            // Clamped onto the best (at 0 or T_max): that side is done.
            (dir_ > 0 ? hi_s_ : lo_s_) = best_t_s_;
        }
        dir_ = -dir_;
        step_s_ = dt_s_;
        if (done(dir_)) return false;
    }
    return false;
}

bool DynamicStepPolicy::next_probe(double t_s, bool improved)
{
    if (first_) {
        first_ = false;
        return advance();
    }
    if (improved) {
        // The previous best is behind us and worse.
        if (dir_ > 0)
            lo_s_ = std::max(lo_s_, from_s_);
        else
            hi_s_ = std::min(hi_s_, from_s_);
        step_s_ *= 2.0;
    } else {
        if (dir_ > 0)
            hi_s_ = std::min(hi_s_, t_s);
        else
            lo_s_ = std::max(lo_s_, t_s);
        step_s_ *= 0.5;
    }
    return advance();
}

}  // namespace sehdr::tuner
