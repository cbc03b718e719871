// RC parameters: registration with defaults and units, and validation errors
// naming the offending key.
#include "config/param_registry.hpp"
#include "rc/rc_config.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

using namespace sehdr;
using config::ConfigError;

namespace {
std::string error_of(const rc::RcConfig& c, double c_a, double pw, double t_adj)
{
    try {
        rc::validate_rc(c, c_a, pw, t_adj);
    } catch (const ConfigError& e) {
        return e.what();
    }
    return "no error";
}
}  // namespace

TEST_CASE("rc keys are registered with documented defaults and units")
{
    config::Registry reg;
    rc::RcConfig cfg;
    rc::register_rc_params(reg, cfg);
    CHECK(cfg.r_on_ohm == 10e3);
    const auto* p = reg.find("switches.r_on");
    REQUIRE(p);
    CHECK(p->unit_text() == "Ohm");
    CHECK_FALSE(p->description().empty());
    for (const char* k : {"switches.charge_injection.enabled", "switches.charge_injection.q_per_switch",
                          "switches.charge_injection.sigma", "switches.charge_injection.seed", "mismatch.c_a_sigma_rel",
                          "mismatch.r_on_sigma_rel", "mismatch.rc_seed", "switches.mismatch_tolerance"}) {
        INFO(k);
        REQUIRE(reg.find(k));
        CHECK_FALSE(reg.find(k)->description().empty());
    }
    reg.set("switches.r_on", "2.5e3", "--set");
    CHECK(cfg.r_on_ohm == 2.5e3);
    CHECK_THROWS_WITH(reg.set("switches.r_on", "0", "--set"), Catch::Contains("switches.r_on"));
    CHECK_THROWS_WITH(reg.set("mismatch.c_a_sigma_rel", "-0.1", "--set"), Catch::Contains("mismatch.c_a_sigma_rel"));
}

TEST_CASE("validate_rc names the key: non-positive r_on or c_a or pulse width and overlapping pulses")
{
    rc::RcConfig ok;
    CHECK(error_of(ok, 20e-15, 1e-6, 1e-3) == "no error");
    CHECK(error_of(ok, 20e-15, 1e-6, 0.0) == "no error");  // T_adj = 0: GL_EN always high
    rc::RcConfig bad_r = ok;
    bad_r.r_on_ohm = 0.0;
    CHECK_THAT(error_of(bad_r, 20e-15, 1e-6, 1e-3), Catch::Contains("switches.r_on"));
    bad_r.r_on_ohm = -1.0;
    CHECK_THAT(error_of(bad_r, 20e-15, 1e-6, 1e-3), Catch::Contains("switches.r_on"));
    CHECK_THAT(error_of(ok, 0.0, 1e-6, 1e-3), Catch::Contains("pixel.c_a"));
    CHECK_THAT(error_of(ok, -1e-15, 1e-6, 1e-3), Catch::Contains("pixel.c_a"));
    CHECK_THAT(error_of(ok, 20e-15, 0.0, 1e-3), Catch::Contains("switches.pulse_width"));
    const std::string overlap = error_of(ok, 20e-15, 1e-3, 1e-3);
    CHECK_THAT(overlap, Catch::Contains("switches.pulse_width"));
    CHECK_THAT(overlap, Catch::Contains("sequencer.t_adj"));
    rc::RcConfig bad_s = ok;
    bad_s.charge_injection.sigma_c = -1e-18;
    CHECK_THAT(error_of(bad_s, 20e-15, 1e-6, 1e-3), Catch::Contains("switches.charge_injection.sigma"));
}

TEST_CASE("switches.r_off: default inf, accepts inf spellings and finite values, rejects the rest")
{
    config::Registry reg;
    rc::RcConfig cfg;
    rc::register_rc_params(reg, cfg);
    CHECK(std::isinf(cfg.off.r_off_ohm));
    CHECK_FALSE(cfg.off.finite());
    const auto* p = reg.find("switches.r_off");
    REQUIRE(p);
    CHECK(p->unit_text() == "Ohm");
    CHECK(p->default_text() == "inf");
    CHECK(p->range_text() == "(0, inf]");
    for (const char* k :
         {"switches.r_off_reference_temperature", "switches.r_off_doubling_temperature", "switches.r_off_step"}) {
        INFO(k);
        REQUIRE(reg.find(k));
        CHECK_FALSE(reg.find(k)->description().empty());
        CHECK_FALSE(reg.find(k)->unit_text().empty());
    }
    reg.set("switches.r_off", "1e14", "--set");
    CHECK(cfg.off.r_off_ohm == 1e14);
    for (const char* t : {"inf", ".inf", "+Inf", "infinity"}) {
        reg.set("switches.r_off", t, "--set");
        CHECK(std::isinf(cfg.off.r_off_ohm));
    }
    for (const char* t : {"0", "-1e12", "nan", "-inf", "1e12x"}) {
        INFO(t);
        try {
            reg.set("switches.r_off", t, "--set");
            FAIL("accepted");
        } catch (const ConfigError& e) {
            CHECK(std::string(e.what()).find("switches.r_off") != std::string::npos);
        }
    }
    // Keys without allow_infinite still refuse infinity.
    try {
        reg.set("switches.r_on", "inf", "--set");
        FAIL("accepted");
    } catch (const ConfigError& e) {
        CHECK(std::string(e.what()).find("switches.r_on") != std::string::npos);
    }
}

TEST_CASE("switches.r_off at the die temperature: leakage x2 per doubling temperature")
{
    rc::OffLeakageConfig off;
    off.r_off_ohm = 1e14;
    off.reference_k = 300;
    off.doubling_k = 10;
    CHECK(rc::effective_r_off_ohm(off, 300) == 1e14);
    CHECK(rc::effective_r_off_ohm(off, 330) == Approx(1e14 / 8).epsilon(1e-14));
    CHECK(rc::effective_r_off_ohm(off, 290) == Approx(2e14).epsilon(1e-14));
    off.r_off_ohm = std::numeric_limits<double>::infinity();
    CHECK(std::isinf(rc::effective_r_off_ohm(off, 400)));
}
