// builtin:step_wedge, gradient, lognormal, bimodal: designed spans and
// statistics, determinism, and parameter errors.
#include <catch2/catch.hpp>

#include <cmath>

#include "sc_test_support.hpp"
#include "stimuli/builtin_scenes.hpp"
#include "stimuli/noise.hpp"
#include "stimuli/stimulus.hpp"
#include "test_support.hpp"

using namespace sehdr::stimuli;
using Catch::Matchers::Contains;

TEST_CASE("step wedge has equal dB steps and exactly the requested span", "[stimuli][builtin]")
{
    const auto m = step_wedge_scene(320, 240, 11, 100.0);
    CHECK(span_db(m) == Approx(100.0).epsilon(1e-12));
    // Patch k starts at column floor(k·320/11); neighbours differ by exactly 10 dB.
    for (int k = 0; k + 1 < 11; ++k) {
        const int xa = (k * 320 + 10) / 11, xb = ((k + 1) * 320 + 10) / 11;  // a column inside each patch
        CHECK(m(0, xb) / m(0, xa) == Approx(std::pow(10.0, 0.5)).epsilon(1e-13));
        CHECK(m(239, xa) == m(0, xa));
    }
    CHECK(m(0, 319) == kSyntheticPeak_cd_m2);
}

TEST_CASE("gradient is a log ramp with exactly the requested span", "[stimuli][builtin]")
{
    const auto m = gradient_scene(101, 3, 60.0);
    CHECK(span_db(m) == Approx(60.0).epsilon(1e-12));
    CHECK(m(0, 100) == kSyntheticPeak_cd_m2);
    CHECK(m(1, 50) == Approx(kSyntheticPeak_cd_m2 * std::pow(10.0, -1.5)).epsilon(1e-13));  // midway = −30 dB
    for (int x = 1; x < 101; ++x) CHECK(m(2, x) > m(2, x - 1));
}

TEST_CASE("lognormal has exactly the chosen spread of ln(value)", "[stimuli][builtin]")
{
    const auto m = lognormal_scene(320, 240, 5, 1.3, 2.0);
    cv::Mat_<double> l;
    cv::log(m, l);
    cv::Scalar mean, sd;
    cv::meanStdDev(l, mean, sd);
    CHECK(sd[0] == Approx(1.3).epsilon(1e-9));
    CHECK(std::exp(mean[0]) == Approx(kSyntheticPeak_cd_m2 * 1e-3).epsilon(1e-9));
    // Spatially correlated: neighbours of a 2-px field correlate strongly.
    double c = 0, n = 0;
    for (int y = 0; y < 240; ++y)
        for (int x = 0; x + 1 < 320; ++x) c += (l(y, x) - mean[0]) * (l(y, x + 1) - mean[0]), n += 1;
    CHECK(c / n / (sd[0] * sd[0]) > 0.8);
}

TEST_CASE("bimodal has the requested bright fraction and level ratio", "[stimuli][builtin]")
{
    const auto m = bimodal_scene(320, 240, 3, 80.0, 0.3, 0.0, 2.0);  // no texture: two exact levels
    double mn, mx;
    cv::minMaxLoc(m, &mn, &mx);
    CHECK(20 * std::log10(mx / mn) == Approx(80.0).epsilon(1e-12));
    const int n_bright = cv::countNonZero(m == mx);
    CHECK(n_bright == int(std::llround(0.3 * 320 * 240)));
    CHECK(cv::countNonZero(m == mn) + n_bright == 320 * 240);
    // With texture the span grows beyond the mode ratio.
    CHECK(span_db(bimodal_scene(320, 240, 3, 80.0, 0.3, 0.2, 2.0)) > 80.0);
}

TEST_CASE("procedural scenes are bit-identical per seed and differ between seeds", "[stimuli][builtin][determinism]")
{
    const BuiltinParams p;
    for (const char* name : {"lognormal", "bimodal", "room"}) {
        INFO(name);
        const auto a = make_builtin(name, 96, 64, 11, p), b = make_builtin(name, 96, 64, 11, p);
        const auto c = make_builtin(name, 96, 64, 12, p);
        CHECK(stimuli_test::identical(a, b));
        CHECK_FALSE(stimuli_test::identical(a, c));
    }
    // The calibration targets do not depend on the seed at all.
    CHECK(stimuli_test::identical(make_builtin("step_wedge", 96, 64, 1, p), make_builtin("step_wedge", 96, 64, 2, p)));
}

TEST_CASE("default builtin spans at QVGA match the documented values", "[stimuli][builtin]")
{
    // docs/models/stimuli.md lists these (seed 1, defaults).
    const BuiltinParams p;
    CHECK(span_db(make_builtin("step_wedge", 320, 240, 1, p)) == Approx(100.0).epsilon(1e-12));
    CHECK(span_db(make_builtin("gradient", 320, 240, 1, p)) == Approx(100.0).epsilon(1e-12));
    CHECK(span_db(make_builtin("lognormal", 320, 240, 1, p)) == Approx(118.1).margin(0.1));
    CHECK(span_db(make_builtin("bimodal", 320, 240, 1, p)) == Approx(113.3).margin(0.1));
    CHECK(span_db(make_builtin("room", 320, 240, 1, p)) == Approx(128.6).margin(0.1));
}

TEST_CASE("unknown builtin names and bad builtin parameters are refused naming the key", "[stimuli][builtin][errors]")
{
    SceneConfig cfg;
    cfg.file = "builtin:rooom";
    CHECK_THROWS_WITH(make_stimulus(cfg, 32, 24),
                      Contains("scene.file = builtin:rooom") && Contains("room, step_wedge"));
    cfg.file = "builtin:step_wedge";
    cfg.builtin.steps = 40;
    CHECK_THROWS_WITH(make_stimulus(cfg, 32, 24), Contains("scene.builtin.steps = 40"));
    cfg.file = "builtin:bimodal";
    cfg.builtin.bright_fraction = 1.0;
    CHECK_THROWS_WITH(make_stimulus(cfg, 32, 24), Contains("scene.builtin.bright_fraction = 1"));
    cfg.file = "builtin:lognormal";
    cfg.builtin.log_sigma = 0.0;
    CHECK_THROWS_WITH(make_stimulus(cfg, 32, 24), Contains("scene.builtin.log_sigma = 0"));
    cfg.file = "builtin:room";
    cfg.crop_x = 3;
    CHECK_THROWS_WITH(make_stimulus(cfg, 32, 24), Contains("scene.crop_x") && Contains("builtin:room"));
}

TEST_CASE("span_db uses the positive entries and the quantile variant ignores outliers", "[stimuli][span]")
{
    cv::Mat_<double> m(1, 5);
    m << 0.0, 1e-3, 1.0, 10.0, std::numeric_limits<double>::infinity();
    CHECK(span_db(m) == Approx(80.0).epsilon(1e-12));  // 1e-3 .. 10
    CHECK(span_db(cv::Mat_<double>(2, 2, 0.0)) == 0.0);
    cv::Mat_<double> r(1, 1001);
    for (int i = 0; i <= 1000; ++i) r(0, i) = 1.0 + i;  // 1 .. 1001
    r(0, 0) = 1e-9;                                     // one outlier
    CHECK(span_db_quantile(r, 0.01, 0.99) == Approx(20 * std::log10(991.0 / 11.0)).epsilon(1e-12));
}

TEST_CASE("value noise: reused cell corners give a fresh evaluation's bits in any order and across layers",
          "[stimuli][noise]")
{
    // The noise keeps each layer's last cell corners; this evaluates it in a
    // scattered order (cells and layers interleaved, slots shared, two seeds)
    // against the formula written out with fresh lattice values.
    auto fresh = [](std::uint64_t seed, std::uint64_t layer, double x, double y) {
        auto lat = [&](std::int64_t i, std::int64_t j) { return 2.0 * noise::uniform(seed, layer, i, j) - 1.0; };
        auto quintic = [](double t) { return t * t * t * (t * (t * 6.0 - 15.0) + 10.0); };
        const double fx = std::floor(x), fy = std::floor(y);
        const auto ix = static_cast<std::int64_t>(fx), iy = static_cast<std::int64_t>(fy);
        const double tx = quintic(x - fx), ty = quintic(y - fy);
        const double a = lat(ix, iy) + (lat(ix + 1, iy) - lat(ix, iy)) * tx;
        const double b = lat(ix, iy + 1) + (lat(ix + 1, iy + 1) - lat(ix, iy + 1)) * tx;
        return a + (b - a) * ty;
    };
    std::uint64_t state = 12345;
    auto next = [&] { return state = noise::mix64(state); };
    int mismatches = 0, reused = 0;
    double last_x = 0, last_y = 0;
    std::uint64_t seed = 1, layer = 0;
    for (int k = 0; k < 20000; ++k) {
        // Calls stay near the previous point of the same layer (mostly the same
        // cell: reused corners), take the same point with the other seed or
        // another layer (some share a slot), or jump anywhere.
        const int mode = int(next() % 5);
        const bool near = mode < 2;
        if (mode == 2) seed = 3 - seed;
        if (mode == 3) layer = next() % 2000;
        if (mode == 4) seed = 1 + next() % 2, layer = next() % 2000;
        const double x = near       ? last_x + 0.01 * noise::to_unit(next())
                         : mode < 4 ? last_x
                                    : 200.0 * noise::to_unit(next()) - 100.0;
        const double y = mode < 4 ? last_y : 200.0 * noise::to_unit(next()) - 100.0;
        reused += near;
        mismatches += noise::value_noise(seed, layer, x, y) != fresh(seed, layer, x, y);
        last_x = x, last_y = y;
    }
    CHECK(reused > 5000);  // the near calls
    CHECK(mismatches == 0);
}
