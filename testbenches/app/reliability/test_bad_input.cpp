// Every bad input: one message line naming what is wrong, exit 2, nothing written.
#include "reliability_support.hpp"

#include <catch2/catch.hpp>

#include <tuple>

using namespace sehdr::testing;
namespace fs = std::filesystem;

namespace {

struct Case {
    std::string name;
    std::string yaml;                  // config file contents ("" = no --config)
    std::vector<std::string> extra;    // more arguments
    std::vector<std::string> mention;  // the message names these
};

const std::string small = "array: {width: 16, height: 12}\nrun: {frames: 1}\noutput: {plots: false}\n";
const std::string small_no_output = "array: {width: 16, height: 12}\nrun: {frames: 1}\n";

void expect_refused(const Case& c)
{
    const auto dir = fresh_dir("bad-" + c.name);
    std::vector<std::string> args{"run", "--quiet"};
    if (!c.yaml.empty()) {
        write_file(dir / "c.yaml", c.yaml);
        args.insert(args.end(), {"--config", (dir / "c.yaml").string()});
    }
    args.insert(args.end(), {"--out", (dir / "out").string()});
    args.insert(args.end(), c.extra.begin(), c.extra.end());
    const auto r = run_sehdr(args);
    INFO(c.name << ":\n" << r.output);
    CHECK(r.exit_code == 2);
    for (const auto& m : c.mention) CHECK_THAT(r.output, Catch::Contains(m));
    // One line: the message, nothing from a library on its own line.
    CHECK(std::count(r.output.begin(), r.output.end(), '\n') == 1);
    CHECK_FALSE(fs::exists(dir / "out"));
    CHECK(staging_leftovers(dir).empty());
}

}  // namespace

TEST_CASE("YAML structure: duplicate keys and two documents and wrong types inside lists and maps",
          "[reliability][input]")
{
    for (const Case& c : std::vector<Case>{
             {"dupkey", small + "pixel: {v_mid: 0.9}\npixel: {v_mid: 1.0}\n", {}, {"duplicate key 'pixel'"}},
             {"dupleaf", small + "sequencer:\n  t_adj: 0\n  t_adj: 1e-3\n", {}, {"duplicate key 'sequencer.t_adj'"}},
             {"twodocs", small + "---\npixel: {v_mid: 0.9}\n", {}, {"c.yaml:4", "second YAML document"}},
             {"enddoc", small + "...\npixel: {v_mid: 0.9}\n", {}, {"c.yaml:4", "second YAML document"}},
             {"stray-comma", ",\n", {}, {"c.yaml", "top level must be a map"}},
             {"stray-comma2", "\"x\", y\n", {}, {"c.yaml"}},
             {"probe-type",
              small_no_output + "output:\n  probes: [{name: a, x: {b: 1}, y: 2}]\n",
              {},
              {"output.probes[0]"}},
             {"probe-dup",
              small_no_output + "output:\n  probes: [{name: a, x: 1, y: 2}, {name: a, x: 3, y: 4}]\n",
              {},
              {"output.probes[1]", "used twice"}},
             {"probe-empty",
              small_no_output + "output:\n  probes: [{name: '', x: 1, y: 2}]\n",
              {},
              {"output.probes[0]", "empty"}},
             {"lights-type", small + "sequence:\n  lights: [{rect: {a: 1}, gain: 2}]\n", {}, {"sequence.lights"}},
             {"illum-type", small + "sequence:\n  illumination: {keys: [[0, {x: 1}]]}\n", {}, {"sequence.illumination"}},
             {"section", small + "pixl: {v_mid: 0.9}\n", {}, {"unknown section 'pixl'", "did you mean section 'pixel'"}},
         })
        expect_refused(c);
}

TEST_CASE("config files: a directory and /dev/zero", "[reliability][input]")
{
    const auto dir = fresh_dir("cfgfiles");
    for (const auto& [file, mention] : std::vector<std::pair<std::string, std::string>>{
             {dir.string(), "is a directory"}, {"/dev/zero", "larger than"}}) {
        const auto r = run_sehdr({"run", "--quiet", "--config", file, "--out", (dir / "out").string()});
        INFO(r.output);
        CHECK(r.exit_code == 2);
        CHECK_THAT(r.output, Catch::Contains(mention));
        CHECK_FALSE(fs::exists(dir / "out"));
    }
}

TEST_CASE("values: not a number and --set on the default scenario and an unknown subcommand", "[reliability][input]")
{
    for (const Case& c : std::vector<Case>{
             {"nan-text", small, {"--set", "pixel.v_mid=abc"}, {"pixel.v_mid", "not a number"}},
             {"width-text", "", {"--set", "array.width=abc"}, {"array.width", "abc"}},
             {"width-huge", "", {"--set", "array.width=1e3"}, {"array.width"}},
         })
        expect_refused(c);
    const auto r = run_sehdr({"frobnicate"});
    INFO(r.output);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.output, Catch::Contains("frobnicate"));
}

TEST_CASE("the default scenario accepts any valid array size down to 1x1", "[reliability][input]")
{
    const auto r = run_sehdr({"run", "--check", "--set", "array.width=1", "--set", "array.height=1"});
    INFO(r.output);
    CHECK(r.exit_code == 0);
}

TEST_CASE("redistribution: extreme r_on and c_a are refused with the option named", "[reliability][input]")
{
    const auto dir = fresh_dir("rd");
    for (const auto& [r_on, c_a, key] : std::vector<std::tuple<std::string, std::string, std::string>>{
             {"1e300", "20e-15", "--r-on"}, {"1e4", "1", "--c-a"}, {"1e-3", "1e-16", "time constant"}}) {
        const auto r = run_sehdr({"redistribution", "--width", "4", "--height", "4", "--r-on", r_on, "--c-a", c_a,
                                  "--out", (dir / "out").string()});
        INFO(r.output);
        CHECK(r.exit_code == 2);
        CHECK_THAT(r.output, Catch::Contains(key));
        CHECK_FALSE(fs::exists(dir / "out"));
    }
}
