// The shared-Va pixel (pixel.va_share = k) through the whole SystemC system,
// against the block closed form (kernels/closed_form: written independently
// of models/pixel) and against the limits.  One simulation per TEST_CASE.
#include "rc/mismatch_redistributor.hpp"
#include "system_harness.hpp"
#include "vcd_reader.hpp"

#include <catch2/catch.hpp>

#include <iostream>

using namespace sehdr;
using namespace sehdr::testing;

namespace {

double max_abs_diff(const cv::Mat_<double>& a, const cv::Mat_<double>& b) { return cv::norm(a, b, cv::NORM_INF); }

app::FullConfig shared_config(int w, int h, int k, double t_adj_s)
{
    auto cfg = test_config(w, h);
    cfg.core.pixel.va_share = k;
    cfg.core.sequencer.t_adj_s = t_adj_s;
    return cfg;
}

// Block mean of the photocurrent, the node's drive (written out here again).
double block_mean(const cv::Mat_<double>& I, int k, int bx, int by)
{
    double s = 0;
    int n = 0;
    for (int y = by * k; y < std::min(I.rows, (by + 1) * k); ++y)
        for (int x = bx * k; x < std::min(I.cols, (bx + 1) * k); ++x, ++n) s += I(y, x);
    return s / n;
}

}  // namespace

TEST_CASE("shared Va k = 3 on an odd 37 x 23 array (partial blocks) equals the block closed form",
          "[pixel][shared_va][oracle]")
{
    const auto cfg = shared_config(37, 23, 3, 1.3e-3);
    const auto I = random_plane(37, 23, 1e-14, 4.0, 1);
    const auto run = run_system(cfg, I, 2);
    REQUIRE(run.frames.size() >= 2);
    const auto cf = closed_form_for(cfg, I, 1.3e-3);
    for (int f = 0; f < 2; ++f) {
        INFO("frame " << f);
        CHECK(max_abs_diff(run.frames[f].vpx_v, cf.vpx_v) <= 1e-9);
        CHECK(max_abs_diff(run.frames[f].q_s, cf.q_s) <= 1e-12);
    }
    // Every pixel of a block integrated exactly as long as its block.
    for (int y = 0; y < 23; ++y)
        for (int x = 0; x < 37; ++x) REQUIRE(run.frames[0].q_s(y, x) == run.frames[0].q_s(y / 3 * 3, x / 3 * 3));
    // And sharing changed the picture: the paper's pixel integrates differently.
    auto cfg1 = cfg;
    cfg1.core.pixel.va_share = 1;
    CHECK(max_abs_diff(closed_form_for(cfg1, I, 1.3e-3).q_s, cf.q_s) > 1e-6);
}

TEST_CASE("shared Va k = 4 with 50 us pulses on 30 x 19 equals the block closed form", "[pixel][shared_va][oracle]")
{
    auto cfg = shared_config(30, 19, 4, 2.1e-3);
    cfg.core.switches.pulse_width_s = 50e-6;
    const auto I = random_plane(30, 19, 1e-13, 3.0, 2);
    const auto run = run_system(cfg, I, 1);
    REQUIRE_FALSE(run.frames.empty());
    const auto cf = closed_form_for(cfg, I, 2.1e-3);
    CHECK(max_abs_diff(run.frames[0].vpx_v, cf.vpx_v) <= 1e-9);
    CHECK(max_abs_diff(run.frames[0].q_s, cf.q_s) <= 1e-12);
}

TEST_CASE("shared Va, T_adj = 0 is global adaptation: every pixel integrates until the node mean crosses Vmid",
          "[pixel][shared_va][limits]")
{
    const int W = 25, H = 14, k = 3;
    const auto cfg = shared_config(W, H, k, 0.0);
    const auto I = random_plane(W, H, 3e-13, 1.0, 7);
    const auto run = run_system(cfg, I, 1);
    REQUIRE_FALSE(run.frames.empty());
    // Mean slew of the node grid (equal C_a per node): the mean of the block means / (m C_a).
    const int nw = (W + k - 1) / k, nh = (H + k - 1) / k;
    double mean_i = 0;
    for (int by = 0; by < nh; ++by)
        for (int bx = 0; bx < nw; ++bx) mean_i += block_mean(I, k, bx, by);
    mean_i /= nw * nh;
    const auto& p = cfg.core.pixel;
    const double t_cross = (p.v_reset_v - p.v_mid_v) * p.m * p.c_a_f / mean_i;
    REQUIRE(t_cross < cfg.core.sequencer.t_max_s);
    for (double q : run.frames[0].q_s) REQUIRE(q == Approx(t_cross).epsilon(1e-12));
}

TEST_CASE("shared Va, T_adj >= T_max is local per block: each block stops when its own Va crosses Vmid",
          "[pixel][shared_va][limits]")
{
    const int W = 25, H = 14, k = 3;
    const auto cfg = shared_config(W, H, k, 0.2);      // > t_max = 0.1 s: no pulse
    const auto I = random_plane(W, H, 1e-15, 3.0, 8);  // some blocks stop before T_max, some do not
    const auto run = run_system(cfg, I, 1);
    REQUIRE_FALSE(run.frames.empty());
    const auto& p = cfg.core.pixel;
    int stopped = 0;
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            const double a = block_mean(I, k, x / k, y / k) / (p.m * p.c_a_f);
            const double t = std::min(cfg.core.sequencer.t_max_s, (p.v_reset_v - p.v_mid_v) / a);
            stopped += t < cfg.core.sequencer.t_max_s;
            REQUIRE(run.frames[0].q_s(y, x) == Approx(t).epsilon(1e-12));
        }
    CHECK(stopped > 0);
    CHECK(stopped < W * H);
}

TEST_CASE("shared Va with finite-RC switches on the block grid: a complete pulse gives the ideal block closed form",
          "[pixel][shared_va][rc]")
{
    // 23 x 15 pixels, k = 2: a 12 x 8 node grid (the DCT solver on the block
    // grid).  R_on C_a = 0.2 ns, slowest mode ~ 3 ns: a 2 us pulse settles
    // completely, so the RC solution must equal the instant mean up to the
    // quasi-static offsets, which are tiny here.
    auto cfg = shared_config(23, 15, 2, 1.7e-3);
    cfg.core.switches.model = switches::Kind::rc;
    cfg.core.switches.pulse_width_s = 2e-6;
    cfg.core.output.vcd_samples_per_frame = 0;
    const auto I = random_plane(23, 15, 1e-13, 2.0, 9);
    const auto run = run_system(cfg, I, 1);
    REQUIRE_FALSE(run.frames.empty());
    auto ideal = cfg;
    ideal.core.switches.model = switches::Kind::ideal;
    const auto cf = closed_form_for(ideal, I, 1.7e-3);
    const double lsb = 1.5 / 255.0;
    const double d = max_abs_diff(run.frames[0].vpx_v, cf.vpx_v);
    std::cout << "rc on the block grid vs ideal closed form: max |dVpx| = " << d * 1e6 << " uV\n";
    CHECK(d < 0.01 * lsb);
    for (int y = 0; y < 15; ++y)
        for (int x = 0; x < 23; ++x) REQUIRE(run.frames[0].q_s(y, x) == run.frames[0].q_s(y / 2 * 2, x / 2 * 2));
}

TEST_CASE("shared Va k = 3 with C_a mismatch through the system: one C_a per block node; probes in one partial "
          "block trace the same Va and buffer in the VCD",
          "[pixel][shared_va][mismatch][vcd]")
{
    // 31 x 20 pixels, k = 3: 11 x 7 nodes; node (10, 6) holds pixels x = 30, y = 18..19.
    const int W = 31, H = 20, k = 3, NW = 11, NH = 7;
    auto cfg = shared_config(W, H, k, 0.2);  // > t_max: each block on its own
    cfg.core.effects.mismatch_enabled = true;
    auto& mm = cfg.noise.mismatch;
    mm.prnu = mm.ratio_sigma = mm.threshold_sigma_v = mm.dsnu = mm.hot_fraction = 0;
    cfg.rc.mismatch.c_a_sigma_rel = 0.05;
    auto I = random_plane(W, H, 5e-15, 2.5, 12);
    I(18, 30) = I(19, 30) = 1e-12;  // the partial block crosses early
    const auto run = run_system(cfg, I, 1, "sehdr_test_shared_va_probes", {{30, 18}, {30, 19}, {4, 4}});
    REQUIRE_FALSE(run.frames.empty());
    // The system draws C_a on the node grid (the same plane the RC solver would see).
    const auto c_a = rc::make_c_a_plane(NW, NH, cfg.core.pixel.c_a_f, 0.05, cfg.rc.mismatch.seed);
    const auto& p = cfg.core.pixel;
    const double t_max = cfg.core.sequencer.t_max_s;
    int stopped = 0;
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            const double a = block_mean(I, k, x / k, y / k) / (p.m * c_a(y / k, x / k));
            const double t = std::min(t_max, (p.v_reset_v - p.v_mid_v) / a);
            stopped += t < t_max;
            REQUIRE(run.frames[0].q_s(y, x) == Approx(t).epsilon(1e-12));
        }
    CHECK(stopped > 0);
    CHECK(stopped < W * H);

    // Probes: each ends on the frame's Vpx plane; the two of the partial block share their node.
    REQUIRE(run.probes.size() == 3);
    for (const auto& pr : run.probes) CHECK(pr.final_vpx_v == Approx(run.frames[0].vpx_v(pr.y, pr.x)).margin(1e-12));
    const auto vcd = read_vcd(run.vcd.string());
    for (const char* s : {"chip.probe.p0.va", "chip.probe.p1.va", "chip.probe.p0.buf", "chip.probe.p1.buf",
                          "chip.probe.p0.vpx", "chip.probe.p1.vpx"})
        REQUIRE(vcd.count(s));
    auto same_trace = [&](const std::string& a, const std::string& b) {
        const auto &ta = vcd.at(a), &tb = vcd.at(b);
        if (ta.size() != tb.size()) return false;
        for (std::size_t i = 0; i < ta.size(); ++i)
            if (ta[i].t != tb[i].t || ta[i].value != tb[i].value) return false;
        return true;
    };
    CHECK(same_trace("chip.probe.p0.va", "chip.probe.p1.va"));
    CHECK(same_trace("chip.probe.p0.buf", "chip.probe.p1.buf"));
    CHECK_FALSE(same_trace("chip.probe.p0.va", "chip.probe.p2.va"));
    // The shared buffer falls at the node's crossing (to the 1 ps tick) when the block stops.
    const double a = block_mean(I, k, 10, 6) / (p.m * c_a(6, 10));
    const double t_cross = (p.v_reset_v - p.v_mid_v) / a;
    std::uint64_t t0 = 0, fall = 0;
    for (const auto& c : vcd.at("RST"))
        if (c.value == "0" && c.t > 0) {
            t0 = c.t;
            break;
        }
    for (const auto& c : vcd.at("chip.probe.p0.buf"))
        if (c.value == "0" && c.t > t0) {
            fall = c.t;
            break;
        }
    REQUIRE(t_cross < 0.5 * t_max);
    REQUIRE(fall > 0);
    CHECK(double(fall - t0) - t_cross * 1e12 >= 0.0);
    CHECK(double(fall - t0) - t_cross * 1e12 <= 1.0);
}
