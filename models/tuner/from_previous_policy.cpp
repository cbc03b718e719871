#include "tuner/from_previous_policy.hpp"

namespace sehdr::tuner {

FromPreviousPolicy::FromPreviousPolicy(const TunerConfig& cfg, std::int64_t pixel_count, double t_max_s)
    : SearchPolicy(cfg, pixel_count, t_max_s)
{
    reset();
}

void FromPreviousPolicy::start_search(bool /*restart*/, double hint_s)
{
    origin_s_ = clamp_t(hint_s);
    dir_ = +1;
    left_origin_ = false;
    first_ = true;
    probe(origin_s_);
}

bool FromPreviousPolicy::next_probe(double /*t_s*/, bool improved)
{
    if (first_) {  // T0 measured: climb up first
        first_ = false;
        if (probe(best_t_s_ + dt_s_)) return true;
        dir_ = -1;
        return probe(best_t_s_ - dt_s_);
    }
    if (improved) {
        left_origin_ = true;
        return probe(best_t_s_ + dir_ * dt_s_);
    }
    // Failed: the other direction is worth a look only if the climb never left T0.
    if (dir_ > 0 && !left_origin_) {
        dir_ = -1;
        return probe(best_t_s_ - dt_s_);
    }
    return false;
}

}  // namespace sehdr::tuner
