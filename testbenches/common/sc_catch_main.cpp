// One main for every test executable: Catch2 runs from sc_main so that a
// TEST_CASE may elaborate and simulate SystemC (once per process: ctest runs
// each TEST_CASE in its own process through catch_discover_tests).
//
// As in VCML's test harness, every SystemC warning or error is a test failure:
// a model that warns is a model that did something its author did not intend.
#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>

#include "sc_test_support.hpp"

#include <systemc>

#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

namespace {

std::vector<std::string>& expected_reports()
{
    static std::vector<std::string> v;
    return v;
}

void failing_report_handler(const sc_core::sc_report& rep, const sc_core::sc_actions& actions)
{
    const auto sev = rep.get_severity();
    if (sev >= sc_core::SC_WARNING) {
        const std::string msg = std::string(rep.get_msg_type()) + ": " + rep.get_msg();
        for (const auto& e : expected_reports())
            if (msg.find(e) != std::string::npos) {
                sc_core::sc_report_handler::default_handler(rep, sc_core::SC_DISPLAY);
                return;
            }
        FAIL_CHECK("SystemC report (" << (sev == sc_core::SC_WARNING ? "warning" : "error") << "): " << msg);
    }
    sc_core::sc_report_handler::default_handler(rep,
                                                actions & ~sc_core::SC_THROW & ~sc_core::SC_STOP & ~sc_core::SC_ABORT);
}

}  // namespace

namespace sehdr::testing {
// A test that provokes a warning on purpose declares it first.
void expect_sc_report(const std::string& substring) { expected_reports().push_back(substring); }
}  // namespace sehdr::testing

int sc_main(int argc, char* argv[])
{
    setenv("OPENCV_IO_ENABLE_OPENEXR", "1", 0);  // OpenCV 4.6 refuses EXR unless asked
    sc_core::sc_set_time_resolution(1, sc_core::SC_PS);
    sc_core::sc_report_handler::set_handler(failing_report_handler);
    sc_core::sc_report_handler::set_actions("/IEEE_Std_1666/deprecated", sc_core::SC_DO_NOTHING);
    const int failed = Catch::Session().run(argc, argv);
    // The tests' scratch files: gone after a pass, kept to inspect after a failure.
    for (const auto& p : sehdr::testing::scratch_paths()) {
        if (failed != 0) {
            std::cerr << "test scratch kept: " << p.string() << "\n";
            continue;
        }
        std::error_code ec;
        std::filesystem::remove_all(p, ec);
    }
    return failed;
}
