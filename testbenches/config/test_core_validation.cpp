// Cross-key checks of the core configuration.
#include "config/sim_config.hpp"

#include <catch2/catch.hpp>

using namespace sehdr::config;
using Catch::Contains;

TEST_CASE("core validation: the defaults are consistent", "[config]")
{
    Registry r;
    CoreConfig c;
    register_core_params(r, c);
    CHECK_NOTHROW(validate_core(c));
}

TEST_CASE("core validation: inconsistent values name every key involved", "[config]")
{
    Registry r;
    CoreConfig c;
    register_core_params(r, c);
    auto expect = [&](auto mutate, const std::vector<std::string>& words) {
        CoreConfig k = c;
        mutate(k);
        try {
            validate_core(k);
            FAIL("accepted");
        } catch (const ConfigError& e) {
            for (const auto& w : words) CHECK_THAT(std::string(e.what()), Contains(w));
        }
    };
    expect([](CoreConfig& k) { k.pixel.v_mid_v = 1.6; }, {"pixel.v_mid", "pixel.v_reset"});
    expect([](CoreConfig& k) { k.pixel.v_mid_v = 0.0; }, {"pixel.v_mid", "pixel.va_floor"});
    expect([](CoreConfig& k) { k.adc.v_sat_v = 1.6; }, {"adc.v_dark", "adc.v_sat"});
    expect(
        [](CoreConfig& k) {
            k.sequencer.t_adj_s = 1e-6;
            k.switches.pulse_width_s = 1e-6;
        },
        {"switches.pulse_width", "sequencer.t_adj"});
    expect([](CoreConfig& k) { k.sequencer.frame_period_s = 0.1; }, {"sequencer.frame_period", "readout"});
    expect([](CoreConfig& k) { k.sequencer.t_adj_s = 2.0000005e-3; }, {"sequencer.t_adj", "nanoseconds"});
    // --vcd takes any path (written atomically beside its destination): not a config error.
    for (const char* v : {"../x.vcd", "/tmp/elsewhere/x", "trace"}) {
        CoreConfig k = c;
        k.output.vcd = v;
        CHECK_NOTHROW(validate_core(k));
    }
    expect([](CoreConfig& k) { k.output.probes = {{"p", 400, 3}}; }, {"output.probes", "outside"});
    expect([](CoreConfig& k) { k.buffers.offset_v = 0.8; }, {"buffers.offset"});
}

TEST_CASE("core validation: T_adj at or above T_max has no pulse, so the pulse width does not matter", "[config]")
{
    Registry r;
    CoreConfig c;
    register_core_params(r, c);
    c.sequencer.t_adj_s = 0.2;
    c.switches.pulse_width_s = 0.5;
    CHECK_NOTHROW(validate_core(c));
}
