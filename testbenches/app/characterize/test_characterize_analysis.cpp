// The analysis half of `sehdr characterize` on its own (no simulation): a
// synthetic series drawn from the EMVA 1288 linear model with known gain,
// quantum efficiency, dark noise and saturation must give them back.
#include "app/characterize_analysis.hpp"
#include "config/param_registry.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <random>

using namespace sehdr;

namespace {

app::FullConfig config_12bit()
{
    config::Registry reg;
    app::FullConfig c;
    app::register_all(reg, c);
    c.core.array.width = 64;
    c.core.array.height = 48;
    c.core.adc.bits = 12;
    c.core.adc.v_dark_v = 1.53;
    c.core.adc.v_sat_v = 0.3;
    c.core.sequencer.t_row_s = 1e-6;
    return c;
}

// One frame of the linear camera model: y = round(mu_d + K (e- + shot) + dark noise), clipped.
cv::Mat frame(const app::CharacterizationPlan& plan, double i_a, double mu_d_dn, double sigma_d_dn,
              std::mt19937_64& rng)
{
    const int w = plan.cfg.core.array.width, h = plan.cfg.core.array.height, top = plan.adc.top_code();
    const double electrons = i_a * plan.t_exp_s / noise::kElementaryCharge_C;
    std::normal_distribution<double> n01(0.0, 1.0);
    cv::Mat m(h, w, CV_16U);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const double e = electrons + std::sqrt(electrons) * n01(rng);
            const double v = mu_d_dn + plan.K_analytic * e + sigma_d_dn * n01(rng);
            m.at<std::uint16_t>(y, x) = std::uint16_t(std::clamp(std::lround(v), 0L, long(top)));
        }
    return m;
}

}  // namespace

TEST_CASE("characterize analysis: a synthetic linear-model series gives back K, QE, dark noise and saturation",
          "[app][characterize][analysis]")
{
    const auto plan = app::plan_characterization(config_12bit());
    REQUIRE(plan.frames() == 2 * plan.dark_frames + 2 * plan.points);
    CHECK(plan.cfg.core.sequencer.linear_test_mode);
    CHECK(plan.cfg.tuner.policy == sehdr::tuner::PolicyKind::fixed);
    const double mu_d = 40.0, sigma_d = 2.0;  // DN: well above the 0.49 DN quantization limit
    std::mt19937_64 rng(7);
    std::vector<cv::Mat> codes;
    for (double i : plan.levels_a) codes.push_back(frame(plan, i, mu_d, sigma_d, rng));
    const auto c = app::analyse_characterization(plan, codes);
    INFO(c.json.dump(1).substr(0, 2000));
    // Every point's variance is known to sqrt(2/N) = 2 % (N = 3072 pixels), the fit over many points far better.
    CHECK(c.K_dn_per_e == Approx(plan.K_analytic).epsilon(0.03));
    // The synthetic QE is 1 per electron: mean = mu_d + K eta mu_p with eta = QE x fill factor.
    CHECK(c.eta == Approx(plan.eta_analytic).epsilon(0.03));
    CHECK_FALSE(c.dark_noise_quantization_limited);
    // sigma_d in electrons: sqrt(sigma_d^2 - 1/12) / K (the standard removes the quantization variance).
    CHECK(c.dark_noise_e == Approx(std::sqrt(sigma_d * sigma_d - 1.0 / 12) / plan.K_analytic).epsilon(0.05));
    // Saturation: the variance maximum lies where the mean nears the top code.
    const double top_e = (plan.adc.top_code() - mu_d) / plan.K_analytic;
    CHECK(c.saturation_e < top_e);
    CHECK(c.saturation_e > 0.8 * top_e);
    CHECK(double(c.json["dark_signal_dn"]) == Approx(mu_d).margin(0.1));
    // Same images, same figures: the analysis is a pure function of the plan and the codes.
    CHECK(app::analyse_characterization(plan, codes).json.dump() == c.json.dump());  // dump: NaN (null) != NaN
}

TEST_CASE("characterize analysis: a series that does not match the plan is refused", "[app][characterize][analysis]")
{
    const auto plan = app::plan_characterization(config_12bit());
    std::vector<cv::Mat> codes(std::size_t(plan.frames() - 1), cv::Mat(48, 64, CV_16U, cv::Scalar(0)));
    CHECK_THROWS_WITH(app::analyse_characterization(plan, codes), Catch::Contains("code images for a plan of"));
}

TEST_CASE("characterize plan: a dark level at the top code is refused naming the keys", "[app][characterize][analysis]")
{
    auto c = config_12bit();
    c.core.adc.v_dark_v = 1.8;  // the reset level (1.5 V) already maps to the top code
    c.core.adc.v_sat_v = 1.5;
    try {
        app::plan_characterization(c);
        FAIL("no error");
    } catch (const config::ConfigError& e) {
        CHECK_THAT(std::string(e.what()), Catch::Contains("adc.v_dark") && Catch::Contains("top code"));
    }
}
