// Noise and mismatch model: generators, fixed patterns, temporal noise,
// statistics and bad input.  No simulation here.
#include "app/characterize_command.hpp"
#include "app/full_config.hpp"
#include "config/param_registry.hpp"
#include "kernels/rng.hpp"
#include "noise/noise_model.hpp"

#include "noise_test_support.hpp"

#include <catch2/catch.hpp>
#include <tbb/global_control.h>

#include <cmath>

using namespace sehdr;

namespace {

double mean(const cv::Mat_<double>& m) { return cv::mean(m)[0]; }
double stddev(const cv::Mat_<double>& m)
{
    cv::Scalar mu, s;
    cv::meanStdDev(m, mu, s);
    return s[0] * std::sqrt(double(m.total()) / double(m.total() - 1));
}
bool same(const cv::Mat_<double>& a, const cv::Mat_<double>& b)
{
    return a.size() == b.size() && std::memcmp(a.data, b.data, a.total() * sizeof(double)) == 0;
}

// A sample variance of n normal-ish values is within 5 standard errors.
void check_variance(double var, double expected, double n)
{
    INFO("variance " << var << " expected " << expected << " n " << n);
    CHECK(std::fabs(var - expected) <= 5.0 * expected * std::sqrt(2.0 / (n - 1)));
}

std::string error_of(const std::function<void()>& f)
{
    try {
        f();
    } catch (const config::ConfigError& e) {
        return e.what();
    }
    return "(no error)";
}

}  // namespace

TEST_CASE("Poisson generator has mean and variance mu at small and large means", "[noise][rng]")
{
    for (double mu : {0.7, 6.5, 42.0, 1.9e5}) {
        const auto c = rng::CounterRng::per_frame(3, 99, 1);
        const int n = 200000;
        double s = 0, s2 = 0;
        for (int i = 0; i < n; ++i) {
            const double k = c.poisson(std::uint64_t(i), mu);
            REQUIRE(k == std::floor(k));
            s += k;
            s2 += k * k;
        }
        const double m = s / n, v = s2 / n - m * m;
        INFO("mu " << mu);
        CHECK(std::fabs(m - mu) <= 5 * std::sqrt(mu / n));
        check_variance(v, mu, n);
    }
}

TEST_CASE("normal generator: mean 0 and variance 1 and deterministic per counter", "[noise][rng]")
{
    const auto c = rng::CounterRng::per_frame(1, 2, 3), d = rng::CounterRng::per_frame(1, 2, 3),
               e = rng::CounterRng::per_frame(1, 2, 4);
    double s = 0, s2 = 0;
    const int n = 200000;
    for (int i = 0; i < n; ++i) {
        const double z = c.normal(std::uint64_t(i));
        REQUIRE(z == d.normal(std::uint64_t(i)));
        s += z;
        s2 += z * z;
    }
    CHECK(std::fabs(s / n) < 5 / std::sqrt(double(n)));
    check_variance(s2 / n, 1.0, n);
    CHECK(c.normal(17) != e.normal(17));
}

TEST_CASE("photon shot noise: variance of the collected electrons equals their mean", "[noise][shot]")
{
    auto cfg = testing::noise_test_config(200, 150, true, false);
    cfg.noise.noise.read_sigma_v = 0;
    cfg.noise.noise.reset_ktc = false;
    cfg.noise.noise.pulse_ktc = false;
    cfg.noise.noise.va_shot = false;
    cfg.noise.noise.dark.large_a = cfg.noise.noise.dark.small_a = 0;
    const noise::NoiseModel nm(cfg.core, cfg.noise);
    const auto fx = nm.frame(3);
    REQUIRE(fx.at_readout);
    CHECK(fx.va_reset_noise_v.empty());
    CHECK(fx.dark_px_a.empty());
    const double c_px = cfg.core.pixel.c_px_f, q = noise::kElementaryCharge_C;
    for (double electrons : {25.0, 2500.0, 90000.0}) {
        const double t = 0.05, i_a = electrons * q / t;
        cv::Mat_<double> I(150, 200, i_a), Q(150, 200, t);
        cv::Mat_<double> vpx(150, 200, 1.0);
        fx.at_readout(vpx, Q, I);
        cv::Mat_<double> ne = (1.0 - vpx) * (c_px / q);  // electron deviation from the mean
        INFO("electrons " << electrons);
        CHECK(std::fabs(mean(ne)) <= 5 * std::sqrt(electrons / 30000.0));
        const double s = stddev(ne);
        check_variance(s * s, electrons, 30000);
    }
}

TEST_CASE("kTC noise: sigma equals sqrt(kT/C) at reset on both nodes and on Va at every pulse end", "[noise][ktc]")
{
    auto cfg = testing::noise_test_config(300, 200, true, false);
    cfg.core.pixel.c_px_f = 30e-15;
    cfg.core.pixel.c_a_f = 10e-15;
    cfg.noise.noise.va_shot = false;
    const noise::NoiseModel nm(cfg.core, cfg.noise);
    const auto fx = nm.frame(0);
    const double kt = noise::kBoltzmann_J_per_K * 300.0;
    REQUIRE(!fx.vpx_reset_noise_v.empty());
    const double n = 60000;
    const double s_px = stddev(fx.vpx_reset_noise_v), s_a = stddev(fx.va_reset_noise_v);
    check_variance(s_px * s_px, kt / 30e-15, n);
    check_variance(s_a * s_a, kt / 10e-15, n);
    CHECK(std::sqrt(kt / 30e-15) == Approx(0.3715e-3).epsilon(0.002));  // docs/design.md §3: 0.37 mV @ 30 fF
    CHECK(std::sqrt(kt / 10e-15) == Approx(0.6435e-3).epsilon(0.002));  // docs/design.md §3: 0.64 mV @ 10 fF
    REQUIRE(fx.at_pulse_end);
    cv::Mat_<double> va1(200, 300, 0.0), va2(200, 300, 0.0);
    fx.at_pulse_end(va1);
    fx.at_pulse_end(va2);  // the second pulse draws fresh noise
    const double s1 = stddev(va1);
    check_variance(s1 * s1, kt / 10e-15, n);
    CHECK(!same(va1, va2));
    CHECK(std::fabs(cv::mean(va1.mul(va2))[0]) < 5 * kt / 10e-15 / std::sqrt(n));
    // Temperature scales it: 0 K means no kTC at all.
    cfg.noise.noise.temperature_k = 0;
    const auto cold = noise::NoiseModel(cfg.core, cfg.noise).frame(0);
    CHECK(cold.vpx_reset_noise_v.empty());
    CHECK(!cold.at_pulse_end);
}

TEST_CASE("fixed patterns are identical across frames for one seed and differ for another seed", "[noise][fpn]")
{
    auto cfg = testing::noise_test_config(64, 48, true, true);
    cfg.noise.noise.va_shot = false;  // the threshold plane is then the pure fixed pattern
    const noise::NoiseModel a(cfg.core, cfg.noise);
    const auto f0 = a.frame(0), f7 = a.frame(7);
    REQUIRE(!f0.prnu_gain.empty());
    for (auto [p, q] : {std::pair{&f0.prnu_gain, &f7.prnu_gain},
                        {&f0.small_ratio_gain, &f7.small_ratio_gain},
                        {&f0.vth_offset_v, &f7.vth_offset_v},
                        {&f0.dark_px_a, &f7.dark_px_a},
                        {&f0.dark_a_a, &f7.dark_a_a}})
        CHECK(same(*p, *q));
    // The same model rebuilt (another run) gives the same patterns.
    const noise::NoiseModel a2(cfg.core, cfg.noise);
    CHECK(same(a2.prnu_gain(), a.prnu_gain()));
    CHECK(same(a2.dark_px_a(), a.dark_px_a()));
    // Temporal parts change from frame to frame, and repeat for the same frame.
    CHECK(!same(f0.va_reset_noise_v, f7.va_reset_noise_v));
    CHECK(same(f0.va_reset_noise_v, a2.frame(0).va_reset_noise_v));
    // Another seed, other patterns.
    auto cfg2 = cfg;
    cfg2.noise.mismatch.seed = 8;
    const noise::NoiseModel b(cfg2.core, cfg2.noise);
    CHECK(!same(b.prnu_gain(), a.prnu_gain()));
    CHECK(!same(b.vth_offset_v(), a.vth_offset_v()));
    CHECK(!same(b.dark_px_a(), a.dark_px_a()));
    // The patterns have the configured statistics.
    CHECK(stddev(a.prnu_gain()) == Approx(0.01).epsilon(0.1));
    CHECK(stddev(a.vth_offset_v()) == Approx(0.010).epsilon(0.1));
    CHECK(stddev(a.small_ratio_gain()) == Approx(0.02).epsilon(0.1));
    // Another noise seed changes the temporal parts only.
    auto cfg3 = cfg;
    cfg3.noise.noise.seed = 2;
    const noise::NoiseModel c(cfg3.core, cfg3.noise);
    CHECK(same(c.prnu_gain(), a.prnu_gain()));
    CHECK(!same(c.frame(0).va_reset_noise_v, f0.va_reset_noise_v));
}

TEST_CASE("noise planes do not depend on the thread count", "[noise][determinism]")
{
    auto cfg = testing::noise_test_config(97, 61, true, true);
    cv::Mat_<double> a, b, va1(61, 97, 0.0), va2(61, 97, 0.0);
    {
        tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
        const auto fx = noise::NoiseModel(cfg.core, cfg.noise).frame(4);
        a = fx.vth_offset_v.clone();
        fx.at_pulse_end(va1);
    }
    {
        tbb::global_control four(tbb::global_control::max_allowed_parallelism, 4);
        const auto fx = noise::NoiseModel(cfg.core, cfg.noise).frame(4);
        b = fx.vth_offset_v.clone();
        fx.at_pulse_end(va2);
    }
    CHECK(same(a, b));
    CHECK(same(va1, va2));
}

TEST_CASE("dark current doubles every doubling temperature and carries DSNU and hot pixels", "[noise][dark]")
{
    auto cfg = testing::noise_test_config(200, 100, true, true);
    const noise::DarkCurrentConfig& d = cfg.noise.noise.dark;
    CHECK(noise::dark_current_at(1e-15, d, 307.0) == Approx(2e-15));
    CHECK(noise::dark_current_at(1e-15, d, 286.0) == Approx(0.25e-15));
    cfg.noise.mismatch.hot_fraction = 0;
    const noise::NoiseModel nm(cfg.core, cfg.noise);
    CHECK(mean(nm.dark_px_a()) == Approx(0.5e-15).epsilon(0.02));
    CHECK(stddev(nm.dark_px_a()) / 0.5e-15 == Approx(0.2).epsilon(0.05));
    cfg.noise.mismatch.hot_fraction = 0.01;
    cfg.noise.mismatch.dsnu = 0;
    const noise::NoiseModel hot(cfg.core, cfg.noise);
    int n_hot = 0;
    for (double v : hot.dark_px_a()) n_hot += v > 0.5e-15 * 1.0000001;
    CHECK(n_hot == Approx(200).margin(5 * std::sqrt(200.0)));
    CHECK(mean(hot.dark_px_a()) == Approx(0.5e-15 * (1 + 0.01 * 20)).epsilon(0.1));
}

TEST_CASE("every switch off: the model hands the array nothing", "[noise][off]")
{
    auto cfg = testing::noise_test_config(16, 12, false, false);
    const auto fx = noise::NoiseModel(cfg.core, cfg.noise).frame(0);
    CHECK(fx.prnu_gain.empty());
    CHECK(fx.vth_offset_v.empty());
    CHECK(fx.dark_px_a.empty());
    CHECK(!fx.at_readout);
    CHECK(!fx.at_pulse_end);
    // Masters on, every magnitude zero: nothing either.
    auto z = testing::noise_test_config(16, 12, true, true);
    auto& n = z.noise.noise;
    n.photon_shot = n.va_shot = n.reset_ktc = n.pulse_ktc = false;
    n.read_sigma_v = n.dark.large_a = n.dark.small_a = 0;
    auto& m = z.noise.mismatch;
    m.prnu = m.ratio_sigma = m.threshold_sigma_v = m.dsnu = m.hot_fraction = 0;
    const auto fz = noise::NoiseModel(z.core, z.noise).frame(0);
    CHECK(fz.prnu_gain.empty());
    CHECK(fz.small_ratio_gain.empty());
    CHECK(fz.vth_offset_v.empty());
    CHECK(fz.dark_px_a.empty());
    CHECK(fz.va_reset_noise_v.empty());
    CHECK(fz.vpx_reset_noise_v.empty());
    CHECK(!fz.at_readout);
    CHECK(!fz.at_pulse_end);
}

TEST_CASE("bad noise input is a ConfigError naming the key", "[noise][errors]")
{
    auto with = [](const std::string& assignment) {
        return error_of([&] {
            config::Registry reg;
            app::FullConfig c;
            app::register_all(reg, c);
            reg.set_assignment(assignment);
            app::validate_all(c);
        });
    };
    CHECK_THAT(with("noise.read_sigma=-1e-3"), Catch::Contains("noise.read_sigma"));
    CHECK_THAT(with("noise.temperature=-1"), Catch::Contains("noise.temperature"));
    CHECK_THAT(with("noise.dark_current.large=-1e-15"), Catch::Contains("noise.dark_current.large"));
    CHECK_THAT(with("mismatch.prnu=-0.01"), Catch::Contains("mismatch.prnu"));
    CHECK_THAT(with("mismatch.threshold_sigma=-0.01"), Catch::Contains("mismatch.threshold_sigma"));
    CHECK_THAT(with("mismatch.dsnu=-1"), Catch::Contains("mismatch.dsnu"));
    CHECK_THAT(with("characterize.points=10"), Catch::Contains("characterize.points"));
    // Configs built in code are checked again.
    noise::NoiseConfig nc;
    {
        config::Registry reg;
        noise::register_noise_params(reg, nc);
    }
    nc.noise.temperature_k = -3;
    CHECK_THAT(error_of([&] { noise::validate_noise(nc); }), Catch::Contains("noise.temperature"));
    nc.noise.temperature_k = 300;
    nc.mismatch.ratio_sigma = -0.1;
    CHECK_THAT(error_of([&] { noise::validate_noise(nc); }), Catch::Contains("mismatch.ratio_sigma"));
    nc.mismatch.ratio_sigma = 0.02;
    nc.noise.dark.small_a = -1;
    CHECK_THAT(error_of([&] { noise::validate_noise(nc); }), Catch::Contains("noise.dark_current.small"));
    // Unknown presets.
    CHECK_THAT(error_of([] { app::preset_yaml("protoype"); }), Catch::Contains("--preset protoype"));
}

TEST_CASE("the prototype preset and stimuli/presets/prototype.yaml load and validate", "[noise][preset]")
{
    config::Registry reg;
    app::FullConfig c;
    app::CharacterizeArgs a;
    a.preset = "prototype";
    app::load_characterize_config(reg, c, a);
    CHECK(c.core.array.width == 320);
    CHECK(c.core.array.height == 240);
    CHECK(c.core.adc.bits == 8);
    CHECK(c.scene.radiometry.pitch_m == Approx(19.6e-6));
    CHECK(c.core.effects.noise_enabled);
    CHECK(c.core.effects.mismatch_enabled);
    config::Registry reg2;
    app::FullConfig c2;
    app::register_all(reg2, c2);
    reg2.load_yaml_file(std::string(SEHDR_SOURCE_DIR) + "/stimuli/presets/prototype.yaml");
    app::validate_all(c2);
    CHECK(reg2.to_json() == reg.to_json());
}
