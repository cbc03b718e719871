#include "tuner/search_policy.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace sehdr::tuner {

SearchPolicy::SearchPolicy(const TunerConfig& cfg, std::int64_t pixel_count, double t_max_s)
    : dt_s_(cfg.delta_t_adj_s),
      t_max_s_(t_max_s),
      k1_(cfg.k1),
      k2_(cfg.k2),
      tol_s_(cfg.t_adj_match_tolerance_s),
      sat_weight_(cfg.sat_weight),
      min_gain_(cfg.min_gain),
      pixels_(pixel_count),
      track_(cfg.locked_tracking == LockedTracking::track),
      restart_both_(cfg.restart_rule == RestartRule::both),
      ignore_stale_(cfg.stale_frames == StaleFrames::ignore)
{
    validate_tuner(cfg);
    if (pixel_count <= 0) throw std::invalid_argument("search policy: pixel_count must be > 0");
    if (!(t_max_s > 0.0) || !std::isfinite(t_max_s))
        throw std::invalid_argument("search policy: T_max must be a finite time > 0 s");
}

double SearchPolicy::objective(std::int64_t sat, double corr) const
{
    return corr - sat_weight_ * static_cast<double>(sat) / static_cast<double>(pixels_);
}

double SearchPolicy::clamp_t(double t_s) const { return std::clamp(t_s, 0.0, t_max_s_); }

bool SearchPolicy::probe(double t_s)
{
    const double t = clamp_t(t_s);
    if (have_best_ && std::abs(t - best_t_s_) <= tol_s_) return false;
    target_s_ = t;
    return true;
}

void SearchPolicy::reset()
{
    locked_ = false;
    have_best_ = false;
    best_t_s_ = 0.0;
    best_j_ = -std::numeric_limits<double>::infinity();
    best_sat_ = pixels_ + 1;
    best_corr_ = -std::numeric_limits<double>::infinity();
    ref_sat_ = best_sat_;
    ref_corr_ = best_corr_;
    target_s_ = 0.0;
    start_search(false, 0.0);
}

bool SearchPolicy::illumination_changed(std::int64_t sat, double corr) const
{
    const bool s = static_cast<double>(sat) > k1_ * static_cast<double>(ref_sat_);
    const bool c = corr < k2_ * ref_corr_;
    return restart_both_ ? (s && c) : (s || c);
}

Decision SearchPolicy::decision(const char* event) const
{
    Decision d;
    d.next_t_adj_s = target_s_;
    d.phase = locked_ ? Phase::locked : Phase::tuning;
    d.event = event;
    d.t_prev_s = best_t_s_;
    d.prev_sat = locked_ ? ref_sat_ : best_sat_;
    d.prev_corr = locked_ ? ref_corr_ : best_corr_;
    return d;
}

Decision SearchPolicy::observe(const Observation& obs)
{
    if (ignore_stale_ && !(std::abs(obs.t_adj_captured_s - target_s_) <= tol_s_)) return decision("pending");

    if (locked_) {
        if (illumination_changed(obs.sat_pixels, obs.corr)) {
            const double hint = best_t_s_;
            locked_ = false;
            have_best_ = false;
            best_j_ = -std::numeric_limits<double>::infinity();
            best_sat_ = pixels_ + 1;
            best_corr_ = -std::numeric_limits<double>::infinity();
            start_search(true, hint);
            // A search that begins where this frame was captured (from the last
            // optimum) uses it as its first measurement: one frame sooner.
            if (!(std::abs(obs.t_adj_captured_s - target_s_) <= tol_s_)) return decision("restart");
            evaluate(obs);
            return decision("restart");
        }
        if (track_) {
            ref_sat_ = obs.sat_pixels;
            ref_corr_ = obs.corr;
        }
        return decision("lock_hold");
    }

    return decision(evaluate(obs));
}

const char* SearchPolicy::evaluate(const Observation& obs)
{
    const double t = target_s_;
    const double j = objective(obs.sat_pixels, obs.corr);
    // NaN J compares false: never the best (the first frame is, whatever it is).
    const bool improved = !have_best_ || j > best_j_ + min_gain_;
    if (improved) {
        have_best_ = true;
        best_t_s_ = t;
        best_j_ = j;
        best_sat_ = obs.sat_pixels;
        best_corr_ = obs.corr;
    }
    if (next_probe(t, improved)) return improved ? "improve" : "worse";
    locked_ = true;
    target_s_ = best_t_s_;
    ref_sat_ = best_sat_;
    ref_corr_ = best_corr_;
    return "stop";
}

}  // namespace sehdr::tuner
