// Sweep specification: expansion order, ranges, zip, random sampling, and the
// spec errors that must stop a sweep before anything starts.
#include "app/sweep_gather.hpp"
#include "app/sweep_spec.hpp"
#include "config/param_registry.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

namespace fs = std::filesystem;
using namespace sehdr::app;
using sehdr::config::ConfigError;

namespace {

SweepSpec parse(const std::string& yaml) { return parse_sweep_spec(yaml, fs::temp_directory_path() / "spec.yaml"); }

std::string value(const SweepPoint& p, const std::string& key)
{
    for (const auto& [k, v] : p.swept)
        if (k == key) return v;
    return "<absent>";
}

std::string error_of(const std::string& yaml)
{
    try {
        parse(yaml);
    } catch (const ConfigError& e) {
        return e.what();
    }
    return "";
}

}  // namespace

TEST_CASE("grid: Cartesian product in spec order last key fastest - ranges inclusive")
{
    const auto s = parse(R"(
set: {run.frames: 10, tuner.policy: fixed}
grid:
  pixel.v_mid: [0.9, 1.0, 1.2]
  sequencer.t_adj: {from: 0, to: 0.0096, step: 0.0008}
)");
    REQUIRE(s.swept_keys == std::vector<std::string>{"pixel.v_mid", "sequencer.t_adj"});
    REQUIRE(s.points.size() == 3 * 13);
    CHECK(value(s.points[0], "pixel.v_mid") == "0.9");
    CHECK(value(s.points[0], "sequencer.t_adj") == "0");
    CHECK(value(s.points[1], "sequencer.t_adj") == "0.0008");
    CHECK(value(s.points[3], "sequencer.t_adj") == "0.0024");   // not 0.0024000000000000002
    CHECK(value(s.points[12], "sequencer.t_adj") == "0.0096");  // the end point is included
    CHECK(value(s.points[13], "pixel.v_mid") == "1.0");
    CHECK(value(s.points[13], "sequencer.t_adj") == "0");
    CHECK(s.points[0].id == "0000");
    CHECK(s.points[38].id == "0038");
    // lean outputs first, the spec's set after them (so the spec can ask for PNGs)
    REQUIRE(s.set.size() == lean_output_defaults().size() + 2);
    CHECK(s.set.back() == std::pair<std::string, std::string>("tuner.policy", "fixed"));
}

TEST_CASE("grid: log range by count is geometric and hits both ends exactly")
{
    const auto s = parse("grid: {pixel.c_a: {from: 5e-15, to: 40e-15, num: 4, log: true}}");
    REQUIRE(s.points.size() == 4);
    std::vector<double> v;
    for (const auto& p : s.points) v.push_back(std::stod(value(p, "pixel.c_a")));
    CHECK(v[0] == 5e-15);
    CHECK(v[3] == 40e-15);
    CHECK(v[1] / v[0] == Approx(2.0).epsilon(1e-9));
    CHECK(v[2] / v[1] == Approx(2.0).epsilon(1e-9));
}

TEST_CASE("zip pairs equal-length lists and multiplies with the grid")
{
    const auto s = parse(R"(
grid: {pixel.v_mid: [0.9, 1.2]}
zip: {scene.mean_photocurrent: [1e-13, 1e-12, 1e-11], noise.seed: [1, 2, 3]}
)");
    REQUIRE(s.points.size() == 6);
    CHECK(value(s.points[1], "scene.mean_photocurrent") == "1e-12");
    CHECK(value(s.points[1], "noise.seed") == "2");
    CHECK(value(s.points[4], "pixel.v_mid") == "1.2");
    CHECK(value(s.points[4], "noise.seed") == "2");
    CHECK_THAT(error_of("zip: {pixel.v_mid: [0.9, 1.0], noise.seed: [1]}"), Catch::Contains("zip.noise.seed"));
}

TEST_CASE("random: Latin hypercube puts exactly one sample in each stratum seeded and reproducible")
{
    const std::string y = "random: {n: 20, seed: 7, method: lhs, keys: {pixel.v_mid: {from: 0.7, to: 1.3}, "
                          "pixel.c_a: {from: 1e-15, to: 1e-13, log: true}}}";
    const auto a = parse(y), b = parse(y);
    REQUIRE(a.points.size() == 20);
    std::set<int> strata_v, strata_c;
    for (std::size_t i = 0; i < a.points.size(); ++i) {
        CHECK(a.points[i].swept == b.points[i].swept);
        const double v = std::stod(value(a.points[i], "pixel.v_mid"));
        const double c = std::stod(value(a.points[i], "pixel.c_a"));
        REQUIRE(v >= 0.7);
        REQUIRE(v < 1.3);
        strata_v.insert(int(std::floor((v - 0.7) / 0.6 * 20)));
        strata_c.insert(int(std::floor(std::log(c / 1e-15) / std::log(100.0) * 20)));
    }
    CHECK(strata_v.size() == 20);  // one per stratum: the defining property of LHS
    CHECK(strata_c.size() == 20);
    const auto other = parse("random: {n: 20, seed: 8, method: lhs, keys: {pixel.v_mid: {from: 0.7, to: 1.3}, "
                             "pixel.c_a: {from: 1e-15, to: 1e-13, log: true}}}");
    CHECK(other.points[0].swept != a.points[0].swept);
    CHECK(other.identity != a.identity);
}

TEST_CASE("random: uniform samples integer keys as integers")
{
    const auto s = parse("random: {n: 50, seed: 1, keys: {adc.bits: {from: 6, to: 12}}}");
    std::set<std::string> seen;
    for (const auto& p : s.points) {
        const std::string v = value(p, "adc.bits");
        CHECK(v.find('.') == std::string::npos);
        CHECK(std::stoi(v) >= 6);
        CHECK(std::stoi(v) <= 12);
        seen.insert(v);
    }
    CHECK(seen.size() >= 5);
}

TEST_CASE("spec errors name the key and stop the sweep: unknown key wrong type swept twice malformed YAML")
{
    CHECK_THAT(error_of("grid: {pixel.v_midd: [0.9]}"),
               Catch::Contains("pixel.v_midd") && Catch::Contains("pixel.v_mid"));
    CHECK_THAT(error_of("grid: {pixel.v_mid: [0.9, abc]}"),
               Catch::Contains("grid.pixel.v_mid[1]") && Catch::Contains("abc"));
    CHECK_THAT(error_of("grid: {adc.bits: [8, 8.5]}"), Catch::Contains("integer"));
    CHECK_THAT(error_of("grid: {tuner.policy: [fixed, papr]}"), Catch::Contains("papr"));
    CHECK_THAT(error_of("set: {run.frames: ten}"), Catch::Contains("set.run.frames"));
    CHECK_THAT(error_of("set: {pixel.v_mid: 1.0}\ngrid: {pixel.v_mid: [0.9]}"), Catch::Contains("both"));
    CHECK_THAT(error_of("grid: {pixel.v_mid: [0.9]}\nzip: {pixel.v_mid: [1.0]}"), Catch::Contains("twice"));
    CHECK_THAT(error_of("grid: {pixel.v_mid: [0.9"), Catch::Contains("malformed YAML"));
    CHECK_THAT(error_of("gird: {pixel.v_mid: [0.9]}"), Catch::Contains("unknown spec section"));
    CHECK_THAT(error_of("grid: {sequencer.t_adj: {from: 0, to: 1, stp: 0.1}}"), Catch::Contains("stp"));
    CHECK_THAT(error_of("base: no_such_file.yaml"), Catch::Contains("no_such_file.yaml"));
    CHECK_THAT(error_of("objectives: {corr_last: max}"), Catch::Contains("objectives"));
    // Out of range is the point's business, not a spec error: the point fails alone.
    CHECK(error_of("grid: {pixel.v_mid: [0.9, 5.0]}").empty());
}

TEST_CASE("spec identity follows what decides the results and paths are relative to the spec file")
{
    const auto dir = fs::temp_directory_path() / "sehdr-sweep-spec-test";
    fs::create_directories(dir / "cfg");
    std::ofstream(dir / "cfg" / "base.yaml") << "run: {frames: 3}\n";
    const auto a = parse_sweep_spec("base: cfg/base.yaml\ngrid: {pixel.v_mid: [0.9, 1.0]}", dir / "spec.yaml");
    CHECK(a.base == dir / "cfg" / "base.yaml");
    CHECK(a.base_text == "run: {frames: 3}\n");
    const auto b =
        parse_sweep_spec("base: cfg/base.yaml\ngrid: {pixel.v_mid: [0.9, 1.0]}\ntimeout: 60", dir / "spec.yaml");
    CHECK(a.identity == b.identity);  // the time-out does not change results
    std::ofstream(dir / "cfg" / "base.yaml") << "run: {frames: 4}\n";
    const auto c = parse_sweep_spec("base: cfg/base.yaml\ngrid: {pixel.v_mid: [0.9, 1.0]}", dir / "spec.yaml");
    CHECK(a.identity != c.identity);  // the base's content does
    const auto d = parse_sweep_spec("set: {scene.file: scenes/x.hdr}", dir / "spec.yaml");
    CHECK(d.set.back().second == (dir / "scenes" / "x.hdr").string());
    fs::remove_all(dir);
}

TEST_CASE("metric names keep the unit suffix last - frames_to_lock is the first locked frame")
{
    CHECK(last_metric_name("t_adj_s") == "t_adj_last_s");
    CHECK(last_metric_name("corr") == "corr_last");
    CHECK(last_metric_name("energy_j") == "energy_last_j");
    const auto dir = fs::temp_directory_path() / "sehdr-sweep-metrics-test";
    fs::create_directories(dir);
    std::ofstream(dir / "frames.csv") << "frame,t_adj_s,sat_pixels,corr,tuner_phase,mean_code,energy_j\n"
                                         "0,0,10,0.5,tuning,30,1e-6\n"
                                         "1,0.0008,5,0.6,tuning,31,2e-6\n"
                                         "2,0.0008,5,0.6,locked,31,3e-6\n"
                                         "3,0.0008,5,0.6,locked,31.5,4e-6\n";
    std::ofstream(dir / "summary.json") << R"({"frames": 4, "gl_en_pulses": 12, "timing": {"wall_s": 1.5},
                                              "metrics": {"tmqi": 0.8}, "config": {"pixel": {"v_mid": 1.0}}})";
    const auto m = point_metrics(dir);
    REQUIRE(m.size() >= 5);
    CHECK(m[0] == MetricRow::value_type("t_adj_last_s", "0.0008"));
    CHECK(m[1] == MetricRow::value_type("sat_pixels_last", "5"));
    CHECK(m[2] == MetricRow::value_type("corr_last", "0.6"));
    CHECK(m[3] == MetricRow::value_type("mean_code_last", "31.5"));
    CHECK(m[4] == MetricRow::value_type("frames_to_lock", "2"));
    std::map<std::string, std::string> mm(m.begin(), m.end());
    CHECK(mm["energy_last_j"] == "4e-6");  // a metric added later appears without code changes
    CHECK(mm["gl_en_pulses"] == "12");
    CHECK(mm["metrics_tmqi"] == "0.8");
    CHECK(mm.count("timing_wall_s") == 0);  // wall-clock is not a result
    CHECK(mm.count("config_pixel_v_mid") == 0);
    CHECK(mm.count("frame_last") == 0);
    fs::remove_all(dir);
}

TEST_CASE("every shipped study spec is valid and expands to points")
{
    int n = 0;
    for (const auto& e : fs::directory_iterator(fs::path(SEHDR_SOURCE_DIR) / "stimuli" / "studies")) {
        if (e.path().extension() != ".yaml") continue;
        INFO(e.path().string());
        const auto s = load_sweep_spec(e.path());
        CHECK(s.points.size() >= 18);
        CHECK(s.swept_keys.size() >= 2);
        ++n;
    }
    CHECK(n >= 5);
}
