// The finite-RC switch network through the full SystemC system (issue 5,
// items 4 and 6).  One simulation per TEST_CASE (ctest runs each alone).
//
// Scene: QVGA, left half a bright background, right half a dark one, and a
// lattice of small patches at three probe photocurrents in both halves, so
// that pixels of equal photocurrent sit in differently lit surroundings.
// With ideal (or complete) redistribution the tone curve is global and those
// pixels end at the same Vpx; with an incomplete one they do not.
#include "system_harness.hpp"
#include "tone_curve_metric.hpp"

#include "rc/rc_redistributor.hpp"
#include "sc/photodiode_array.hpp"

#include "switches/rc_switches.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <iostream>

using namespace sehdr;
using namespace sehdr::testing;

namespace {

constexpr int kW = 320, kH = 240;
const double kLsb = 1.5 / 255.0;  // default ADC: 1.5 V over 8 bits

cv::Mat_<double> half_lit_scene()
{
    cv::Mat_<double> I(kH, kW);
    const double probes[3] = {3e-14, 3e-13, 3e-12};
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
            I(y, x) = x < kW / 2 ? 1e-12 : 1e-14;
            // 4x4 patches every 20 pixels, the level cycling with the patch index.
            if (x % 20 < 4 && y % 20 < 4) I(y, x) = probes[(x / 20 + y / 20) % 3];
        }
    return I;
}

app::FullConfig scene_config(double t_adj_s, double pulse_width_s)
{
    auto cfg = test_config(kW, kH);
    cfg.core.sequencer.t_adj_s = t_adj_s;
    cfg.core.switches.pulse_width_s = pulse_width_s;
    cfg.core.switches.model = switches::Kind::rc;
    cfg.core.output.vcd_samples_per_frame = 0;
    return cfg;
}

double quasi_static_amplitude(const app::FullConfig& cfg, const cv::Mat_<double>& I)
{
    rc::RcRedistributor r(kW, kH, cfg.rc.r_on_ohm, cfg.core.pixel.c_a_f);
    return r.quasi_static_amplitude_v(I / (cfg.core.pixel.m * cfg.core.pixel.c_a_f), 1.0);
}

// Vpx of one frame through the photodiode array alone (no SystemC run): the
// sequencer's edges called directly, so several pulse widths fit one process.
cv::Mat_<double> array_frame(const std::string& name, const app::FullConfig& cfg, const cv::Mat_<double>& I)
{
    sc::photodiode_array a(name.c_str(), kW, kH);
    const auto& p = cfg.core.pixel;
    a.params = config::derive(cfg.core);
    const switches::RcSwitches<rc::RcRedistributor> sw(
        std::make_unique<rc::RcRedistributor>(kW, kH, cfg.rc.r_on_ohm, p.c_a_f), p.va_floor_v);
    const double t_max = cfg.core.sequencer.t_max_s, t_adj = cfg.core.sequencer.t_adj_s;
    const double pw = cfg.core.switches.pulse_width_s;
    a.begin_frame({I, {{0.0, 1.0}}}, t_max, true);
    for (int k = 1; k * t_adj < t_max; ++k) {
        a.connect_rc(k * t_adj, sw);
        a.disconnect_rc(std::min(k * t_adj + pw, t_max));
    }
    return a.finish(t_max).clone();
}

}  // namespace

TEST_CASE("non-globality falls as the pulse width grows and vanishes for a complete redistribution",
          "[rc][system][metric]")
{
    const auto I = half_lit_scene();
    const double t_adj = 5.6e-3;
    const auto ideal = closed_form_for(scene_config(t_adj, 1e-6), I, t_adj).vpx_v;
    const auto m_ideal = rc::testing::tone_curve_nonglobality(ideal, I);
    CHECK(m_ideal.rms == 0.0);  // ideal switches: a global tone curve, exactly
    // Floor: the quasi-static pattern the photocurrents hold up across the
    // finite switches (amplitude P) stays however long the pulse.
    const double P = quasi_static_amplitude(scene_config(t_adj, 1e-6), I);
    std::cout << "quasi-static amplitude P = " << P * 1e3 << " mV\n";
    double prev = 1e9;
    int i = 0;
    for (double pw : {0.5e-6, 1e-6, 2e-6, 5e-6, 10.6e-6, 30e-6, 100e-6}) {
        const auto cfg = scene_config(t_adj, pw);
        const auto vpx = array_frame("a" + std::to_string(i++), cfg, I);
        const auto m = rc::testing::tone_curve_nonglobality(vpx, I);
        std::cout << "pulse " << pw * 1e6 << " us: rms " << m.rms * 1e3 << " mV (" << m.rms / kLsb
                  << " LSB), max spread " << m.max_spread * 1e3 << " mV\n";
        CHECK((m.rms < prev || m.rms < P));
        prev = m.rms;
        if (pw <= 1e-6) CHECK(m.rms > 5 * kLsb);
        if (pw >= 30e-6) CHECK(m.max_spread < 0.5 * kLsb);
    }
}

TEST_CASE("RC with a short pulse through the SystemC model: the tone curve is no longer global", "[rc][system][metric]")
{
    const auto I = half_lit_scene();
    const auto cfg = scene_config(5.6e-3, 1e-6);
    const auto direct = array_frame("direct", cfg, I);  // before elaboration ends
    const auto run = run_system(cfg, I, 1);
    REQUIRE(!run.frames.empty());
    const auto m = rc::testing::tone_curve_nonglobality(run.frames[0].vpx_v, I);
    std::cout << "SystemC, 1 us pulse: rms " << m.rms * 1e3 << " mV (" << m.rms / kLsb << " LSB), max spread "
              << m.max_spread / kLsb << " LSB\n";
    CHECK(m.rms > 5 * kLsb);
    // The array driven directly gives the same frame (same arithmetic).
    CHECK(cv::norm(run.frames[0].vpx_v, direct, cv::NORM_INF) <= 1e-9);
}

TEST_CASE("RC with a long pulse through the SystemC model equals the ideal model within the documented bound",
          "[rc][system][bound]")
{
    const auto I = half_lit_scene();
    const double t_adj = 5.6e-3, pw = 200e-6;
    const auto cfg = scene_config(t_adj, pw);
    const auto run = run_system(cfg, I, 1);
    REQUIRE(!run.frames.empty());
    const auto cf = closed_form_for(cfg, I, t_adj);
    const auto& p = cfg.core.pixel;
    const double P = quasi_static_amplitude(cfg, I);
    rc::RcRedistributor r(kW, kH, cfg.rc.r_on_ohm, p.c_a_f);
    // Transient length: at most τ_slow·ln(‖u‖₂/1e-12 V) with ‖u‖₂ ≤ √N·Vrst + √N·P.
    const double t_tr = std::min(pw, r.tau_slow_s() * std::log(std::sqrt(double(kW * kH)) * (p.v_reset_v + P) / 1e-12));
    const int n_p = int(std::ceil(cfg.core.sequencer.t_max_s / t_adj)) - 1;
    // Slowest common slew: the mean slew (no clipping of the mean in this scene's pulses).
    const double k = 1.0 / (p.m * p.c_a_f);
    const double a_mean = cv::mean(I)[0] * k;
    double worst_ratio = 0, worst_dv = 0;
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
            const double b = I(y, x) / p.c_px_f, a = I(y, x) * k;
            // Section 4 of docs/models/switch_network_rc.md:
            // |Δq| ≤ n_p·t_tr + (2·n_p + 1)·(n_p + 1)·P / min(ā, a_i).
            const double bound = b * (n_p * t_tr + (2 * n_p + 1) * (n_p + 1) * P / std::min(a_mean, a)) + 1e-9;
            const double dv = std::abs(run.frames[0].vpx_v(y, x) - cf.vpx_v(y, x));
            worst_dv = std::max(worst_dv, dv);
            worst_ratio = std::max(worst_ratio, dv / bound);
        }
    std::cout << "long pulse: P = " << P * 1e3 << " mV, t_tr <= " << t_tr * 1e6
              << " us, max |dVpx| = " << worst_dv * 1e3 << " mV, worst fraction of the bound " << worst_ratio << "\n";
    CHECK(worst_ratio <= 1.0);
    CHECK(worst_dv < kLsb);  // in practice well inside one LSB
    const auto m = rc::testing::tone_curve_nonglobality(run.frames[0].vpx_v, I);
    CHECK(m.max_spread < 0.5 * kLsb);
}

TEST_CASE("RC with T_adj = 0 is global adaptation: the ideal result within P/ā, not T_max for everyone",
          "[rc][system][limits]")
{
    const auto I = half_lit_scene();
    const auto cfg = scene_config(0.0, 1e-6);
    const auto run = run_system(cfg, I, 1);
    REQUIRE(!run.frames.empty());
    const auto cf = closed_form_for(cfg, I, 0.0);
    const auto& p = cfg.core.pixel;
    const double k = 1.0 / (p.m * p.c_a_f);
    const double a_mean = cv::mean(I)[0] * k;
    const double t_cross = (p.v_reset_v - p.v_mid_v) / a_mean;
    REQUIRE(t_cross < cfg.core.sequencer.t_max_s);
    const double P = quasi_static_amplitude(cfg, I);
    double worst_q = 0;
    for (double q : run.frames[0].q_s) worst_q = std::max(worst_q, std::abs(q - t_cross));
    std::cout << "T_adj = 0: P = " << P * 1e3 << " mV, P/a_mean = " << P / a_mean * 1e6
              << " us, max |q - t_cross| = " << worst_q * 1e6 << " us\n";
    // Every node is the mean ramp plus its static offset p_i: it crosses at t_cross + p_i/ā.
    CHECK(worst_q <= P / a_mean * (1 + 1e-6) + 1e-12);
    CHECK(worst_q < 0.01 * t_cross);
    // |ΔVpx_i| ≤ b_i·P/ā against the ideal closed form.
    double worst_ratio = 0;
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
            const double bound = I(y, x) / p.c_px_f * P / a_mean * (1 + 1e-6) + 1e-9;
            worst_ratio = std::max(worst_ratio, std::abs(run.frames[0].vpx_v(y, x) - cf.vpx_v(y, x)) / bound);
        }
    CHECK(worst_ratio <= 1.0);
}
