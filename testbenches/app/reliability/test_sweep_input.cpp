// `sehdr sweep --spec`: the spec file and its base configuration follow the
// rules of --config (bounded read, no directory, one document, each key once,
// plain keys, typed values): one message line, exit 2, nothing started.
#include "reliability_support.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <chrono>

using namespace sehdr::testing;
namespace fs = std::filesystem;

namespace {

const std::string grid = "grid: {pixel.v_mid: [0.9, 1.0]}\n";

void expect_refused(const std::string& name, const std::string& spec_text, const std::vector<std::string>& mention,
                    const std::string& spec_path = "")
{
    const auto dir = fresh_dir("sweep-" + name);
    fs::path spec = dir / "spec.yaml";
    if (spec_path.empty())
        write_file(spec, spec_text);
    else
        spec = spec_path;
    write_file(dir / "base.yaml", "array: {width: 8, height: 6}\nrun: {frames: 1}\n");
    const auto t0 = std::chrono::steady_clock::now();
    const auto r = run_sehdr({"sweep", "--quiet", "--spec", spec.string(), "--out", (dir / "sw").string()});
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    INFO(name << ":\n" << r.output);
    CHECK(r.exit_code == 2);
    for (const auto& m : mention) CHECK_THAT(r.output, Catch::Contains(m));
    CHECK(std::count(r.output.begin(), r.output.end(), '\n') == 1);
    CHECK_FALSE(fs::exists(dir / "sw"));
    CHECK(s < 60);  // refused up front (a /dev/zero read until bad_alloc took minutes)
}

}  // namespace

TEST_CASE("sweep spec: bounded read, no directory, no NUL bytes, for the spec and its base", "[reliability][input]")
{
    expect_refused("devzero", "", {"--spec /dev/zero", "larger than 4 MiB"}, "/dev/zero");
    expect_refused("dir", "", {"is a directory"}, "/tmp");
    expect_refused("nul", std::string("grid: {pixel.v_mid: [0.9]}\n\0\n", 28), {"NUL bytes"});
    expect_refused("base-devzero", "base: /dev/zero\n" + grid, {"spec.yaml: base:", "larger than 4 MiB"});
    expect_refused("base-dir", "base: /tmp\n" + grid, {"spec.yaml: base:", "is a directory"});
    expect_refused("base-missing", "base: nowhere.yaml\n" + grid, {"spec.yaml: base:", "nowhere.yaml"});
}

TEST_CASE("sweep spec: duplicate keys, a second document, non-plain keys and non-boolean flags are refused",
          "[reliability][input]")
{
    expect_refused("dup-section", grid + "timeout: 10\ntimeout: 20\n", {"timeout (line 3)", "duplicate key", "line 2"});
    expect_refused("dup-grid-key", "grid:\n  pixel.v_mid: [0.9]\n  pixel.v_mid: [1.0]\n",
                   {"grid.pixel.v_mid (line 3)", "duplicate key"});
    expect_refused("dup-range-field", "grid:\n  pixel.v_mid: {from: 0.8, to: 1.0, num: 3, num: 5}\n",
                   {"grid.pixel.v_mid.num", "duplicate key"});
    expect_refused("dup-in-list", "zip:\n  - {pixel.v_mid: [0.9], pixel.v_mid: [1.0]}\n", {"duplicate key"});
    expect_refused("two-docs", grid + "---\ntimeout: 5\n", {"spec.yaml:2", "second YAML document"});
    expect_refused("map-key", "grid: {[a, b]: [1]}\n", {"grid", "keys must be plain names"});
    expect_refused("log-maybe", "grid:\n  pixel.v_mid: {from: 0.8, to: 1.0, num: 3, log: maybe}\n",
                   {"grid.pixel.v_mid.log", "expected true or false", "maybe"});
    expect_refused("random-log-list", "random: {n: 2, keys: {pixel.v_mid: {from: 0.8, to: 1.0, log: [1]}}}\n",
                   {"random.keys.pixel.v_mid.log", "expected true or false"});
}
