// No user text reaches a shell, and a failed plot step fails the run.
#include "reliability_support.hpp"

#include <catch2/catch.hpp>

using namespace sehdr::testing;
namespace fs = std::filesystem;

TEST_CASE("paths holding quotes and $(...) run no shell command and plots still render", "[reliability][security]")
{
    const auto dir = fresh_dir("inject");
    const fs::path pwned = dir / "PWNED";
    // Each quoting style a shell-quoted command line could be broken out of.
    const fs::path out =
        dir / ("q'$(touch " + pwned.string() + ")'\"`touch " + pwned.string() + "`\"; touch " + pwned.string() + " #");
    auto args = small_run(dir, out / "o", true);
    args.emplace_back("--vcd");
    args.push_back("v'$(touch " + pwned.string() + ")'.vcd");
    const auto r = run_sehdr(args);
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    CHECK_FALSE(fs::exists(pwned));
    CHECK(fs::exists(out / "o" / "plots" / "convergence.png"));
    CHECK(fs::exists(out / "o" / "index.md"));
    CHECK(fs::exists(out / "o" / ("v'$(touch " + pwned.string() + ")'.vcd")));
}

TEST_CASE("a failing plot script fails the run with a message and exit 1 and nothing committed",
          "[reliability][security]")
{
    const auto dir = fresh_dir("plotfail");
    // Python runs sitecustomize at start-up: this one makes the plot script fail.
    fs::create_directories(dir / "py");
    write_file(dir / "py" / "sitecustomize.py",
               "import os, sys\nsys.stderr.write('injected plot failure\\n')\nsys.stderr.flush()\nos._exit(3)\n");
    const auto out = dir / "out";
    fs::create_directories(out);
    write_file(out / "old.txt", "previous run");
    const auto before = snapshot(out);
    const auto r = run_sehdr(small_run(dir, out, true), {"PYTHONPATH=" + (dir / "py").string()});
    INFO(r.output);
    CHECK(r.exit_code == 1);
    CHECK_THAT(r.output, Catch::Contains("plot script") && Catch::Contains("exit code 3") &&
                             Catch::Contains("injected plot failure"));
    CHECK(snapshot(out) == before);  // the old output is untouched
    CHECK(staging_leftovers(dir).empty());
}
