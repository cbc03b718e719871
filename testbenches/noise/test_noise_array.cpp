// The photodiode array driven edge by edge (no sc_start: its methods are
// plain calls) with and without the noise model's effects.
#include "app/full_config.hpp"
#include "config/param_registry.hpp"
#include "kernels/closed_form.hpp"
#include "noise/noise_model.hpp"
#include "sc/photodiode_array.hpp"

#include "noise_test_support.hpp"
#include "test_planes.hpp"

#include <catch2/catch.hpp>

#include <cstring>
#include <random>

using namespace sehdr;
using sehdr::testing::random_plane;

namespace {

// One frame with ideal switches: RST, pulses at k*T_adj of width pw, readout at T_max.
cv::Mat_<double> drive(sc::photodiode_array& a, const app::FullConfig& c, const cv::Mat_<double>& I,
                       const kernels::FrameEffects& fx, double t_adj, bool linear = false)
{
    a.params = config::derive(c.core);
    a.force_on = linear;
    const double t_max = c.core.sequencer.t_max_s, pw = c.core.switches.pulse_width_s;
    a.begin_frame({I, {{0.0, 1.0}}}, t_max, false, fx);
    if (t_adj > 0)
        for (double t = t_adj; t < t_max; t += t_adj) {
            a.connect(t);
            a.disconnect(std::min(t + pw, t_max));
        }
    return a.finish(t_max).clone();
}

bool same(const cv::Mat_<double>& a, const cv::Mat_<double>& b)
{
    return a.size() == b.size() && std::memcmp(a.data, b.data, a.total() * sizeof(double)) == 0;
}

}  // namespace

TEST_CASE("all noise off reproduces the closed form bit for bit", "[noise][off][oracle]")
{
    const int W = 41, H = 29;
    const auto I = random_plane(W, H, 1e-14, 4.0, 5);
    auto off = testing::noise_test_config(W, H, false, false);
    auto zero = testing::noise_test_config(W, H, true, true);
    auto& n = zero.noise.noise;
    n.photon_shot = n.va_shot = n.reset_ktc = n.pulse_ktc = false;
    n.read_sigma_v = n.dark.large_a = n.dark.small_a = 0;
    auto& m = zero.noise.mismatch;
    m.prnu = m.ratio_sigma = m.threshold_sigma_v = m.dsnu = m.hot_fraction = 0;
    const double t_adj = 1.3e-3;
    sc::photodiode_array ideal("ideal_array", W, H), masters_off("off_array", W, H), all_zero("zero_array", W, H);
    const auto v_ideal = drive(ideal, off, I, {}, t_adj);
    const auto v_off = drive(masters_off, off, I, noise::NoiseModel(off.core, off.noise).frame(0), t_adj);
    const auto v_zero = drive(all_zero, zero, I, noise::NoiseModel(zero.core, zero.noise).frame(0), t_adj);
    CHECK(same(v_ideal, v_off));
    CHECK(same(v_ideal, v_zero));
    // ... and that is the closed form of docs/design.md §2.
    kernels::ClosedFormInput in;
    in.i_px_a = I;
    in.e = ideal.params.electrical;
    in.t_adj_s = t_adj;
    in.t_max_s = off.core.sequencer.t_max_s;
    in.pulse_width_s = off.core.switches.pulse_width_s;
    const auto cf = kernels::closed_form_frame(in);
    CHECK(cv::norm(v_ideal, cf.vpx_v, cv::NORM_INF) <= 1e-9);
}

TEST_CASE("noise on: linear-mode Vpx variance in electrons is shot + kTC + read noise", "[noise][shot][array]")
{
    const int W = 200, H = 150;
    auto c = testing::noise_test_config(W, H, true, false);
    c.noise.noise.dark.large_a = c.noise.noise.dark.small_a = 0;
    const double q = noise::kElementaryCharge_C, cpx = c.core.pixel.c_px_f;
    const double electrons = 40000, t_max = c.core.sequencer.t_max_s;
    const cv::Mat_<double> I(H, W, electrons * q / t_max);
    const noise::NoiseModel nm(c.core, c.noise);
    sc::photodiode_array a("lin_array", W, H);
    const auto vpx = drive(a, c, I, nm.frame(2), 0.0, true);
    cv::Mat_<double> ne = (c.core.pixel.v_reset_v - vpx) * (cpx / q);
    cv::Scalar mu, sd;
    cv::meanStdDev(ne, mu, sd);
    const double kt_e2 = noise::kBoltzmann_J_per_K * 300 / cpx * (cpx / q) * (cpx / q);
    const double read_e2 = std::pow(c.noise.noise.read_sigma_v * cpx / q, 2);
    const double expected = electrons + kt_e2 + read_e2;
    CHECK(mu[0] == Approx(electrons).epsilon(0.002));
    CHECK(std::fabs(sd[0] * sd[0] - expected) <= 5 * expected * std::sqrt(2.0 / (W * H)));
}

TEST_CASE("mismatch on: PRNU and dark current reach Vpx as configured", "[noise][fpn][array]")
{
    const int W = 160, H = 120;
    auto c = testing::noise_test_config(W, H, true, true);
    auto& n = c.noise.noise;
    n.photon_shot = n.va_shot = n.reset_ktc = n.pulse_ktc = false;
    n.read_sigma_v = 0;
    c.noise.mismatch.hot_fraction = 0;
    const double q = noise::kElementaryCharge_C, cpx = c.core.pixel.c_px_f, t_max = c.core.sequencer.t_max_s;
    const double electrons = 50000;
    const cv::Mat_<double> I(H, W, electrons * q / t_max);
    const noise::NoiseModel nm(c.core, c.noise);
    sc::photodiode_array a("fpn_array", W, H);
    const auto vpx = drive(a, c, I, nm.frame(0), 0.0, true);
    cv::Mat_<double> ne = (c.core.pixel.v_reset_v - vpx) * (cpx / q);
    // Exactly: I * prnu * T + dark * T.
    cv::Mat_<double> expect = (nm.prnu_gain() * (electrons) + nm.dark_px_a() * (t_max / q));
    CHECK(cv::norm(ne, expect, cv::NORM_INF) <= 1e-6 * electrons);
}
