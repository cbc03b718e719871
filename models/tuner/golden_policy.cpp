#include "tuner/golden_policy.hpp"

#include <algorithm>
#include <cmath>

namespace sehdr::tuner {

namespace {
constexpr double k_golden = 0.3819660112501051;  // (3 − √5)/2
}

GoldenPolicy::GoldenPolicy(const TunerConfig& cfg, std::int64_t pixel_count, double t_max_s)
    : SearchPolicy(cfg, pixel_count, t_max_s)
{
    ladder_.push_back(0.0);
    for (double t = dt_s_; t < t_max_s_; t *= 2.0) ladder_.push_back(t);
    ladder_.push_back(t_max_s_);
    reset();
}

void GoldenPolicy::start_search(bool /*restart*/, double /*hint_s*/)
{
    rung_ = 0;
    best_rung_ = 0;
    bracketing_ = false;
    probe(ladder_[0]);
}

bool GoldenPolicy::golden_probe()
{
    // Tolerance: ΔT_adj, or 1/16 of the bracket's midpoint (T_adj matters on a
    // roughly logarithmic scale: the pulses come every T_adj).
    if (!(b_ - a_ > std::max(dt_s_, (a_ + b_) / 16.0))) return false;
    const double x = (b_ - m_ >= m_ - a_) ? m_ + k_golden * (b_ - m_) : m_ - k_golden * (m_ - a_);
    return probe(x);  // false when x coincides with m (degenerate bracket): done
}

bool GoldenPolicy::next_probe(double t_s, bool improved)
{
    if (!bracketing_) {
        if (improved) best_rung_ = rung_;
        if (++rung_ < ladder_.size()) {
            probe(ladder_[rung_]);
            return true;
        }
        bracketing_ = true;
        a_ = ladder_[best_rung_ == 0 ? 0 : best_rung_ - 1];
        m_ = ladder_[best_rung_];
        b_ = ladder_[std::min(best_rung_ + 1, ladder_.size() - 1)];
        return golden_probe();
    }
    // Golden-section update of the triple with the probe x = t_s.
    if (improved) {
        (t_s > m_ ? a_ : b_) = m_;
        m_ = t_s;
    } else {
        (t_s > m_ ? b_ : a_) = t_s;
    }
    return golden_probe();
}

}  // namespace sehdr::tuner
