// Parameters of the finite-resistance switch network (docs/design.md §3–4).
//
// models/config registers `switches.model`, `switches.pulse_width` and `pixel.c_a`;
// this file owns the keys that only the RC model, its mismatch and the switch
// charge injection use.  Every value is SI; estimates and their sources are in
// docs/models/switch_network_rc.md.
#pragma once

#include "config/param_registry.hpp"

#include <cmath>
#include <cstdint>
#include <limits>

namespace sehdr::rc {

struct ChargeInjectionConfig {
    bool enabled = false;              // switches.charge_injection.enabled
    double q_per_switch_c = -0.1e-15;  // charge one opening switch leaves on EACH of its two nodes (C)
    double sigma_c = 0.005e-15;        // random part of that charge, per switch, σ (C)
    std::uint64_t seed = 11;           // switches.charge_injection.seed
};

struct RcMismatchConfig {
    double c_a_sigma_rel = 0.01;   // mismatch.c_a_sigma_rel: σ(C_a)/C_a per node (–)
    double r_on_sigma_rel = 0.05;  // mismatch.r_on_sigma_rel: σ(R_on)/R_on per switch (–)
    std::uint64_t seed = 12;       // mismatch.rc_seed
};

// Open-switch leakage between pulses (docs/models/switch_off_leakage.md).
struct OffLeakageConfig {
    double r_off_ohm = std::numeric_limits<double>::infinity();  // switches.r_off at the reference temperature (Ω)
    double reference_k = 300.0;                                  // switches.r_off_reference_temperature (K)
    double doubling_k = 10.0;  // switches.r_off_doubling_temperature: leakage ×2 per this (K)
    double step_rel = 0.05;    // switches.r_off_step: largest solver sub-step × κ (–)
    bool finite() const { return std::isfinite(r_off_ohm); }
};

struct RcConfig {
    double r_on_ohm = 10e3;              // switches.r_on: on-resistance of one switch (Ω)
    double mismatch_tolerance_v = 1e-9;  // switches.mismatch_tolerance: CG target (V)
    ChargeInjectionConfig charge_injection;
    RcMismatchConfig mismatch;
    OffLeakageConfig off;
};

// Registers switches.r_on, switches.mismatch_tolerance,
// switches.charge_injection.{enabled,q_per_switch,sigma,seed} and
// mismatch.{c_a_sigma_rel,r_on_sigma_rel,rc_seed} and
// switches.{r_off,r_off_reference_temperature,r_off_doubling_temperature,r_off_step},
// bound to `cfg`.
void register_rc_params(config::Registry& reg, RcConfig& cfg);

// switches.r_off at the die temperature (noise.temperature): leakage ×2 per
// switches.r_off_doubling_temperature above switches.r_off_reference_temperature.
double effective_r_off_ohm(const OffLeakageConfig& off, double die_temperature_k);

// Cross-key checks that need values owned by others (C_a from pixel.c_a, the
// pulse width and T_adj from the lead's keys).  Throws config::ConfigError
// naming the key: non-positive or non-finite switches.r_on, pixel.c_a or
// switches.pulse_width; a pulse that overlaps the next one (pulse_width >=
// t_adj while t_adj > 0, named switches.pulse_width with sequencer.t_adj);
// negative sigmas; non-finite charges; non-positive tolerance.
void validate_rc(const RcConfig& cfg, double c_a_f, double pulse_width_s, double t_adj_s);

}  // namespace sehdr::rc
