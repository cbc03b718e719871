// scene.units: each conversion against a value computed by hand.
#include <catch2/catch.hpp>

#include <opencv2/imgcodecs.hpp>

#include "sc_test_support.hpp"
#include "stimuli/radiometry.hpp"
#include "stimuli/stimulus.hpp"

using namespace sehdr::stimuli;
using Catch::Matchers::Contains;

namespace {
// A 4x2 scene file whose every pixel is `v`, except pixel (0,0) = 2v.
std::string scene_file(const std::string& name, float v)
{
    const auto dir = sehdr::testing::scratch_dir(name);
    cv::Mat_<float> m(2, 4, v);
    m(0, 0) = 2 * v;
    auto p = (dir / "s.exr").string();
    REQUIRE(cv::imwrite(p, m));
    return p;
}

cv::Mat_<double> load(const SceneConfig& cfg) { return make_stimulus(cfg, 4, 2)->frame(0, 0.1).photocurrent_a; }
}  // namespace

TEST_CASE("photon flux per lux at 555 nm is 4.0907e15 /(s m2 lx)", "[stimuli][radiometry]")
{
    // E_photon = h c / λ = 6.62607015e-34 · 299792458 / 555e-9 = 3.57925e-19 J;
    // 1 lx = 1/683 W/m² at 555 nm → 1 / (683 · 3.57925e-19) = 4.09068e15.
    CHECK(Radiometry{}.photon_flux_per_lux == Approx(4.09068e15).epsilon(1e-5));
}

TEST_CASE("photocurrent units: value x scale amperes", "[stimuli][radiometry]")
{
    SceneConfig cfg;
    cfg.file = scene_file("stim-units-pc", 2.5f);
    cfg.units = sehdr::stimuli::SceneUnits::photocurrent;
    cfg.scale = 1e-12;
    const auto f = load(cfg);
    CHECK(f(1, 1) == 2.5e-12);
    CHECK(f(0, 0) == 5e-12);
}

TEST_CASE("illuminance units: 10 lx on a default pixel gives 0.3147 pA", "[stimuli][radiometry]")
{
    // I = q·QE·FF·p²·K·E = 1.602176634e-19 · 0.5 · 0.25 · (19.6e-6)² · 4.09068e15 · 10
    //   = 2.00272e-20 · 3.8416e-10 · 4.09068e15 · 10 = 3.14723e-13 A.
    SceneConfig cfg;
    cfg.file = scene_file("stim-units-lux", 10.0f);
    cfg.units = sehdr::stimuli::SceneUnits::illuminance;
    CHECK(load(cfg)(1, 2) == Approx(3.14723e-13).epsilon(1e-5));
}

TEST_CASE("luminance units: 100 cd/m2 at f/2, T = 0.9 gives 17.67 lx and 0.5562 pA", "[stimuli][radiometry]")
{
    // E = π·L·T/(4N²) = π · 100 · 0.9 / 16 = 17.6715 lx; I = 17.6715 · 3.14723e-14 = 5.56161e-13 A.
    Radiometry r;
    CHECK(lux_per_luminance(r) * 100.0 == Approx(17.6715).epsilon(1e-5));
    SceneConfig cfg;
    cfg.file = scene_file("stim-units-nit", 100.0f);
    cfg.units = sehdr::stimuli::SceneUnits::luminance;
    CHECK(load(cfg)(1, 3) == Approx(5.56161e-13).epsilon(1e-5));
}

TEST_CASE("luminance units follow every radiometric key", "[stimuli][radiometry]")
{
    // N = 1.4, T = 1, p = 10 µm, FF = 0.5, QE = 0.8, K = 1e16, L = 4 cd/m²:
    // E = π·4/(4·1.96) = 1.602853 lx; I = 1.602176634e-19·0.8·0.5·1e-10·1e16·1.602853 = 1.027222e-13 A.
    SceneConfig cfg;
    cfg.file = scene_file("stim-units-keys", 4.0f);
    cfg.units = sehdr::stimuli::SceneUnits::luminance;
    cfg.radiometry = {10e-6, 0.5, 0.8, 1.4, 1.0, 1e16};
    CHECK(load(cfg)(1, 1) == Approx(1.027222e-13).epsilon(1e-6));
}

TEST_CASE("relative units: frame 0's mean is scene.mean_photocurrent, ratios kept", "[stimuli][radiometry]")
{
    // Values v·{2, 1 ×7}: mean 9v/8, so (0,0) → 2·8/9·I_mean, the rest 8/9·I_mean.
    SceneConfig cfg;
    cfg.file = scene_file("stim-units-rel", 1234.5f);
    cfg.units = sehdr::stimuli::SceneUnits::relative;
    cfg.mean_photocurrent_a = 3e-12;
    const auto f = load(cfg);
    CHECK(cv::mean(f)[0] == Approx(3e-12).epsilon(1e-14));
    CHECK(f(0, 0) == Approx(16.0 / 9.0 * 3e-12).epsilon(1e-14));
    CHECK(f(1, 3) == Approx(8.0 / 9.0 * 3e-12).epsilon(1e-14));
}

TEST_CASE("bad radiometric values are refused naming the key", "[stimuli][radiometry][errors]")
{
    const auto refused = [](auto mutate) {
        SceneConfig cfg;
        cfg.units = sehdr::stimuli::SceneUnits::luminance;
        mutate(cfg);
        return [cfg] { make_stimulus(cfg, 8, 8); };
    };
    CHECK_THROWS_WITH(refused([](SceneConfig& c) { c.radiometry.fill_factor = 0.0; })(),
                      Contains("pixel.fill_factor = 0"));
    CHECK_THROWS_WITH(refused([](SceneConfig& c) { c.radiometry.quantum_efficiency = 1.5; })(),
                      Contains("pixel.quantum_efficiency = 1.5"));
    CHECK_THROWS_WITH(refused([](SceneConfig& c) { c.radiometry.f_number = -2; })(), Contains("optics.f_number = -2"));
    CHECK_THROWS_WITH(refused([](SceneConfig& c) { c.radiometry.transmission = 1.1; })(),
                      Contains("optics.transmission = 1.1"));
    CHECK_THROWS_WITH(refused([](SceneConfig& c) { c.mean_photocurrent_a = 0; })(),
                      Contains("scene.mean_photocurrent = 0"));
    // Only a cast gets past the registry's name table.
    CHECK_THROWS_WITH(refused([](SceneConfig& c) { c.units = static_cast<sehdr::stimuli::SceneUnits>(9); })(),
                      Contains("scene.units = #9") && Contains("luminance"));
}

TEST_CASE("builtin scenes refuse photocurrent and illuminance units", "[stimuli][radiometry][errors]")
{
    SceneConfig cfg;
    for (const char* u : {"photocurrent", "illuminance"}) {
        REQUIRE(sehdr::stimuli::from_name(std::string(u), cfg.units));
        CHECK_THROWS_WITH(make_stimulus(cfg, 8, 8), Contains(std::string("scene.units = ") + u) &&
                                                        Contains("builtin:room") && Contains("luminance"));
    }
}
