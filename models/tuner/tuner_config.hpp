// Host tuner settings: the paper's parameters plus one option for each point the
// reconstructed flowchart (docs/design.md §5) leaves open.
//
// Every member carries its default so that `TunerConfig{}` is the documented
// configuration even without a registry (unit tests of the policy use that).
// register_tuner_params() binds the same members to their dotted keys; the
// defaults below are the single source of both.
#pragma once

#include "tuner/tuner_variants.hpp"

#include <string>
#include <vector>

namespace sehdr::config {
class Registry;
}

namespace sehdr::tuner {

struct TunerConfig {
    // tuner.policy: "fixed" (T_adj never changes), "paper" (the flowchart), or
    // a search policy: "from_previous", "dynamic_step", "golden"
    // (docs/models/tuner.md).  The list is tuner_policy_names().
    PolicyKind policy = PolicyKind::paper;
    // tuner.sat_weight [-], >= 0: the search policies maximise
    // J = corr − sat_weight·sat/(W·H); the paper and fixed policies ignore it.
    double sat_weight = 1.0;
    // tuner.min_gain [-], >= 0: a search-policy frame improves only when its J
    // exceeds the best J by more than this (a flat optimum is not chased
    // through noise and quantisation: corr differences below ~1e-3 are
    // invisible in the image).
    double min_gain = 1e-3;
    // tuner.delta_t_adj [s]: the flowchart's step; the paper uses 800 µs.
    double delta_t_adj_s = 800e-6;
    // tuner.k1 [-], > 1: restart needs sat > k1·prev_sat (paper: 1.2).
    double k1 = 1.2;
    // tuner.k2 [-], in (0, 1): restart needs corr < k2·prev_corr (paper: 0.8).
    double k2 = 0.8;
    // tuner.criterion: the `corr` figure. "corr" = pinned-CDF correlation
    // (default), "emd", "ks", and the literal, degenerate "flat" and
    // "equalize_hist" readings (docs/models/tuner.md says why they fail).
    CriterionKind criterion = CriterionKind::corr;
    // tuner.histogram_bins [-]: 0 = the decision grid: one bin per ADC code up
    // to 8 bits, and above 8 bits the paper's 256 levels (each code's count
    // split across the 8-bit level edge it straddles, sat = the codes with
    // round(255·k/top) = 255), so that an ADC resolution change
    // alone does not change corr, sat or the loop's decisions; otherwise a
    // power of two not above 2^bits, so that every bin spans the same number of
    // codes and the flat ideal is really flat (sat = the top code).
    int histogram_bins = 0;
    // tuner.histogram_threads [-]: row bands histogrammed at once (counted
    // per band under cv::parallel_for_, then summed); 1 = a single pass over
    // the frame (the paper's way); 0 = auto (OpenCV's thread count, at most one band
    // per 32768 pixels).  Does not change any result, only the host compute time.
    int histogram_threads = 0;

    // --- ambiguous points of the flowchart (defaults documented in the doc) ---
    // tuner.locked_tracking: "hold" keeps prev_sat/prev_corr at the values of
    // the locked optimum, so a slow illumination drift accumulates until it
    // triggers a restart; "track" refreshes them with every locked frame, so
    // only a frame-to-frame jump can trigger one.
    LockedTracking locked_tracking = LockedTracking::hold;
    // tuner.cap_stops: true = an improving frame captured at T_adj = T_max
    // locks there at once (there is no larger value to try); false = literal
    // flowchart: T_adj stays at T_max and the next frame at the same value is
    // compared again (noise-free, it cannot improve, so it stops one frame later).
    bool cap_stops = false;
    // tuner.sat_compare / tuner.corr_compare: "strict" (sat < prev_sat,
    // corr > prev_corr: the paper's "reduce" and "better") or "non_strict"
    // (<=, >=).  Non-strict sat lets a scene without saturation tune on corr.
    Compare sat_compare = Compare::strict;
    Compare corr_compare = Compare::strict;
    // tuner.restart_rule: "both" (the paper's "concurrent increase of saturated
    // pixels and decrease of correlation") or "either".
    RestartRule restart_rule = RestartRule::both;
    // tuner.stale_frames: a frame captured with a T_adj other than the one under
    // evaluation (late write, duplicated frame) is "ignore"d (event "pending",
    // default) or "evaluate"d as if it had been captured with the commanded
    // value (the delay-unaware reading; stops early when writes land late).
    StaleFrames stale_frames = StaleFrames::ignore;
    // tuner.t_adj_match_tolerance [s]: |captured − commanded| at or below this
    // counts as the same T_adj (absorbs register quantisation); must stay below
    // delta_t_adj/2 so that neighbouring steps are never confused.
    double t_adj_match_tolerance_s = 1e-6;
};

// Every value tuner.policy accepts, in the order `sehdr params` lists them
// (the names of tuner_variants.hpp: the registry's choices and validate_tuner use them).
const std::vector<std::string>& tuner_policy_names();

// Registers every key above under "tuner." with default, unit, range and
// description.  Unknown policy/criterion/option strings are refused by the
// registry (add_choice).
void register_tuner_params(config::Registry& reg, TunerConfig& cfg);

// Cross-checks the registry cannot express and re-checks the ranges (a
// TunerConfig may be built in code): k1 > 1, 0 < k2 < 1, delta_t_adj > 0,
// histogram_bins 0 or a power of two >= 2, tolerance in [0, delta_t_adj/2),
// known choice strings.  Throws config::ConfigError naming the key.
void validate_tuner(const TunerConfig& cfg);

}  // namespace sehdr::tuner
