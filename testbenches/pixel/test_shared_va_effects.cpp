// The shared-Va pixel (pixel.va_share = k) with noise, mismatch and finite-RC
// switches, on the photodiode array driven edge by edge (no sc_start: its
// methods are plain calls).  The expected values are written out here from
// the physics of a block (docs/models/pixel_architectures.md), not taken
// from models/pixel: one small photodiode, Va node and buffer per k x k
// block, block current = mean large-photodiode current / m, node C_a.
// Effects of a node (C_a, area ratio, threshold offset, its small
// photodiode's dark current and shot noise) are drawn once per node; effects
// of a large photodiode (PRNU, its dark current, photon shot noise) per pixel.
#include "app/full_config.hpp"
#include "config/param_registry.hpp"
#include "kernels/derived_params.hpp"
#include "noise/noise_model.hpp"
#include "pixel/shared_va_pixel.hpp"
#include "rc/mismatch_redistributor.hpp"
#include "sc/photodiode_array.hpp"
#include "switches/switch_factory.hpp"

#include "test_planes.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <memory>
#include <vector>

using namespace sehdr;
using sehdr::testing::random_plane;

namespace {

app::FullConfig effects_config(int w, int h, int k, bool noise_on, bool mismatch_on)
{
    config::Registry reg;
    app::FullConfig c;
    app::register_all(reg, c);
    c.core.array.width = w;
    c.core.array.height = h;
    c.core.pixel.va_share = k;
    c.core.effects.noise_enabled = noise_on;
    c.core.effects.mismatch_enabled = mismatch_on;
    auto& n = c.noise.noise;
    n.photon_shot = n.va_shot = n.reset_ktc = n.pulse_ktc = false;
    n.read_sigma_v = n.dark.large_a = n.dark.small_a = 0;
    auto& m = c.noise.mismatch;
    m.prnu = m.ratio_sigma = m.threshold_sigma_v = m.dsnu = m.hot_fraction = 0;
    return c;
}

// Block (bx, by) of a w x h pixel grid: the pixels it holds (partial at the edges).
struct Block {
    int x0, y0, x1, y1;  // [x0, x1) x [y0, y1)
    int count() const { return (x1 - x0) * (y1 - y0); }
};
Block block_of(int w, int h, int k, int bx, int by)
{
    return {bx * k, by * k, std::min(w, (bx + 1) * k), std::min(h, (by + 1) * k)};
}
double block_mean(const cv::Mat_<double>& p, const Block& b)
{
    double s = 0;
    for (int y = b.y0; y < b.y1; ++y)
        for (int x = b.x0; x < b.x1; ++x) s += p(y, x);
    return s / b.count();
}

// One frame with no pulse (T_adj >= T_max: every node on its own), ideal switches.
void run_local_frame(sc::photodiode_array& a, const app::FullConfig& c, const cv::Mat_<double>& I,
                     const kernels::FrameEffects& fx)
{
    a.params = config::derive(c.core);
    a.begin_frame({I, {{0.0, 1.0}}}, c.core.sequencer.t_max_s, false, fx);
    a.finish(c.core.sequencer.t_max_s);
}

struct Moments {
    double mean = 0, var = 0;
    int n = 0;
};
Moments moments(const std::vector<double>& v)
{
    Moments m;
    m.n = int(v.size());
    for (double x : v) m.mean += x;
    m.mean /= m.n;
    for (double x : v) m.var += (x - m.mean) * (x - m.mean);
    m.var /= (m.n - 1);
    return m;
}
std::vector<double> values(const cv::Mat_<double>& p) { return {p.begin(), p.end()}; }

// A normal sample of n values with sigma s: |mean| within 5 s/sqrt(n), the
// variance within 5 standard errors (s^2 sqrt(2/(n-1))).
void check_normal_moments(const Moments& m, double mean, double sigma)
{
    INFO("n = " << m.n << ", mean " << m.mean << " (expected " << mean << "), sd " << std::sqrt(m.var) << " (expected "
                << sigma << ")");
    CHECK(std::fabs(m.mean - mean) <= 5 * sigma / std::sqrt(double(m.n)));
    CHECK(std::fabs(m.var - sigma * sigma) <= 5 * sigma * sigma * std::sqrt(2.0 / (m.n - 1)));
}

}  // namespace

TEST_CASE("shared Va k = 3 with mismatch: C_a, ratio and threshold drawn per node, PRNU per pixel, each block "
          "integrates to its own closed form",
          "[pixel][shared_va][mismatch]")
{
    // 121 x 83 pixels, k = 3: a 41 x 28 node grid whose last column holds 1
    // pixel and last row 2 (partial blocks).
    const int W = 121, H = 83, k = 3, NW = 41, NH = 28;
    auto c = effects_config(W, H, k, false, true);
    auto& mm = c.noise.mismatch;
    mm.prnu = 0.02;
    mm.ratio_sigma = 0.03;
    mm.threshold_sigma_v = 4e-3;
    const double c_a_sigma = 0.05;
    const auto c_a = rc::make_c_a_plane(NW, NH, c.core.pixel.c_a_f, c_a_sigma, c.rc.mismatch.seed);
    const noise::NoiseModel nm(c.core, c.noise, c_a, NW, NH);
    const auto fx = nm.frame(0);

    // Where each effect is drawn: node grid or pixel grid.
    REQUIRE(nm.small_ratio_gain().size() == cv::Size(NW, NH));
    REQUIRE(nm.vth_offset_v().size() == cv::Size(NW, NH));
    REQUIRE(nm.c_a_f().size() == cv::Size(NW, NH));
    REQUIRE(nm.prnu_gain().size() == cv::Size(W, H));
    // Their moments: normal with the configured sigmas (C_a relative to its nominal value).
    check_normal_moments(moments(values(nm.small_ratio_gain())), 1.0, mm.ratio_sigma);
    check_normal_moments(moments(values(nm.vth_offset_v())), 0.0, mm.threshold_sigma_v);
    check_normal_moments(moments(values(cv::Mat_<double>(nm.c_a_f() / c.core.pixel.c_a_f))), 1.0, c_a_sigma);
    check_normal_moments(moments(values(nm.prnu_gain())), 1.0, mm.prnu);

    const auto I = random_plane(W, H, 5e-15, 2.5, 21);
    auto arch = std::make_shared<pixel::SharedVaPixel>(W, H, k);
    sc::photodiode_array a("mismatch_array", W, H);
    a.set_architecture(arch);
    run_local_frame(a, c, I, fx);
    const auto& pp = a.pixel_planes();
    const auto& px = c.core.pixel;
    const double t_max = c.core.sequencer.t_max_s;
    const double vth0 = config::derive(c.core).vth_uniform_v;
    int stopped = 0;
    double worst_q = 0, worst_v = 0;
    for (int by = 0; by < NH; ++by)
        for (int bx = 0; bx < NW; ++bx) {
            const auto b = block_of(W, H, k, bx, by);
            // The node's small photodiode sees the block mean of the PRNU-scaled light,
            // times its ratio mismatch, over m; it discharges the node's own C_a.
            const double i_node = block_mean(cv::Mat_<double>(I.mul(nm.prnu_gain())), b);
            const double slew = i_node * nm.small_ratio_gain()(by, bx) / (px.m * c_a(by, bx));
            const double dv = px.v_reset_v - (vth0 + nm.vth_offset_v()(by, bx));
            const double q = std::min(t_max, dv / slew);
            stopped += q < t_max;
            for (int y = b.y0; y < b.y1; ++y)
                for (int x = b.x0; x < b.x1; ++x) {
                    worst_q = std::max(worst_q, std::fabs(pp.q_s(y, x) - q) / q);
                    const double vpx = px.v_reset_v - I(y, x) * nm.prnu_gain()(y, x) * q / px.c_px_f;
                    worst_v = std::max(worst_v, std::fabs(a.vpx()(y, x) - std::max(vpx, px.vpx_floor_v)));
                }
        }
    INFO("blocks stopped before T_max: " << stopped << " of " << NW * NH);
    CHECK(stopped > NW * NH / 10);
    CHECK(stopped < NW * NH);
    CHECK(worst_q <= 1e-12);
    CHECK(worst_v <= 1e-9);
}

TEST_CASE("shared Va k = 3 with noise: the small photodiode's shot noise and dark current per node, photon shot "
          "noise and dark current per pixel",
          "[pixel][shared_va][noise]")
{
    // 301 x 200 pixels, k = 3: 101 x 67 nodes (last column 1 pixel wide, last row 2 high).
    const int W = 301, H = 200, k = 3, NW = 101, NH = 67;
    auto c = effects_config(W, H, k, true, false);
    auto& n = c.noise.noise;
    n.va_shot = true;
    n.photon_shot = true;
    n.dark.large_a = 2e-16;
    n.dark.small_a = 5e-17;
    n.temperature_k = n.dark.reference_k;  // dark currents as given
    const noise::NoiseModel nm(c.core, c.noise, {}, NW, NH);
    const auto fx = nm.frame(3);
    const auto& px = c.core.pixel;
    const double qe = noise::kElementaryCharge_C;
    const double vth0 = config::derive(c.core).vth_uniform_v;

    // The small photodiode's dark current is a node plane, the large one's a pixel plane.
    REQUIRE(nm.dark_a_a().size() == cv::Size(NW, NH));
    REQUIRE(nm.dark_px_a().size() == cv::Size(W, H));
    CHECK(nm.dark_a_a()(NH - 1, NW - 1) == n.dark.small_a);
    CHECK(nm.dark_px_a()(H - 1, W - 1) == n.dark.large_a);
    // Va shot noise: the Poisson spread of the charge C_a (Vrst - Vth) the node's one small
    // photodiode removes, as a threshold jitter of sigma sqrt(q (Vrst - Vth) / C_a) per node
    // and frame, whatever k (the block shares one node and one photodiode).
    REQUIRE(fx.vth_offset_v.size() == cv::Size(NW, NH));
    const double sigma_va = std::sqrt(qe * (px.v_reset_v - vth0) / px.c_a_f);
    check_normal_moments(moments(values(fx.vth_offset_v)), 0.0, sigma_va);
    // A different frame draws a different jitter.
    CHECK(cv::norm(fx.vth_offset_v, nm.frame(4).vth_offset_v, cv::NORM_INF) > 0);

    // Uniform light: every node crosses its jittered threshold before T_max.
    const double t_max = c.core.sequencer.t_max_s;
    const double i_light = 0.5 * (px.v_reset_v - vth0) * px.m * px.c_a_f / t_max * 4.0;
    const cv::Mat_<double> I(H, W, i_light);
    sc::photodiode_array a("noise_array", W, H);
    a.set_architecture(std::make_shared<pixel::SharedVaPixel>(W, H, k));
    run_local_frame(a, c, I, fx);
    const auto& pp = a.pixel_planes();
    // Integration time per node: the small photodiode's light plus its own dark current
    // (not the large one's) discharges C_a to the jittered threshold.
    const double slew = (i_light + n.dark.small_a) / (px.m * px.c_a_f);
    double worst = 0;
    std::vector<double> z;  // photon shot noise of each pixel, in units of its Poisson sigma
    z.reserve(std::size_t(W) * H);
    const double delay = c.core.buffers.delay_s;
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            const double q = (px.v_reset_v - vth0 - fx.vth_offset_v(y / k, x / k)) / slew;
            worst = std::max(worst, std::fabs(pp.q_s(y, x) - q) / q);
            // Electrons collected by the large photodiode: its light and its dark current
            // over q (plus the buffer delay at gain 1), Poisson.
            const double mean_e = (i_light + n.dark.large_a) * (q + delay) / qe;
            const double e = (px.v_reset_v - a.vpx()(y, x)) * px.c_px_f / qe + (i_light + n.dark.large_a) * delay / qe;
            z.push_back((e - mean_e) / std::sqrt(mean_e));
        }
    CHECK(worst <= 1e-12);
    const auto mz = moments(z);
    INFO("photon shot noise: mean " << mz.mean << ", variance " << mz.var << " sigma^2 over " << mz.n << " pixels");
    check_normal_moments(mz, 0.0, 1.0);
}

namespace {

// The GL_EN network on the node grid integrated independently: classical RK4
// of  C_i dV_i/dt = -sum_j G_ij (V_i - V_j) - C_i a_i  (4-neighbour grid,
// no switch beyond the edges), with a step far below the fastest time constant.
cv::Mat_<double> rk4_network(const cv::Mat_<double>& v_start, const cv::Mat_<double>& c_f,
                             const rc::SwitchConductances& g, const cv::Mat_<double>& slew, double duration_s,
                             double dt_s)
{
    cv::Mat_<double> v = v_start.clone();  // a Mat_ copy shares data: the caller's plane stays as given
    const int w = v.cols, h = v.rows;
    auto deriv = [&](const cv::Mat_<double>& u) {
        cv::Mat_<double> d(h, w);
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                double i = -c_f(y, x) * slew(y, x);
                if (x > 0) i -= g.right_s(y, x - 1) * (u(y, x) - u(y, x - 1));
                if (x < w - 1) i -= g.right_s(y, x) * (u(y, x) - u(y, x + 1));
                if (y > 0) i -= g.down_s(y - 1, x) * (u(y, x) - u(y - 1, x));
                if (y < h - 1) i -= g.down_s(y, x) * (u(y, x) - u(y + 1, x));
                d(y, x) = i / c_f(y, x);
            }
        return d;
    };
    const int steps = int(std::ceil(duration_s / dt_s));
    const double s = duration_s / steps;
    for (int n = 0; n < steps; ++n) {
        const cv::Mat_<double> k1 = deriv(v);
        const cv::Mat_<double> k2 = deriv(cv::Mat_<double>(v + 0.5 * s * k1));
        const cv::Mat_<double> k3 = deriv(cv::Mat_<double>(v + 0.5 * s * k2));
        const cv::Mat_<double> k4 = deriv(cv::Mat_<double>(v + s * k3));
        v = v + (s / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    }
    return v;
}

// RC transient of the first pulse on a 13 x 11 pixel array with k = 3: a 5 x 4 node grid
// whose right column holds 1 pixel and bottom row 2.  Uniform switches (DCT solver) or
// C_a / R_on mismatch (CG solver), against rk4_network at times inside the transient.
void check_rc_block_grid(bool mismatch)
{
    const int W = 13, H = 11, k = 3, NW = 5, NH = 4;
    auto c = effects_config(W, H, k, false, mismatch);
    c.core.switches.model = switches::Kind::rc;
    const auto& px = c.core.pixel;
    const double vth0 = config::derive(c.core).vth_uniform_v;
    // Photocurrents that take each node 10 % .. 80 % of the way to its threshold by t0.
    const double t0 = 1e-4;
    const auto u = random_plane(W, H, 0.1, std::log10(8.0), 31);
    const cv::Mat_<double> I = u * ((px.v_reset_v - vth0) * px.m * px.c_a_f / t0);

    rc::SwitchConductances g;
    cv::Mat_<double> c_a;
    if (mismatch) {
        c_a = rc::make_c_a_plane(NW, NH, px.c_a_f, 0.05, c.rc.mismatch.seed);
        g = rc::make_conductances(NW, NH, c.rc.r_on_ohm, c.rc.mismatch.r_on_sigma_rel, c.rc.mismatch.seed);
    } else {
        g.right_s = cv::Mat_<double>(NH, NW - 1, 1.0 / c.rc.r_on_ohm);
        g.down_s = cv::Mat_<double>(NH - 1, NW, 1.0 / c.rc.r_on_ohm);
    }
    const cv::Mat_<double> c_nodes = mismatch ? c_a : cv::Mat_<double>(NH, NW, px.c_a_f);
    switches::NodeGrid grid{NW, NH, px.c_a_f, c_a, px.va_floor_v};
    const auto model = switches::make_switch_model(switches::Kind::rc, grid, c.rc, mismatch);
    kernels::FrameEffects fx;
    fx.c_a_f = c_a;  // the array's node slews see the same capacitances

    sc::photodiode_array a(mismatch ? "rc_mismatch_array" : "rc_array", W, H);
    a.set_architecture(std::make_shared<pixel::SharedVaPixel>(W, H, k));
    a.params = config::derive(c.core);
    a.begin_frame({I, {{0.0, 1.0}}}, c.core.sequencer.t_max_s, true, fx);
    a.connect_rc(t0, *model);

    // Node slews and Va at t0, written out from the blocks.
    cv::Mat_<double> slew(NH, NW), v0(NH, NW);
    for (int by = 0; by < NH; ++by)
        for (int bx = 0; bx < NW; ++bx) {
            slew(by, bx) = block_mean(I, block_of(W, H, k, bx, by)) / (px.m * c_nodes(by, bx));
            v0(by, bx) = px.v_reset_v - slew(by, bx) * t0;
        }
    REQUIRE(cv::norm(a.planes().va_v, v0, cv::NORM_INF) <= 1e-12);
    const double settle = a.rc_settle_end_s() - t0;
    INFO("settle time " << settle * 1e9 << " ns");
    double q0 = 0, csum = 0;
    for (int i = 0; i < NW * NH; ++i) {
        q0 += c_nodes(i) * v0(i);
        csum += c_nodes(i);
    }
    double mean_slew_c = 0;
    for (int i = 0; i < NW * NH; ++i) mean_slew_c += c_nodes(i) * slew(i) / csum;
    const double rc_s = c.rc.r_on_ohm * px.c_a_f;
    bool still_spread = false;
    for (double tau : {0.2, 1.0, 3.0, 10.0}) {
        const double d = tau * rc_s;
        REQUIRE(d < settle);
        const auto va = a.rc_transient_va(t0 + d);
        REQUIRE(va.size() == cv::Size(NW, NH));
        const auto ref = rk4_network(v0, c_nodes, g, slew, d, rc_s / 400.0);
        const double err = cv::norm(va, ref, cv::NORM_INF);
        double spread, vmax;
        cv::minMaxLoc(ref, &spread, &vmax);
        spread = vmax - spread;
        std::cout << (mismatch ? "rc mismatch" : "rc uniform") << " block grid at " << tau
                  << " RC: max |solver - RK4| = " << err * 1e9 << " nV, node spread " << spread * 1e3 << " mV\n";
        CHECK(err <= (mismatch ? 1e-8 : 1e-10));
        still_spread |= spread > 1e-3;
        // Charge: sum C V falls only by the photocurrents' charge.
        double q = 0;
        for (int i = 0; i < NW * NH; ++i) q += c_nodes(i) * va(i);
        CHECK(q == Approx(q0 - csum * mean_slew_c * d).epsilon(1e-12));
    }
    CHECK(still_spread);  // the comparison is inside the transient, not only its settled limit
}

}  // namespace

TEST_CASE("shared Va k = 3, finite-RC GL_EN network on a 5 x 4 block grid with partial blocks equals an RK4 "
          "integration inside the transient (uniform switches, DCT)",
          "[pixel][shared_va][rc]")
{
    check_rc_block_grid(false);
}

TEST_CASE("shared Va k = 3, finite-RC GL_EN network with C_a and R_on mismatch on the block grid equals an RK4 "
          "integration inside the transient (CG)",
          "[pixel][shared_va][rc][mismatch]")
{
    check_rc_block_grid(true);
}
