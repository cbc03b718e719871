// --out and --vcd are all or nothing: staged, swapped in whole, cleaned on failure.
#include "reliability_support.hpp"

#include <catch2/catch.hpp>

#include <sys/stat.h>
#include <unistd.h>

using namespace sehdr::testing;
namespace fs = std::filesystem;

namespace {

// A run that passes every up-front check and fails after simulating (plots fail).
Run failing_run(const fs::path& dir, const fs::path& out, std::vector<std::string> extra = {})
{
    fs::create_directories(dir / "py");
    write_file(dir / "py" / "sitecustomize.py", "import os\nos._exit(5)\n");
    auto args = small_run(dir, out, true);
    args.insert(args.end(), extra.begin(), extra.end());
    return run_sehdr(args, {"PYTHONPATH=" + (dir / "py").string()});
}

}  // namespace

TEST_CASE("a successful run replaces an existing --out as a whole", "[reliability][outputs]")
{
    const auto dir = fresh_dir("swap");
    const auto out = dir / "out";
    fs::create_directories(out / "analog");
    write_file(out / "frames.csv", "stale");
    write_file(out / "analog" / "stale.exr", "stale");
    const auto r = run_sehdr(small_run(dir, out));
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    const auto now = snapshot(out);
    CHECK(now.count("analog/stale.exr") == 0);  // no mix of old and new files
    REQUIRE(now.count("frames.csv") == 1);
    CHECK(now.at("frames.csv").rfind("frame,t_adj_s", 0) == 0);
    CHECK(now.count("summary.json") == 1);
    CHECK(staging_leftovers(dir).empty());
}

TEST_CASE("a run failing after the simulation leaves an existing --out exactly as it was", "[reliability][outputs]")
{
    const auto dir = fresh_dir("keep");
    const auto out = dir / "out";
    fs::create_directories(out);
    write_file(out / "frames.csv", "old");
    write_file(out / "summary.json", "{}");
    const auto before = snapshot(out);
    const auto r = failing_run(dir, out);
    INFO(r.output);
    CHECK(r.exit_code == 1);
    CHECK(snapshot(out) == before);
    CHECK(staging_leftovers(dir).empty());
}

TEST_CASE("an output path with a trailing slash writes the directory itself", "[reliability][outputs]")
{
    const auto dir = fresh_dir("slash");
    const auto r = run_sehdr(small_run(dir, dir.string() + "/out/"));
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    CHECK(fs::exists(dir / "out" / "frames.csv"));
    CHECK(staging_leftovers(dir).empty());
    CHECK(staging_leftovers(dir / "out").empty());
}

TEST_CASE("missing parents of --out are created and removed again when the run fails", "[reliability][outputs]")
{
    const auto dir = fresh_dir("parents");
    const auto r = failing_run(dir, dir / "a" / "b" / "out");
    INFO(r.output);
    CHECK(r.exit_code == 1);
    CHECK_FALSE(fs::exists(dir / "a"));
    const auto ok = run_sehdr(small_run(dir, dir / "c" / "d" / "out"));
    INFO(ok.output);
    CHECK(ok.exit_code == 0);
    CHECK(fs::exists(dir / "c" / "d" / "out" / "frames.csv"));
}

TEST_CASE("a read-only --out and an empty --out and an overlong name are refused up front", "[reliability][outputs]")
{
    const auto dir = fresh_dir("refuse");
    const auto ro = dir / "ro";
    fs::create_directories(ro);
    write_file(ro / "keep.txt", "x");
    fs::permissions(ro, fs::perms::owner_read | fs::perms::owner_exec | fs::perms::group_read | fs::perms::group_exec |
                            fs::perms::others_read | fs::perms::others_exec);
    auto r = run_sehdr(small_run(dir, ro));
    fs::permissions(ro, fs::perms::owner_all);
    INFO(r.output);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.output, Catch::Contains("read-only"));
    CHECK(snapshot(ro).size() == 1);

    r = run_sehdr(small_run(dir, ""));
    INFO(r.output);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.output, Catch::Contains("--out") && Catch::Contains("empty"));

    r = run_sehdr(small_run(dir, dir / std::string(300, 'n')));
    INFO(r.output);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.output, Catch::Contains("too long"));
    CHECK(staging_leftovers(dir).empty());
}

TEST_CASE("stale staging folders of dead processes are swept and a live one is kept", "[reliability][outputs]")
{
    const auto dir = fresh_dir("stale");
    // PID 4194304 is above the kernel's pid_max: never a live process.
    fs::create_directories(dir / ".out.partial-4194304" / "analog");
    write_file(dir / ".out.partial-4194304" / "analog" / "x.exr", "x");
    fs::create_directories(dir / ".out.old-4194304");
    const std::string live = ".out.partial-" + std::to_string(getpid());
    fs::create_directories(dir / live);
    const auto r = run_sehdr(small_run(dir, dir / "out"));
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    CHECK_FALSE(fs::exists(dir / ".out.partial-4194304"));
    CHECK_FALSE(fs::exists(dir / ".out.old-4194304"));
    CHECK(fs::exists(dir / live));
}

TEST_CASE("the VCD path may be any path outside --out or without .vcd and is staged and renamed and reproducible",
          "[reliability][outputs][vcd]")
{
    const auto dir = fresh_dir("vcdpath");
    const auto elsewhere = dir / "traces" / "deep" / "run1";  // no .vcd suffix, parents missing
    auto args = small_run(dir, dir / "out");
    args.insert(args.end(), {"--vcd", elsewhere.string()});
    auto r = run_sehdr(args);
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    REQUIRE(fs::exists(elsewhere));
    const std::string a = read_file(elsewhere);
    CHECK(a.find("$date") != std::string::npos);
    CHECK(a.find("omitted: sehdr outputs are reproducible") != std::string::npos);
    CHECK(a.find("$enddefinitions") != std::string::npos);
    CHECK(staging_leftovers(elsewhere.parent_path()).empty());
    CHECK_FALSE(fs::exists(dir / "out" / ".trace-raw.vcd"));
    r = run_sehdr(args);
    REQUIRE(r.exit_code == 0);
    CHECK(read_file(elsewhere) == a);  // bit-identical: no wall-clock date

    // Relative names stay inside --out.
    auto rel = small_run(dir, dir / "out2");
    rel.insert(rel.end(), {"--vcd", "sub/w"});
    r = run_sehdr(rel);
    REQUIRE(r.exit_code == 0);
    CHECK(read_file(dir / "out2" / "sub" / "w") == a);
}

TEST_CASE("a VCD path naming a directory or an unwritable place is refused before simulating",
          "[reliability][outputs][vcd]")
{
    const auto dir = fresh_dir("vcdbad");
    write_file(dir / "file", "x");
    for (const std::string& v :
         std::vector<std::string>{".", "..", "sub/", (dir / "file" / "x.vcd").string(), dir.string()}) {
        auto args = small_run(dir, dir / "out");
        args.insert(args.end(), {"--vcd", v});
        const auto r = run_sehdr(args);
        INFO(v << ": " << r.output);
        CHECK(r.exit_code == 2);
        CHECK_THAT(r.output, Catch::Contains("output.vcd"));
        CHECK_FALSE(fs::exists(dir / "out"));
    }
    // A failing run leaves no staged VCD beside its destination, and no created parents.
    auto args = small_run(dir, dir / "out");
    fs::create_directories(dir / "py");
    write_file(dir / "py" / "sitecustomize.py", "import os\nos._exit(5)\n");
    args = small_run(dir, dir / "out", true);
    args.insert(args.end(), {"--vcd", (dir / "t" / "x.vcd").string()});
    const auto r = run_sehdr(args, {"PYTHONPATH=" + (dir / "py").string()});
    CHECK(r.exit_code == 1);
    CHECK_FALSE(fs::exists(dir / "t"));
    CHECK(staging_leftovers(dir).empty());
}
