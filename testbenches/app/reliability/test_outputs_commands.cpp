// `sehdr characterize` and `sehdr redistribution` write their --out exactly
// as `sehdr run` does (test_outputs_atomic.cpp, test_signals.cpp): staged
// beside the target, swapped in whole, removed on failure and on SIGINT,
// SIGTERM and SIGHUP (exit 128 + signal), parents created only for a success.
#include "reliability_support.hpp"

#include <catch2/catch.hpp>

#include <chrono>
#include <csignal>
#include <functional>
#include <thread>
#include <tuple>

using namespace sehdr::testing;
namespace fs = std::filesystem;

namespace {

// A small characterization: the prototype at 16x12 pixels, 50 points, 2 spatial frames (104 frames).
std::vector<std::string> small_characterize(const fs::path& cfg_dir, const fs::path& out, bool plots = false)
{
    const fs::path cfg = cfg_dir / "characterize.yaml";
    write_file(cfg, std::string("array: {width: 16, height: 12}\ncharacterize: {points: 50, spatial_frames: 2}\n"
                                "output: {plots: ") +
                        (plots ? "true" : "false") + "}\n");
    return {"characterize", "--quiet", "--preset", "prototype", "--config", cfg.string(), "--out", out.string()};
}

std::vector<std::string> redistribution(const fs::path& out, int n = 8)
{
    return {"redistribution", "--width", std::to_string(n), "--height",  std::to_string(n), "--r-on", "1e4",
            "--c-a",          "20e-15",  "--out",           out.string()};
}

// Makes every /usr/bin/python3 started with this environment run `code` first.
std::vector<std::string> python_env(const fs::path& dir, const std::string& code)
{
    fs::create_directories(dir / "py");
    write_file(dir / "py" / "sitecustomize.py", code);
    return {"PYTHONPATH=" + (dir / "py").string()};
}

// Waits until a staging folder of `out` exists (with `file` in it when given).
bool wait_for_staging(const fs::path& dir, const std::string& file, std::chrono::seconds limit)
{
    const auto t0 = std::chrono::steady_clock::now();
    while (std::chrono::steady_clock::now() - t0 < limit) {
        for (const auto& n : staging_leftovers(dir))
            if (file.empty() || fs::exists(dir / n / file)) return true;
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return false;
}

// Starts the command on an existing --out holding old.txt, signals it once it
// is staging (and `settle` later), and checks the clean-up.
void interrupt(const std::vector<std::string>& args, const fs::path& dir, const fs::path& out, int sig,
               const std::string& staged_file, std::chrono::milliseconds settle)
{
    const pid_t pid = start_sehdr(args, dir / "log.txt");
    REQUIRE(pid > 0);
    const bool staged = wait_for_staging(dir, staged_file, std::chrono::seconds(60));
    std::this_thread::sleep_for(settle);
    ::kill(pid, sig);
    const int code = wait_sehdr(pid);
    INFO(read_file(dir / "log.txt"));
    CHECK(staged);
    CHECK(code == 128 + sig);
    CHECK(staging_leftovers(dir).empty());
    CHECK(snapshot(out).size() == 1);
    CHECK(snapshot(out).count("old.txt") == 1);
}

void interrupt_characterize(int sig, const std::string& name)
{
    const auto dir = fresh_dir("ch-sig-" + name);
    const auto out = dir / "out";
    fs::create_directories(out);
    write_file(out / "old.txt", "previous");
    // Long enough to be caught in the simulation: 20 004 frames.
    const fs::path cfg = dir / "long.yaml";
    write_file(cfg, "array: {width: 64, height: 48}\ncharacterize: {points: 10000}\noutput: {plots: false}\n");
    interrupt({"characterize", "--quiet", "--preset", "prototype", "--config", cfg.string(), "--out", out.string()},
              dir, out, sig, "", std::chrono::milliseconds(1000));
}

void interrupt_redistribution(int sig, const std::string& name)
{
    const auto dir = fresh_dir("rd-sig-" + name);
    const auto out = dir / "out";
    fs::create_directories(out);
    write_file(out / "old.txt", "previous");
    // 65536 x 65536 nodes: seconds of computing after the output is staged.
    interrupt(redistribution(out, 65536), dir, out, sig, "", std::chrono::milliseconds(300));
}

}  // namespace

TEST_CASE("characterize and redistribution replace an existing --out as a whole", "[reliability][outputs]")
{
    const auto dir = fresh_dir("cmd-swap");
    for (const auto& [name, args, file] : std::vector<std::tuple<std::string, std::vector<std::string>, std::string>>{
             {"ch", small_characterize(dir, dir / "ch"), "characterization.json"},
             {"rd", redistribution(dir / "rd"), "redistribution.json"}}) {
        const auto out = dir / name;
        fs::create_directories(out / "emva1288");
        write_file(out / file, "stale");
        write_file(out / "emva1288" / "stale.png", "stale");
        const auto r = run_sehdr(args);
        INFO(name << ": " << r.output);
        REQUIRE(r.exit_code == 0);
        const auto now = snapshot(out);
        CHECK(now.count("emva1288/stale.png") == 0);  // no mix of old and new files
        REQUIRE(now.count(file) == 1);
        CHECK(now.at(file) != "stale");
        CHECK(staging_leftovers(dir).empty());
    }
    CHECK(fs::exists(dir / "ch" / "emva1288" / "emva1288_descriptor.txt"));
    CHECK(fs::exists(dir / "rd" / "redistribution.csv"));
}

TEST_CASE("characterize failing in its plot step leaves an existing --out exactly as it was and exits 1",
          "[reliability][outputs]")
{
    const auto dir = fresh_dir("ch-keep");
    const auto out = dir / "out";
    fs::create_directories(out);
    write_file(out / "characterization.json", "old");
    const auto before = snapshot(out);
    const auto r = run_sehdr(small_characterize(dir, out, true), python_env(dir, "import os\nos._exit(5)\n"));
    INFO(r.output);
    CHECK(r.exit_code == 1);
    CHECK_THAT(r.output, Catch::Contains("plot script") && Catch::Contains("failed"));
    CHECK(snapshot(out) == before);
    CHECK(staging_leftovers(dir).empty());
}

TEST_CASE("characterize and redistribution with a trailing slash write the directory itself", "[reliability][outputs]")
{
    const auto dir = fresh_dir("cmd-slash");
    auto r = run_sehdr(small_characterize(dir, dir.string() + "/ch/"));
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    CHECK(fs::exists(dir / "ch" / "characterization.json"));
    r = run_sehdr(redistribution(dir.string() + "/rd/"));
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    CHECK(fs::exists(dir / "rd" / "redistribution.csv"));
    for (const char* d : {"", "ch", "rd"}) CHECK(staging_leftovers(dir / d).empty());
}

TEST_CASE("missing parents of --out: created for a success, removed again when characterize or redistribution fails",
          "[reliability][outputs]")
{
    const auto dir = fresh_dir("cmd-parents");
    auto r =
        run_sehdr(small_characterize(dir, dir / "a" / "b" / "out", true), python_env(dir, "import os\nos._exit(5)\n"));
    INFO(r.output);
    CHECK(r.exit_code == 1);
    CHECK_FALSE(fs::exists(dir / "a"));
    // Refused arguments: nothing created at all.
    auto bad = redistribution(dir / "c" / "d" / "out");
    bad[2] = "1";  // --width 1
    r = run_sehdr(bad);
    INFO(r.output);
    CHECK(r.exit_code == 2);
    CHECK_FALSE(fs::exists(dir / "c"));
    r = run_sehdr(small_characterize(dir, dir / "e" / "f" / "out"));
    INFO(r.output);
    CHECK(r.exit_code == 0);
    CHECK(fs::exists(dir / "e" / "f" / "out" / "characterization.json"));
    r = run_sehdr(redistribution(dir / "g" / "h" / "out"));
    INFO(r.output);
    CHECK(r.exit_code == 0);
    CHECK(fs::exists(dir / "g" / "h" / "out" / "redistribution.json"));
}

TEST_CASE("characterize and redistribution refuse a read-only, an empty and an overlong --out up front",
          "[reliability][outputs]")
{
    const auto dir = fresh_dir("cmd-refuse");
    const auto ro = dir / "ro";
    fs::create_directories(ro);
    write_file(ro / "keep.txt", "x");
    fs::permissions(ro, fs::perms::owner_read | fs::perms::owner_exec | fs::perms::group_read | fs::perms::group_exec |
                            fs::perms::others_read | fs::perms::others_exec);
    for (const auto& make : std::vector<std::function<std::vector<std::string>(const fs::path&)>>{
             [&](const fs::path& o) { return small_characterize(dir, o); },
             [&](const fs::path& o) { return redistribution(o); }}) {
        auto r = run_sehdr(make(ro));
        INFO(r.output);
        CHECK(r.exit_code == 2);
        CHECK_THAT(r.output, Catch::Contains("read-only"));
        CHECK(snapshot(ro).size() == 1);

        r = run_sehdr(make(""));
        INFO(r.output);
        CHECK(r.exit_code == 2);
        CHECK_THAT(r.output, Catch::Contains("--out"));

        r = run_sehdr(make(dir / std::string(300, 'n')));
        INFO(r.output);
        CHECK(r.exit_code == 2);
        CHECK_THAT(r.output, Catch::Contains("too long"));
        CHECK(staging_leftovers(dir).empty());
    }
    fs::permissions(ro, fs::perms::owner_all);
}

TEST_CASE("characterize and redistribution sweep stale staging folders of dead processes and keep a live one",
          "[reliability][outputs]")
{
    const auto dir = fresh_dir("cmd-stale");
    const std::string live = ".out.partial-" + std::to_string(getpid());
    for (const auto& args : {small_characterize(dir, dir / "out"), redistribution(dir / "out")}) {
        // PID 4194304 is above the kernel's pid_max: never a live process.
        fs::create_directories(dir / ".out.partial-4194304" / "emva1288");
        write_file(dir / ".out.partial-4194304" / "emva1288" / "x.png", "x");
        fs::create_directories(dir / ".out.old-4194304");
        fs::create_directories(dir / live);
        const auto r = run_sehdr(args);
        INFO(r.output);
        REQUIRE(r.exit_code == 0);
        CHECK_FALSE(fs::exists(dir / ".out.partial-4194304"));
        CHECK_FALSE(fs::exists(dir / ".out.old-4194304"));
        CHECK(fs::exists(dir / live));
    }
}

TEST_CASE("SIGINT during characterize's simulation cleans up and exits 130", "[reliability][signals]")
{
    interrupt_characterize(SIGINT, "int");
}
TEST_CASE("SIGTERM during characterize's simulation cleans up and exits 143", "[reliability][signals]")
{
    interrupt_characterize(SIGTERM, "term");
}
TEST_CASE("SIGHUP during characterize's simulation cleans up and exits 129", "[reliability][signals]")
{
    interrupt_characterize(SIGHUP, "hup");
}

TEST_CASE("SIGINT during characterize's plot step commits nothing and exits 130", "[reliability][signals]")
{
    const auto dir = fresh_dir("ch-sig-plot");
    const auto out = dir / "out";
    fs::create_directories(out);
    write_file(out / "old.txt", "previous");
    // Make the plot step slow so the signal lands inside it.
    const auto env = python_env(dir, "import time\ntime.sleep(30)\n");
    ::setenv("PYTHONPATH", env[0].substr(11).c_str(), 1);
    const auto args = small_characterize(dir, out, true);
    const pid_t pid = start_sehdr(args, dir / "log.txt");
    ::unsetenv("PYTHONPATH");
    REQUIRE(pid > 0);
    const bool staged = wait_for_staging(dir, "characterization.json", std::chrono::seconds(60));
    std::this_thread::sleep_for(std::chrono::seconds(1));  // into the plot step
    ::kill(pid, SIGINT);
    const int code = wait_sehdr(pid);
    INFO(read_file(dir / "log.txt"));
    CHECK(staged);
    CHECK(code == 130);
    CHECK(staging_leftovers(dir).empty());
    CHECK(snapshot(out).size() == 1);
    CHECK(snapshot(out).count("old.txt") == 1);
}

TEST_CASE("SIGINT during redistribution cleans up and exits 130", "[reliability][signals]")
{
    interrupt_redistribution(SIGINT, "int");
}
TEST_CASE("SIGTERM during redistribution cleans up and exits 143", "[reliability][signals]")
{
    interrupt_redistribution(SIGTERM, "term");
}
TEST_CASE("SIGHUP during redistribution cleans up and exits 129", "[reliability][signals]")
{
    interrupt_redistribution(SIGHUP, "hup");
}
