#include "tuner/tuner_config.hpp"

#include "config/param_registry.hpp"

#include <cmath>
#include <limits>
#include <sstream>
#include <vector>

namespace sehdr::tuner {

namespace {

constexpr double k_inf = std::numeric_limits<double>::infinity();

[[noreturn]] void fail(const std::string& key, const std::string& what)
{
    throw config::ConfigError(key + ": " + what);
}

std::string show(double v)
{
    std::ostringstream os;
    os << v;
    return os.str();
}

// A TunerConfig built in code may hold a value outside its table (a cast).
template <class E>
void check_choice(const std::string& key, E v)
{
    if (!in_table(v))
        fail(key, "unknown value #" + std::to_string(int(v)) + " (expected one of: " + name_list_text<E>() + ")");
}

}  // namespace

const std::vector<std::string>& tuner_policy_names()
{
    static const std::vector<std::string> l = name_list<PolicyKind>();
    return l;
}

void register_tuner_params(config::Registry& reg, TunerConfig& cfg)
{
    const TunerConfig d;  // the defaults live in the struct's initialisers
    reg.add_enum("tuner.policy", &cfg.policy, d.policy, names(PolicyKind{}))
        .describe("host tuning policy: fixed (T_adj stays at sequencer.t_adj), paper "
                  "(the reconstructed flowchart of the paper's Fig. 4), from_previous "
                  "(fixed-step climb both ways from the last optimum), dynamic_step (step "
                  "doubles while improving, halves when not), golden (octave ladder, then "
                  "golden-section bracket); the last three maximise corr - "
                  "sat_weight*sat/(W*H)");
    reg.add_real("tuner.sat_weight", &cfg.sat_weight, d.sat_weight)
        .range(0.0, 1e6)
        .describe("search policies' objective J = corr - sat_weight*sat/(W*H): the corr "
                  "a saturated fraction of the frame is worth (ignored by paper and fixed)");
    reg.add_real("tuner.min_gain", &cfg.min_gain, d.min_gain)
        .range(0.0, 1.0)
        .describe("search policies: a frame improves only when its J exceeds the best J "
                  "so far by more than this (flat optima are not chased through noise)");
    reg.add_real("tuner.delta_t_adj", &cfg.delta_t_adj_s, d.delta_t_adj_s)
        .unit("s")
        .range(0.0, k_inf)
        .open_below()
        .describe("T_adj increment per improving frame (paper: 800 us)");
    reg.add_real("tuner.k1", &cfg.k1, d.k1)
        .range(1.0, k_inf)
        .open_below()
        .describe("restart sensitivity: locked restarts when sat > k1*prev_sat (and corr "
                  "test); k1 > 1 (paper: 1.2)");
    reg.add_real("tuner.k2", &cfg.k2, d.k2)
        .range(0.0, 1.0)
        .open_below()
        .open_above()
        .describe("restart sensitivity: locked restarts when corr < k2*prev_corr (and sat "
                  "test); 0 < k2 < 1 (paper: 0.8)");
    reg.add_enum("tuner.criterion", &cfg.criterion, d.criterion, names(CriterionKind{}))
        .describe("histogram quality figure used as corr: corr = correlation of the "
                  "origin-pinned cumulative histogram with the ideal linear CDF; emd = "
                  "1 - 2*W1 to uniform; ks = 1 - Kolmogorov-Smirnov distance; flat and "
                  "equalize_hist = literal readings of the paper (degenerate, for "
                  "demonstration)");
    reg.add_int("tuner.histogram_bins", &cfg.histogram_bins, d.histogram_bins)
        .range(0, 65536)
        .describe("histogram bins; 0 = one bin per ADC code up to 8 bits and, above, the "
                  "8-bit grid (each code's count split over the 8-bit levels it overlaps, sat = "
                  "codes k with round(255*k/top) = 255) so that "
                  "adc.bits alone does not change the loop's decisions; otherwise a power of "
                  "two not above 2^adc.bits (sat = top code)");
    reg.add_int("tuner.histogram_threads", &cfg.histogram_threads, d.histogram_threads)
        .range(0, 256)
        .describe("row bands histogrammed concurrently (counted per band, summed); 1 = "
                  "one pass; 0 = auto (OpenCV threads, >= 32768 pixels per band); "
                  "changes the host compute time only, never a result");
    reg.add_enum("tuner.locked_tracking", &cfg.locked_tracking, d.locked_tracking, names(LockedTracking{}))
        .describe("locked phase: hold = compare with the metrics of the locked optimum; "
                  "track = compare with the previous locked frame");
    reg.add_bool("tuner.cap_stops", &cfg.cap_stops, d.cap_stops)
        .describe("an improving frame captured at T_adj = T_max locks at once (true) or "
                  "T_adj stays at T_max and is evaluated again (false, literal flowchart)");
    reg.add_enum("tuner.sat_compare", &cfg.sat_compare, d.sat_compare, names(Compare{}))
        .describe("tuning improvement test on saturated pixels: strict (sat < prev_sat) "
                  "or non_strict (sat <= prev_sat)");
    reg.add_enum("tuner.corr_compare", &cfg.corr_compare, d.corr_compare, names(Compare{}))
        .describe("tuning improvement test on corr: strict (corr > prev_corr) or "
                  "non_strict (corr >= prev_corr)");
    reg.add_enum("tuner.restart_rule", &cfg.restart_rule, d.restart_rule, names(RestartRule{}))
        .describe("locked restart needs both the sat rise and the corr drop (paper) or "
                  "either");
    reg.add_enum("tuner.stale_frames", &cfg.stale_frames, d.stale_frames, names(StaleFrames{}))
        .describe("frames captured with a T_adj other than the one under evaluation (late "
                  "register write, duplicated frame): ignore (reported as pending) or "
                  "evaluate as if captured with the commanded T_adj");
    reg.add_real("tuner.t_adj_match_tolerance", &cfg.t_adj_match_tolerance_s, d.t_adj_match_tolerance_s)
        .unit("s")
        .range(0.0, k_inf)
        .describe("a frame's captured T_adj within this of the commanded value counts as "
                  "the same (register quantisation); below delta_t_adj/2");
}

void validate_tuner(const TunerConfig& c)
{
    check_choice("tuner.policy", c.policy);
    if (!(c.sat_weight >= 0.0 && c.sat_weight <= 1e6))
        fail("tuner.sat_weight", "must be in [0, 1e6], got " + show(c.sat_weight));
    if (!(c.min_gain >= 0.0 && c.min_gain <= 1.0)) fail("tuner.min_gain", "must be in [0, 1], got " + show(c.min_gain));
    check_choice("tuner.criterion", c.criterion);
    check_choice("tuner.locked_tracking", c.locked_tracking);
    check_choice("tuner.sat_compare", c.sat_compare);
    check_choice("tuner.corr_compare", c.corr_compare);
    check_choice("tuner.restart_rule", c.restart_rule);
    check_choice("tuner.stale_frames", c.stale_frames);
    // Written as negations so that NaN is refused too.
    if (!(c.delta_t_adj_s > 0.0) || !std::isfinite(c.delta_t_adj_s))
        fail("tuner.delta_t_adj", "must be a positive time in s, got " + show(c.delta_t_adj_s));
    if (!(c.k1 > 1.0) || !std::isfinite(c.k1))
        fail("tuner.k1", "must be > 1 (a restart needs an increase of saturated pixels), got " + show(c.k1));
    if (!(c.k2 > 0.0 && c.k2 < 1.0))
        fail("tuner.k2", "must be in (0, 1) (a restart needs a decrease of corr), got " + show(c.k2));
    const int b = c.histogram_bins;
    if (b != 0 && (b < 2 || b > 65536 || (b & (b - 1)) != 0))
        fail("tuner.histogram_bins",
             "must be 0 (one bin per code) or a power of two in [2, 65536], got " + std::to_string(b));
    if (c.histogram_threads < 0 || c.histogram_threads > 256)
        fail("tuner.histogram_threads", "must be in [0, 256] (0 = auto), got " + std::to_string(c.histogram_threads));
    if (!(c.t_adj_match_tolerance_s >= 0.0) || !(c.t_adj_match_tolerance_s < 0.5 * c.delta_t_adj_s))
        fail("tuner.t_adj_match_tolerance", "must be in [0, delta_t_adj/2) = [0, " + show(0.5 * c.delta_t_adj_s) +
                                                ") s, got " + show(c.t_adj_match_tolerance_s));
}

}  // namespace sehdr::tuner
