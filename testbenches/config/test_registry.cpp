// The parameter registry: YAML and --set parsing, every error naming its key.
#include "config/param_registry.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

using namespace sehdr::config;
using Catch::Contains;

namespace {
struct Small {
    double v = 0;
    int n = 0;
    bool b = false;
    std::string mode;
    std::uint64_t seed = 0;
};
void reg_small(Registry& r, Small& s)
{
    r.add_real("pixel.v_mid", &s.v, 0.75).unit("V").range(0, 1.5).open_below().describe("threshold");
    r.add_int("array.width", &s.n, 320).range(1, 100).describe("columns");
    r.add_bool("output.plots", &s.b, true).describe("plots");
    r.add_choice("switches.model", &s.mode, "ideal", {"ideal", "rc"}).describe("model");
    r.add_seed("noise.seed", &s.seed, 7).describe("seed");
}
}  // namespace

TEST_CASE("registry: defaults are written at registration and YAML sets nested keys", "[config]")
{
    Registry r;
    Small s;
    reg_small(r, s);
    CHECK(s.v == 0.75);
    CHECK(s.n == 320);
    r.load_yaml_text("pixel: {v_mid: 1.1}\narray:\n  width: 64\nswitches: {model: rc}\n", "t.yaml");
    CHECK(s.v == 1.1);
    CHECK(s.n == 64);
    CHECK(s.mode == "rc");
    CHECK(r.was_set("pixel.v_mid"));
    CHECK_FALSE(r.was_set("output.plots"));
}

TEST_CASE("registry: unknown keys are refused with the closest known key and the line", "[config]")
{
    Registry r;
    Small s;
    reg_small(r, s);
    CHECK_THROWS_WITH(r.load_yaml_text("array: {width: 3}\npixel:\n  v_midd: 1\n", "t.yaml"),
                      Contains("t.yaml:3") && Contains("pixel.v_midd") && Contains("did you mean 'pixel.v_mid'"));
    CHECK_THROWS_WITH(r.set("switch.model", "rc", "--set"), Contains("switch.model") && Contains("switches.model"));
    CHECK_THROWS_WITH(r.load_yaml_text("bogus: 1\n", "t.yaml"), Contains("unknown key 'bogus'"));
}

TEST_CASE("registry: wrong types, ranges and choices name key and value", "[config]")
{
    Registry r;
    Small s;
    reg_small(r, s);
    CHECK_THROWS_WITH(r.set("pixel.v_mid", "abc", "--set"), Contains("pixel.v_mid") && Contains("expected a number"));
    CHECK_THROWS_WITH(r.set("pixel.v_mid", "0", "--set"), Contains("out of range (0, 1.5]"));
    CHECK_THROWS_WITH(r.set("pixel.v_mid", "nan", "--set"), Contains("finite"));
    CHECK_THROWS_WITH(r.set("array.width", "2.5", "--set"), Contains("expected an integer"));
    CHECK_THROWS_WITH(r.set("array.width", "0", "--set"), Contains("array.width") && Contains("out of range"));
    CHECK_THROWS_WITH(r.set("output.plots", "maybe", "--set"), Contains("expected true or false"));
    CHECK_THROWS_WITH(r.set("switches.model", "ohmic", "--set"), Contains("ideal | rc"));
    CHECK_THROWS_WITH(r.set("noise.seed", "-1", "--set"), Contains("non-negative integer seed"));
    CHECK_THROWS_WITH(r.load_yaml_text("pixel: {v_mid: [1, 2]}\n", "t.yaml"), Contains("got a list"));
    CHECK_THROWS_WITH(r.load_yaml_text("pixel: 3\n", "t.yaml"), Contains("'pixel' is a section"));
    CHECK(s.v == 0.75);  // nothing refused was applied
}

TEST_CASE("registry: malformed YAML reports file, line and column", "[config]")
{
    Registry r;
    Small s;
    reg_small(r, s);
    CHECK_THROWS_WITH(r.load_yaml_text("pixel:\n  v_mid: [0.7\n", "bad.yaml"),
                      Contains("bad.yaml:") && Contains("malformed YAML"));
    CHECK_THROWS_WITH(r.load_yaml_file("/nonexistent/x.yaml"),
                      Contains("/nonexistent/x.yaml") && Contains("cannot read"));
    CHECK_THROWS_WITH(r.set_assignment("pixel.v_mid"), Contains("expected KEY=VALUE"));
}

TEST_CASE("registry: config echo is nested JSON with typed values and the reference table escapes pipes", "[config]")
{
    Registry r;
    Small s;
    reg_small(r, s);
    r.set("noise.seed", "18446744073709551615", "--set");
    const auto j = r.to_json();
    CHECK(j["pixel"]["v_mid"] == 0.75);
    CHECK(j["array"]["width"] == 320);
    CHECK(j["output"]["plots"] == true);
    CHECK(j["switches"]["model"] == "ideal");
    CHECK(j["noise"]["seed"].get<std::uint64_t>() == 18446744073709551615ull);
    const auto md = r.markdown_table();
    CHECK_THAT(md, Contains("ideal \\| rc"));
}
