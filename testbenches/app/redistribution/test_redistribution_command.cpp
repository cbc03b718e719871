// `sehdr redistribution` as a command: the contract CSV and JSON, flags
// checked with the flag and the key named, unwritable outputs.
#include "app/redistribution_command.hpp"
#include "config/param_registry.hpp"
#include "sc_test_support.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <sstream>

using namespace sehdr::app;
namespace fs = std::filesystem;

namespace {
const double kPi = 3.141592653589793238462643;

std::string slurp(const fs::path& p)
{
    std::ifstream f(p);
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
}
}  // namespace

TEST_CASE("testbench writes the contract CSV and JSON and the residual falls monotonically over 1e-6 to 1 s")
{
    const auto dir = sehdr::testing::scratch_dir("rc-testbench");
    RedistributionArgs a{64, 48, 10e3, 20e-15, (dir / "out").string()};
    REQUIRE(run_redistribution(a) == 0);

    std::ifstream csv(dir / "out" / "redistribution.csv");
    std::string line;
    std::getline(csv, line);
    CHECK(line == "pulse_width_s,residual_rel");
    std::vector<double> t, res;
    while (std::getline(csv, line)) {
        const auto comma = line.find(',');
        t.push_back(std::stod(line.substr(0, comma)));
        res.push_back(std::stod(line.substr(comma + 1)));
    }
    REQUIRE(t.size() == 61);
    CHECK(t.front() == Approx(1e-6).epsilon(1e-9));
    CHECK(t.back() == Approx(1.0).epsilon(1e-9));
    for (std::size_t k = 1; k < t.size(); ++k) {
        CHECK(t[k] / t[k - 1] == Approx(std::pow(10.0, 0.1)).epsilon(1e-9));
        CHECK(res[k] <= res[k - 1]);  // discrete maximum principle
    }

    const auto j = nlohmann::json::parse(slurp(dir / "out" / "redistribution.json"));
    const double rc = 10e3 * 20e-15, s = std::sin(kPi / (2.0 * 64));
    CHECK(j.at("tau_slow_s").get<double>() == Approx(rc / (4.0 * s * s)).epsilon(1e-12));
    CHECK(j.at("width").get<int>() == 64);
    CHECK(j.at("height").get<int>() == 48);
    CHECK(j.at("r_on_ohm").get<double>() == 10e3);
    CHECK(j.at("c_a_f").get<double>() == 20e-15);
    // No temporaries left behind.
    for (const auto& e : fs::directory_iterator(dir / "out")) CHECK(e.path().filename().string().front() != '.');
}

TEST_CASE("testbench rejects bad arguments with a ConfigError naming the flag and key")
{
    using sehdr::config::ConfigError;
    auto msg = [](const RedistributionArgs& a) {
        try {
            check_redistribution_args(a);
        } catch (const ConfigError& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    CHECK_THAT(msg({1, 240, 10e3, 20e-15, "x"}), Catch::Contains("--width"));
    CHECK_THAT(msg({320, 0, 10e3, 20e-15, "x"}), Catch::Contains("--height"));
    CHECK_THAT(msg({320, 240, 0.0, 20e-15, "x"}), Catch::Contains("switches.r_on"));
    CHECK_THAT(msg({320, 240, -5.0, 20e-15, "x"}), Catch::Contains("--r-on"));
    CHECK_THAT(msg({320, 240, 10e3, 0.0, "x"}), Catch::Contains("pixel.c_a"));
    CHECK_THAT(msg({320, 240, 10e3, std::nan(""), "x"}), Catch::Contains("--c-a"));
    CHECK_THAT(msg({320, 240, 10e3, 20e-15, ""}), Catch::Contains("--out"));
}

TEST_CASE("testbench into an unwritable directory fails clearly and writes nothing")
{
    const auto dir = sehdr::testing::scratch_dir("rc-testbench-ro");
    // A regular file where the directory should be: cannot be created.
    {
        std::ofstream(dir / "blocker") << "x";
    }
    RedistributionArgs a{16, 12, 10e3, 20e-15, (dir / "blocker" / "out").string()};
    CHECK_THROWS_WITH(run_redistribution(a), Catch::Contains("--out"));
    CHECK_FALSE(fs::exists(dir / "blocker" / "out"));
}
