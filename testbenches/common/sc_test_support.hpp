// Helpers shared by the test executables.
#pragma once

#include <cstdlib>
#include <filesystem>

#include <string>
#include <unistd.h>
#include <vector>

namespace sehdr::testing {

// Declares that a SystemC report containing `substring` is expected: it is
// displayed instead of failing the test.
void expect_sc_report(const std::string& substring);

// ../shared beside the checkout, or empty when absent (fresh clone): tests that
// need it call SKIP_WITHOUT_SHARED().
inline std::filesystem::path shared_dir()
{
#ifdef SEHDR_SHARED_DIR
    std::filesystem::path p(SEHDR_SHARED_DIR);
    if (std::filesystem::is_directory(p / "scenes")) return p;
#endif
    return {};
}

// What this process's tests wrote under the temp directory.  sc_catch_main.cpp
// removes it when every test passed and keeps it, named, when one failed: a
// suite run must not leave tens of MB behind each time.
inline std::vector<std::filesystem::path>& scratch_paths()
{
    static std::vector<std::filesystem::path> paths;
    return paths;
}
inline const std::filesystem::path& remove_on_success(const std::filesystem::path& p)
{
    scratch_paths().push_back(p);
    return p;
}

// A fresh, empty scratch directory for one test.
inline std::filesystem::path scratch_dir(const std::string& name)
{
    // Per process: several checkouts may run the suite on one machine at once.
    auto p = std::filesystem::temp_directory_path() / ("sehdr-test-" + name + "-" + std::to_string(::getpid()));
    std::filesystem::remove_all(p);
    std::filesystem::create_directories(p);
    return remove_on_success(p);
}

}  // namespace sehdr::testing

// Catch2 2.x has no SKIP: report and return, visibly.
#define SKIP_WITHOUT_SHARED()                                                                                          \
    do {                                                                                                               \
        if (sehdr::testing::shared_dir().empty()) {                                                                    \
            WARN("SKIPPED: ../shared/scenes is absent (fresh clone); this test needs it");                             \
            return;                                                                                                    \
        }                                                                                                              \
    } while (0)
