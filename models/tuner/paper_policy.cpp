#include "tuner/paper_policy.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace sehdr::tuner {

PaperPolicy::PaperPolicy(const TunerConfig& cfg, std::int64_t pixel_count, double t_max_s)
    : dt_s_(cfg.delta_t_adj_s),
      t_max_s_(t_max_s),
      k1_(cfg.k1),
      k2_(cfg.k2),
      tol_s_(cfg.t_adj_match_tolerance_s),
      pixels_(pixel_count),
      track_(cfg.locked_tracking == LockedTracking::track),
      cap_stops_(cfg.cap_stops),
      sat_strict_(cfg.sat_compare == Compare::strict),
      corr_strict_(cfg.corr_compare == Compare::strict),
      restart_both_(cfg.restart_rule == RestartRule::both),
      ignore_stale_(cfg.stale_frames == StaleFrames::ignore)
{
    validate_tuner(cfg);
    if (pixel_count <= 0) throw std::invalid_argument("PaperPolicy: pixel_count must be > 0");
    if (!(t_max_s > 0.0) || !std::isfinite(t_max_s))
        throw std::invalid_argument("PaperPolicy: T_max must be a finite time > 0 s");
    reset();
}

void PaperPolicy::reset()
{
    step_ = 0;
    prev_step_ = 0;
    prev_sat_ = pixels_ + 1;  // one over the most a frame can have: the first frame improves
    prev_corr_ = -std::numeric_limits<double>::infinity();
    locked_ = false;
}

double PaperPolicy::t_of(std::int64_t step) const { return std::min(static_cast<double>(step) * dt_s_, t_max_s_); }

bool PaperPolicy::improves(std::int64_t sat, double corr) const
{
    // NaN corr compares false: the tuning stops (documented).
    const bool s = sat_strict_ ? sat < prev_sat_ : sat <= prev_sat_;
    const bool c = corr_strict_ ? corr > prev_corr_ : corr >= prev_corr_;
    return s && c;
}

bool PaperPolicy::illumination_changed(std::int64_t sat, double corr) const
{
    // prev_sat = 0 makes k1·prev_sat = 0: any saturated pixel meets the sat half.
    const bool s = static_cast<double>(sat) > k1_ * static_cast<double>(prev_sat_);
    const bool c = corr < k2_ * prev_corr_;
    return restart_both_ ? (s && c) : (s || c);
}

Decision PaperPolicy::decision(const char* event) const
{
    Decision d;
    d.next_t_adj_s = t_of(step_);
    d.phase = locked_ ? Phase::locked : Phase::tuning;
    d.event = event;
    d.t_prev_s = t_of(prev_step_);
    d.prev_sat = prev_sat_;
    d.prev_corr = prev_corr_;
    return d;
}

Decision PaperPolicy::observe(const Observation& obs)
{
    // A frame captured with another T_adj than the one under evaluation says
    // nothing about it: wait for one that was (the write lands one frame late,
    // or the FPGA repeated a frame).
    if (ignore_stale_ && !(std::abs(obs.t_adj_captured_s - t_of(step_)) <= tol_s_)) return decision("pending");

    if (locked_) {
        if (illumination_changed(obs.sat_pixels, obs.corr)) {
            reset();
            return decision("restart");
        }
        if (track_) {
            prev_sat_ = obs.sat_pixels;
            prev_corr_ = obs.corr;
        }
        return decision("lock_hold");
    }

    if (!improves(obs.sat_pixels, obs.corr)) {
        step_ = prev_step_;  // the last improving value is the optimum
        locked_ = true;
        return decision("stop");
    }
    const bool at_cap = t_of(step_) >= t_max_s_;
    prev_step_ = step_;
    prev_sat_ = obs.sat_pixels;
    prev_corr_ = obs.corr;
    if (at_cap) {
        // Nothing larger to try.  Literal flowchart: T_adj stays at T_max and
        // is evaluated again; with cap_stops it locks now.
        if (cap_stops_) {
            locked_ = true;
            return decision("cap_stop");
        }
        return decision("cap");
    }
    ++step_;
    return decision(static_cast<double>(step_) * dt_s_ > t_max_s_ ? "cap" : "improve");
}

}  // namespace sehdr::tuner
