// The shipped GTKWave files match what the model writes.
#include "sc/host_tuner.hpp"

#include <catch2/catch.hpp>

#include <fstream>
#include <sstream>
#include <string>

#ifndef SEHDR_SOURCE_DIR
#define SEHDR_SOURCE_DIR "."
#endif

namespace {
std::vector<std::pair<int, std::string>> read_translate(const std::string& name)
{
    std::ifstream in(std::string(SEHDR_SOURCE_DIR) + "/waveforms/" + name);
    REQUIRE(in);
    std::vector<std::pair<int, std::string>> out;
    std::string line;
    while (std::getline(in, line)) {
        if (line.empty() || line[0] == '#') continue;
        std::istringstream ss(line);
        int code;
        std::string text;
        ss >> code >> text;
        out.emplace_back(code, text);
    }
    return out;
}
}  // namespace

TEST_CASE("GTKWave translate files name every tuner phase and event code the VCD holds", "[system][vcd][gtkw]")
{
    CHECK(read_translate("tuner_phase.txt") == sehdr::sc::tuner_phase_codes());
    CHECK(read_translate("tuner_event.txt") == sehdr::sc::tuner_event_codes());
    // Every event the shipped policies emit has its own code.
    for (const char* e : {"improve", "stop", "restart", "pending", "lock_hold", "cap", "cap_stop", "fixed", "worse"})
        CHECK(sehdr::sc::tuner_code(sehdr::sc::tuner_event_codes(), e) != 99);
}

TEST_CASE("GTKWave save file: every traced probe signal, fixed scales and the translate files", "[system][vcd][gtkw]")
{
    std::ifstream in(std::string(SEHDR_SOURCE_DIR) + "/waveforms/sehdr_default.gtkw");
    REQUIRE(in);
    std::stringstream ss;
    ss << in.rdbuf();
    const std::string g = ss.str();
    for (const char* s : {"SystemC.chip.v_mid", "SystemC.host.event[31:0]", "SystemC.host.phase[31:0]",
                          "^1 waveforms/tuner_phase.txt", "^1 waveforms/tuner_event.txt"})
        CHECK(g.find(s) != std::string::npos);
    for (const char* p : {"dark", "mid", "bright"})
        for (const char* n : {"va", "vpx"}) {
            const std::string name = std::string("SystemC.chip.probe.") + p + "." + n;
            const auto at = g.find("\n" + name + "\n");
            REQUIRE(at != std::string::npos);
            // The flags line before it: real, interpolated, whole-dump (fixed 0..Vrst) scale.
            const auto fl = g.rfind("\n@", at);
            const long flags = std::stol(g.substr(fl + 2, at - fl - 2), nullptr, 16);
            CHECK((flags & 0x40000) != 0);  // TR_REAL
            CHECK((flags & 0x10000) != 0);  // TR_ANALOG_INTERPOLATED
            CHECK((flags & 0x80000) != 0);  // TR_ANALOG_FULLSCALE
        }
}
