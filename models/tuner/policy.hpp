// Tuning policies: from one frame's metrics to the next T_adj.
//
// Loop timing (docs/design.md §5): every Observation carries the T_adj its frame
// was captured with, which may lag the last value written (a write that lands
// after the next frame started applies one frame later; the FPGA may deliver
// two frames captured with one T_adj).  Policies reason with that value.
#pragma once

#include "config/name_table.hpp"
#include "tuner/tuner_config.hpp"

#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace sehdr::tuner {

struct Observation {
    std::int64_t frame = 0;         // frame counter (informative only)
    double t_adj_captured_s = 0.0;  // [s] T_adj the frame was captured with
    std::int64_t sat_pixels = 0;    // pixels at the top code
    double corr = 0.0;              // criterion value
};

// Tuner phase; the values are the codes of host.phase in the VCD.
enum class Phase : int { fixed = 0, tuning = 1, locked = 2 };

// The one name table of the phases (frames.csv, summary.json, the VCD's code table).
inline const config::NameTable<Phase>& names(Phase /*tag*/)
{
    static const config::NameTable<Phase> t{
        {Phase::fixed, "fixed"}, {Phase::tuning, "tuning"}, {Phase::locked, "locked"}};
    return t;
}
using config::name;

struct Decision {
    double next_t_adj_s = 0.0;   // [s] value to write to the FPGA now (write it every frame)
    Phase phase = Phase::fixed;  // tuning | locked (paper, searches) | fixed
    // What this frame did: "improve" (T_adj += ΔT_adj), "cap" (improved, next
    // T_adj clamped to T_max, still tuning), "cap_stop" (improved at T_max with
    // tuner.cap_stops: locked there), "stop" (no improvement: back to T_prev,
    // locked), "lock_hold" (locked, no illumination change), "restart"
    // (illumination change: tuning from T_adj = 0), "pending" (frame captured
    // with another T_adj than the one under evaluation: ignored), "fixed".
    std::string event;
    double t_prev_s = 0.0;      // [s] T_prev after this frame
    std::int64_t prev_sat = 0;  // prev_sat after this frame
    double prev_corr = 0.0;     // prev_corr after this frame (−inf right after init)
};

class Policy {
public:
    virtual ~Policy() = default;
    virtual std::string name() const = 0;
    virtual Decision observe(const Observation& obs) = 0;
    // Back to the initial state (paper: the flowchart's init).
    virtual void reset() = 0;
    // The T_adj the policy wants applied before it has seen any frame (write it
    // at start-up).  Not pure so that outside policies need not override it.
    virtual double initial_command_s() const { return 0.0; }
};

// cfg is validated (validate_tuner) first.  pixel_count = W·H (> 0); t_max_s =
// T_max (> 0), the cap of T_adj; initial_t_adj_s = sequencer.t_adj (>= 0), the
// value the FPGA holds at reset: the fixed policy keeps it; the paper policy
// starts from T_adj = 0 as the flowchart says and treats frames captured with
// another value as pending.
std::unique_ptr<Policy> make_policy(const TunerConfig& cfg, std::int64_t pixel_count, double t_max_s,
                                    double initial_t_adj_s);

// A fresh policy fed `log` in order: for the closed-loop system test (the T_adj
// sequence written must equal the replay of the flowchart on the logged metrics).
std::vector<Decision> replay(const TunerConfig& cfg, std::int64_t pixel_count, double t_max_s, double initial_t_adj_s,
                             const std::vector<Observation>& log);

}  // namespace sehdr::tuner
