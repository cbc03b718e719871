#include "rc/rc_config.hpp"

#include "rc/off_leakage.hpp"

#include <cmath>
#include <sstream>

namespace sehdr::rc {

namespace {

std::string num(double v)
{
    std::ostringstream s;
    s.precision(6);
    s << v;
    return s.str();
}

[[noreturn]] void fail(const std::string& key, double value, const std::string& why)
{
    throw config::ConfigError(key + " = " + num(value) + ": " + why);
}

void require_positive(const std::string& key, double v, const std::string& unit)
{
    if (!std::isfinite(v) || !(v > 0.0)) fail(key, v, "must be a finite value > 0 " + unit);
}

}  // namespace

void register_rc_params(config::Registry& reg, RcConfig& cfg)
{
    reg.add_real("switches.r_on", &cfg.r_on_ohm, 10e3)
        .unit("Ohm")
        .describe("On-resistance of one GL_EN switch between neighbouring Va nodes (rc model). "
                  "Estimate for a minimum-size 0.18 um transmission gate near mid-rail; "
                  "R_on*C_a sets the redistribution time constant (docs/models/switch_network_rc.md)")
        .range(0.0, 1e12)
        .open_below();
    reg.add_real("switches.mismatch_tolerance", &cfg.mismatch_tolerance_v, 1e-9)
        .unit("V")
        .describe("Target bound on the error of the conjugate-gradient solves of the mismatched "
                  "RC network (rc model with mismatch.enabled); the achieved bound is reported")
        .range(0.0, 1.0)
        .open_below();

    reg.add_bool("switches.charge_injection.enabled", &cfg.charge_injection.enabled, false)
        .describe("Apply GL_EN charge injection and clock feedthrough when the switches open "
                  "(border pattern: interior nodes touch 4 switches, edges 3, corners 2)");
    reg.add_real("switches.charge_injection.q_per_switch", &cfg.charge_injection.q_per_switch_c, -0.1e-15)
        .unit("C")
        .describe("Charge one opening switch leaves on each of the two nodes it connects "
                  "(half its channel charge plus overlap feedthrough; negative = electrons, "
                  "NMOS-dominated)")
        .range(-1e-12, 1e-12);
    reg.add_real("switches.charge_injection.sigma", &cfg.charge_injection.sigma_c, 0.005e-15)
        .unit("C")
        .describe("Standard deviation of that charge from switch to switch (threshold and "
                  "oxide mismatch), drawn once per switch and seeded")
        .range(0.0, 1e-12);
    reg.add_seed("switches.charge_injection.seed", &cfg.charge_injection.seed, 11)
        .describe("Seed of the random part of the charge injection");

    reg.add_real("mismatch.c_a_sigma_rel", &cfg.mismatch.c_a_sigma_rel, 0.01)
        .unit("1")
        .describe("Relative standard deviation of the Va node capacitance C_a from pixel to "
                  "pixel (applied when mismatch.enabled)")
        .range(0.0, 0.2);
    reg.add_real("mismatch.r_on_sigma_rel", &cfg.mismatch.r_on_sigma_rel, 0.05)
        .unit("1")
        .describe("Relative standard deviation of the switch on-resistance from switch to "
                  "switch (rc model, applied when mismatch.enabled)")
        .range(0.0, 0.5);
    reg.add_seed("mismatch.rc_seed", &cfg.mismatch.seed, 12).describe("Seed of the C_a and R_on mismatch planes");

    reg.add_real("switches.r_off", &cfg.off.r_off_ohm, std::numeric_limits<double>::infinity())
        .unit("Ohm")
        .describe("Off-resistance of each open GL_EN switch at switches.r_off_reference_temperature "
                  "(both switch models): between pulses the Va nodes stay tied to their neighbours "
                  "through it (inf = an ideal open switch: no leakage). At the die "
                  "temperature noise.temperature it is divided by 2^((T - T_ref)/T_double). "
                  "A minimum-size 0.18 um switch leaks about 1 pA at 1 V, i.e. ~1e12 Ohm "
                  "(docs/models/switch_off_leakage.md)")
        .range(0.0, std::numeric_limits<double>::infinity())
        .open_below()
        .allow_infinite();
    reg.add_real("switches.r_off_reference_temperature", &cfg.off.reference_k, 300.0)
        .unit("K")
        .describe("Temperature at which switches.r_off holds")
        .range(0.0, 1000.0)
        .open_below();
    reg.add_real("switches.r_off_doubling_temperature", &cfg.off.doubling_k, 10.0)
        .unit("K")
        .describe("Temperature rise that doubles the open-switch leakage (halves R_off); 10 K is the "
                  "usual figure for subthreshold plus junction leakage near room temperature")
        .range(0.0, 100.0)
        .open_below();
    reg.add_real("switches.r_off_step", &cfg.off.step_rel, 0.05)
        .unit("1")
        .describe("Largest sub-step of the between-pulse leakage solver, as a fraction of the fastest "
                  "node's leakage time C_a*R_off/4; its error bound is computed and reported")
        .range(0.0, 0.25)
        .open_below();
}

double effective_r_off_ohm(const OffLeakageConfig& off, double die_temperature_k)
{
    return r_off_at(off.r_off_ohm, die_temperature_k, off.reference_k, off.doubling_k);
}

void validate_rc(const RcConfig& cfg, double c_a_f, double pulse_width_s, double t_adj_s)
{
    require_positive("switches.r_on", cfg.r_on_ohm, "Ohm");
    require_positive("pixel.c_a", c_a_f, "F");
    require_positive("switches.pulse_width", pulse_width_s, "s");
    if (!std::isfinite(t_adj_s) || t_adj_s < 0.0) fail("sequencer.t_adj", t_adj_s, "must be a finite value >= 0 s");
    if (t_adj_s > 0.0 && pulse_width_s >= t_adj_s)
        throw config::ConfigError("switches.pulse_width = " + num(pulse_width_s) +
                                  " s overlaps the next pulse: it must be shorter than "
                                  "sequencer.t_adj = " +
                                  num(t_adj_s) + " s");
    require_positive("switches.mismatch_tolerance", cfg.mismatch_tolerance_v, "V");
    const auto& ci = cfg.charge_injection;
    if (!std::isfinite(ci.q_per_switch_c))
        fail("switches.charge_injection.q_per_switch", ci.q_per_switch_c, "must be finite");
    if (!std::isfinite(ci.sigma_c) || ci.sigma_c < 0.0)
        fail("switches.charge_injection.sigma", ci.sigma_c, "must be a finite value >= 0 C");
    const auto& mm = cfg.mismatch;
    if (!std::isfinite(mm.c_a_sigma_rel) || mm.c_a_sigma_rel < 0.0 || mm.c_a_sigma_rel > 0.2)
        fail("mismatch.c_a_sigma_rel", mm.c_a_sigma_rel, "must lie in [0, 0.2]");
    if (!std::isfinite(mm.r_on_sigma_rel) || mm.r_on_sigma_rel < 0.0 || mm.r_on_sigma_rel > 0.5)
        fail("mismatch.r_on_sigma_rel", mm.r_on_sigma_rel, "must lie in [0, 0.5]");
}

}  // namespace sehdr::rc
