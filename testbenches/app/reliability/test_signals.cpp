// SIGINT, SIGTERM, SIGHUP: the staging folder is removed, --out untouched, exit 128 + signal.
#include "app/interrupts.hpp"
#include "app/output_dir.hpp"
#include "reliability_support.hpp"

#include <catch2/catch.hpp>

#include <atomic>
#include <chrono>
#include <csignal>
#include <thread>

using namespace sehdr::testing;
namespace fs = std::filesystem;

namespace {

// Waits until the run has started writing into its staging folder.
bool wait_for_staging(const fs::path& dir, std::chrono::seconds limit)
{
    const auto t0 = std::chrono::steady_clock::now();
    while (std::chrono::steady_clock::now() - t0 < limit) {
        for (const auto& n : staging_leftovers(dir))
            if (fs::exists(dir / n / "frames.csv")) return true;
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return false;
}

void interrupt_run(int sig, const std::string& name, bool plots)
{
    const auto dir = fresh_dir("sig-" + name);
    const auto out = dir / "out";
    fs::create_directories(out);
    write_file(out / "old.txt", "previous");
    const fs::path cfg = dir / "long.yaml";
    // Long enough to be caught mid-run (many frames), or in the plot step.
    write_file(cfg, plots ? "array: {width: 16, height: 12}\nrun: {frames: 2}\n"
                          : "array: {width: 64, height: 48}\nrun: {frames: 100000}\noutput: {plots: false}\n");
    const fs::path log = dir / "log.txt";
    std::vector<std::string> args{"run", "--quiet", "--config", cfg.string(), "--out", out.string(), "--vcd", "t.vcd"};
    std::vector<std::string> env;
    if (plots) {
        // Make the plot step slow so the signal lands inside it.
        fs::create_directories(dir / "py");
        write_file(dir / "py" / "sitecustomize.py", "import time\ntime.sleep(30)\n");
        ::setenv("PYTHONPATH", (dir / "py").c_str(), 1);
    }
    const pid_t pid = start_sehdr(args, log);
    if (plots) ::unsetenv("PYTHONPATH");
    REQUIRE(pid > 0);
    const bool staged = wait_for_staging(dir, std::chrono::seconds(60));
    if (plots) std::this_thread::sleep_for(std::chrono::seconds(2));  // into the plot step
    ::kill(pid, sig);
    const int code = wait_sehdr(pid);
    INFO(read_file(log));
    CHECK(staged);
    CHECK(code == 128 + sig);
    CHECK(staging_leftovers(dir).empty());
    CHECK(snapshot(out).size() == 1);
    CHECK(snapshot(out).count("old.txt") == 1);
}

}  // namespace

TEST_CASE("SIGINT during the simulation cleans up and exits 130", "[reliability][signals]")
{
    interrupt_run(SIGINT, "int", false);
}
TEST_CASE("SIGTERM during the simulation cleans up and exits 143", "[reliability][signals]")
{
    interrupt_run(SIGTERM, "term", false);
}
TEST_CASE("SIGHUP during the simulation cleans up and exits 129", "[reliability][signals]")
{
    interrupt_run(SIGHUP, "hup", false);
}
TEST_CASE("SIGINT during the plot step commits nothing and exits 130", "[reliability][signals]")
{
    interrupt_run(SIGINT, "plot", true);
}

TEST_CASE("while an interrupt holds the cleanup lock, a writer cannot re-create the removed staging folder",
          "[reliability][signals]")
{
    // The interrupt watcher removes the staging folder under the lock and
    // exits without releasing it; a writer asking for a path meanwhile (one
    // PNG per frame) must wait rather than create the folder again, or the
    // process would exit leaving it behind.
    const auto dir = fresh_dir("sig-lock");
    sehdr::app::OutputDir out(dir / "out");
    const fs::path staging = out.staging();
    REQUIRE(fs::is_directory(staging));
    std::atomic<bool> returned{false};
    std::thread writer;
    {
        sehdr::app::InterruptGuard hold;  // as the watcher holds it
        fs::remove_all(staging);
        writer = std::thread([&] {
            (void)out.path("frames/frame_0001.png");
            returned = true;
        });
        std::this_thread::sleep_for(std::chrono::milliseconds(200));
        CHECK_FALSE(returned.load());
        CHECK_FALSE(fs::exists(staging));
    }
    writer.join();  // released: the writer goes on (in a real interrupt the process has exited)
    CHECK(returned.load());
}
