// The SystemC model (sequencer + chip + ADC path) against the closed form of
// docs/design.md §2.  One simulation per TEST_CASE.
#include "system_harness.hpp"

#include <catch2/catch.hpp>

using namespace sehdr;
using namespace sehdr::testing;

namespace {

double max_abs_diff(const cv::Mat_<double>& a, const cv::Mat_<double>& b) { return cv::norm(a, b, cv::NORM_INF); }

void check_frames_match(const app::FullConfig& cfg, const cv::Mat_<double>& I, int frames)
{
    const auto run = run_system(cfg, I, frames);
    REQUIRE(int(run.frames.size()) >= frames);
    const auto cf = closed_form_for(cfg, I, cfg.core.sequencer.t_adj_s);
    for (int f = 0; f < frames; ++f) {
        INFO("frame " << f);
        CHECK(max_abs_diff(run.frames[f].vpx_v, cf.vpx_v) <= 1e-9);
        CHECK(max_abs_diff(run.frames[f].q_s, cf.q_s) <= 1e-12);
        CHECK(double(run.tuned[f].info.t_adj_ps) * 1e-12 == Approx(cfg.core.sequencer.t_adj_s));
    }
}

}  // namespace

TEST_CASE("chip equals the closed form on a random 80 dB scene, T_adj = 1.3 ms", "[system][oracle]")
{
    auto cfg = test_config(37, 23);
    cfg.core.sequencer.t_adj_s = 1.3e-3;
    check_frames_match(cfg, random_plane(37, 23, 1e-14, 4.0, 1), 2);
}

TEST_CASE("chip equals the closed form with 50 us pulses (common phase inside each pulse)", "[system][oracle]")
{
    auto cfg = test_config(30, 20);
    cfg.core.sequencer.t_adj_s = 2.1e-3;
    cfg.core.switches.pulse_width_s = 50e-6;
    check_frames_match(cfg, random_plane(30, 20, 1e-13, 3.0, 2), 1);
}

TEST_CASE("chip equals the closed form when bright Va nodes clip at their floor", "[system][oracle]")
{
    auto cfg = test_config(31, 17);
    cfg.core.sequencer.t_adj_s = 4e-3;
    const auto I = random_plane(31, 17, 1e-13, 4.0, 3);  // up to 1 nA: Va reaches 0 V within 30 us
    const auto cf = closed_form_for(cfg, I, 4e-3);
    int clipped = 0;
    for (double v : cf.va_v) clipped += v <= cfg.core.pixel.va_floor_v;
    REQUIRE(clipped > 10);
    // Clipped charge is lost: every pulse mean is above the unclipped global ramp.
    double mean_a = 0;
    for (double i : I) mean_a += i / (cfg.core.pixel.m * cfg.core.pixel.c_a_f);
    mean_a /= double(I.total());
    REQUIRE(!cf.pulse_means_v.empty());
    CHECK(cf.pulse_means_v[0] > cfg.core.pixel.v_reset_v - mean_a * 4e-3 + 0.01);
    check_frames_match(cfg, I, 1);
}

TEST_CASE("T_adj = 0 is global adaptation: every pixel stops at the mean's crossing time", "[system][limits]")
{
    auto cfg = test_config(33, 21);
    cfg.core.sequencer.t_adj_s = 0.0;
    const auto I = random_plane(33, 21, 1e-14, 4.0, 4);
    const auto run = run_system(cfg, I, 1);
    REQUIRE(!run.frames.empty());
    double mean_a = 0;
    for (double i : I) mean_a += i / (cfg.core.pixel.m * cfg.core.pixel.c_a_f);
    mean_a /= double(I.total());
    const double t_cross = (cfg.core.pixel.v_reset_v - cfg.core.pixel.v_mid_v) / mean_a;
    REQUIRE(t_cross < cfg.core.sequencer.t_max_s);
    double worst = 0;
    for (double q : run.frames[0].q_s) worst = std::max(worst, std::fabs(q - t_cross));
    CHECK(worst <= 1e-12 * t_cross);
    CHECK(max_abs_diff(run.frames[0].vpx_v, closed_form_for(cfg, I, 0.0).vpx_v) <= 1e-9);
}

TEST_CASE("T_adj >= T_max is local adaptation: every pixel crossing within T_max ends at Vmid", "[system][limits]")
{
    auto cfg = test_config(29, 19);
    cfg.core.sequencer.t_adj_s = 0.25;  // > t_max: no pulse at all
    cfg.core.sequencer.frame_period_s = 0.11;
    const auto I = random_plane(29, 19, 1e-14, 4.0, 5);
    const auto run = run_system(cfg, I, 1);
    REQUIRE(!run.frames.empty());
    int crossing = 0, dark = 0;
    const double k = 1.0 / (cfg.core.pixel.m * cfg.core.pixel.c_a_f);
    for (int y = 0; y < I.rows; ++y)
        for (int x = 0; x < I.cols; ++x) {
            const double t_cross = (cfg.core.pixel.v_reset_v - cfg.core.pixel.v_mid_v) / (I(y, x) * k);
            if (t_cross < cfg.core.sequencer.t_max_s) {
                ++crossing;
                CHECK(run.frames[0].vpx_v(y, x) == Approx(cfg.core.pixel.v_mid_v).margin(1e-9));
            } else {
                ++dark;
                CHECK(run.frames[0].q_s(y, x) == Approx(cfg.core.sequencer.t_max_s).epsilon(1e-12));
            }
        }
    CHECK(crossing > 100);
    CHECK(dark > 10);
}

TEST_CASE("chip equals the closed form under 100 Hz flicker: illumination segments are exact breakpoints",
          "[system][oracle][flicker]")
{
    auto cfg = test_config(27, 19);
    cfg.core.sequencer.t_adj_s = 1.7e-3;
    cfg.core.switches.pulse_width_s = 20e-6;
    // Piecewise-constant rectified sine, 8 segments per 10 ms period, phase not
    // aligned with the pulses, so segment boundaries fall inside pulses and gaps.
    std::vector<stimuli::GainSegment> gain{{0.0, 1.0}};
    for (int k = 1; k * 1.25e-3 + 0.37e-3 < 0.1; ++k)
        gain.push_back({k * 1.25e-3 + 0.37e-3, 0.2 + 1.6 * std::fabs(std::sin(3.14159265358979 * (k % 8 + 0.5) / 8))});
    const auto I = random_plane(27, 19, 1e-14, 4.0, 8);
    const auto run = run_system(cfg, I, 1, "", {}, gain);
    REQUIRE(!run.frames.empty());
    const auto cf = closed_form_for(cfg, I, 1.7e-3, gain);
    CHECK(cv::norm(run.frames[0].vpx_v, cf.vpx_v, cv::NORM_INF) <= 1e-9);
    CHECK(cv::norm(run.frames[0].q_s, cf.q_s, cv::NORM_INF) <= 1e-12);
    CHECK(cv::norm(run.frames[0].tint_s, cf.tint_s, cv::NORM_INF) <= 1e-12);
    // The flicker matters: the constant-light closed form is far off.
    CHECK(cv::norm(closed_form_for(cfg, I, 1.7e-3).vpx_v, cf.vpx_v, cv::NORM_INF) > 1e-3);
}
