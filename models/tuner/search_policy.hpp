// Shared machinery of the search policies (from_previous, dynamic_step,
// golden): the scalar objective, pending frames, the locked phase and its
// restart test.  Each subclass only says which T_adj to try next.
//
// Objective (docs/models/tuner.md, "Search policies"):
//     J = corr − tuner.sat_weight · sat / (W·H)
// larger is better; a frame "improves" when its J exceeds the best J of the
// current search by more than tuner.min_gain (default 1e-3).  With sat_weight = 1 a saturated fraction f costs
// as much corr as f: a frame that halves the clipped area at a small corr
// loss improves, and a frame that clips 0.1 % more pixels while corr rises by
// more than 0.001 improves too (which is how these policies get past the hump
// where sat first rises with T_adj).
//
// Common rules:
//   - a frame captured with another T_adj than the probe under evaluation
//     (within tuner.t_adj_match_tolerance) is "pending" and changes nothing;
//   - every probe is clamped to [0, T_max]; a probe equal to the best point is
//     not taken (it would only repeat a measurement);
//   - locked: the reference is the best frame's own sat and corr (the frame
//     that locked); tuner.locked_tracking, k1, k2 and tuner.restart_rule are
//     read exactly as by the paper policy; a restart calls start_search() with
//     the last optimum as the hint.
#pragma once

#include "tuner/policy.hpp"

#include <cstdint>

namespace sehdr::tuner {

class SearchPolicy : public Policy {
public:
    Decision observe(const Observation& obs) final;
    void reset() final;
    double initial_command_s() const final { return target_s_; }

    // Introspection (tests, trace).
    bool locked() const { return locked_; }
    double best_t_adj_s() const { return best_t_s_; }
    double objective(std::int64_t sat, double corr) const;

protected:
    SearchPolicy(const TunerConfig& cfg, std::int64_t pixel_count, double t_max_s);

    // Begin a search: set the first probe with probe().  `restart` is false at
    // init (hint_s = 0) and true after an illumination change (hint_s = the
    // last optimum).
    virtual void start_search(bool restart, double hint_s) = 0;
    // The frame at the current probe was measured; best_* already include it
    // (`improved` says whether it became the best).  Set the next probe with
    // probe(), or return false to lock at the best point.
    virtual bool next_probe(double t_s, bool improved) = 0;

    // Sets the next T_adj to evaluate (clamped to [0, T_max]); returns false,
    // changing nothing, when the clamped value is the best point already
    // measured (nothing to learn there).
    bool probe(double t_s);
    double clamp_t(double t_s) const;

    double dt_s_, t_max_s_;
    double best_t_s_ = 0.0;
    double best_j_ = 0.0;
    bool have_best_ = false;

private:
    Decision decision(const char* event) const;
    // Measures the frame at the current probe; returns its event.
    const char* evaluate(const Observation& obs);
    bool illumination_changed(std::int64_t sat, double corr) const;

    double k1_, k2_, tol_s_, sat_weight_, min_gain_;
    std::int64_t pixels_;
    bool track_, restart_both_, ignore_stale_;
    double target_s_ = 0.0;
    std::int64_t best_sat_ = 0;
    double best_corr_ = 0.0;
    std::int64_t ref_sat_ = 0;  // locked reference
    double ref_corr_ = 0.0;
    bool locked_ = false;
};

}  // namespace sehdr::tuner
