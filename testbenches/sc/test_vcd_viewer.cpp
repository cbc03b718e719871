// The waveform a viewer draws from the VCD equals the model's exact waveform.
//
// The VCD is read the way GTKWave reads it (a record counts only when its
// printed text changes; straight lines between records) and compared, on a
// dense time grid, with an independent closed-form waveform of each probe:
// ideal switches, ideal buffers, uniform C_a, so that
//   between pulses   Va_i(t) = max(Va_i(t_f) - a_i (t - t_f), VL_a)
//   during a pulse   every Va = max(V̄_k - ā (t - t_k), VL_a), V̄_k = mean of Va_i(t_k)
//   Vpx_i(t)         = max(Vrst - b_i · (time with Va_i > Vth), VL_px), integration ends at T_max
// RST holds both nodes at Vrst; before the first RST the nodes are unpowered (0 V).
#include "system_harness.hpp"
#include "vcd_reader.hpp"

#include <catch2/catch.hpp>

#include <cmath>

using namespace sehdr;
using namespace sehdr::testing;

namespace {

struct Oracle {
    std::vector<double> a, b;  // slews (V/s) of every pixel, raster order
    double v_rst, v_th, va_floor, vpx_floor, t_adj, pw, t_max;

    // Va and Vpx of pixel i at time t (s) after integration start, t in [0, t_max].
    void at(std::size_t i, double t, double& va_out, double& vpx_out) const
    {
        const std::size_t n = a.size();
        double a_mean = 0;
        for (double s : a) a_mean += s / double(n);
        std::vector<double> va(n, v_rst);
        double on_time = 0;  // of pixel i
        double t0 = 0;
        const auto on_for = [&](double v0, double slew, double dt) {
            if (!(v0 > v_th)) return 0.0;
            return slew > 0 ? std::min(dt, (v0 - v_th) / slew) : dt;
        };
        for (int k = 1;; ++k) {
            const double tk = std::min(k * t_adj, t_max);
            // Separate from t0 to tk (or to t).
            const double te = std::min(tk, t);
            on_time += on_for(va[i], a[i], te - t0);
            for (std::size_t j = 0; j < n; ++j) va[j] = std::max(va[j] - a[j] * (te - t0), va_floor);
            if (t <= tk || tk >= t_max) break;
            // Pulse from tk: one node at the mean.
            double vbar = 0;
            for (double v : va) vbar += v / double(n);
            const double tf = std::min(tk + pw, t_max);
            const double tp = std::min(tf, t);
            on_time += on_for(vbar, a_mean, tp - tk);
            const double vc = std::max(vbar - a_mean * (tp - tk), va_floor);
            std::fill(va.begin(), va.end(), vc);
            t0 = tp;
            if (t <= tf || tf >= t_max) break;
        }
        va_out = va[i];
        vpx_out = std::max(v_rst - b[i] * on_time, vpx_floor);
    }
};

}  // namespace

TEST_CASE("VCD read as GTKWave draws it equals the exact probe waveforms (flat stretches, pulses, resets)",
          "[system][vcd][viewer]")
{
    const int w = 12, h = 8;
    auto cfg = test_config(w, h);
    cfg.core.sequencer.t_adj_s = 7e-3;
    cfg.core.switches.pulse_width_s = 50e-6;
    cfg.core.output.vcd_samples_per_frame = 37;
    const auto I = random_plane(w, h, 1e-13, 2.5, 11);
    // The darkest, the brightest and two others.
    int i_min = 0, i_max = 0;
    for (int i = 0; i < w * h; ++i) {
        if (I(i) < I(i_min)) i_min = i;
        if (I(i) > I(i_max)) i_max = i;
    }
    const std::vector<int> picks{i_min, i_max, 17, 50};
    std::vector<std::array<int, 2>> probes;
    probes.reserve(picks.size());
    for (int i : picks) probes.push_back({i % w, i / w});
    const int frames = 2;
    const auto run = run_system(cfg, I, frames, "sehdr_test_viewer", probes);
    const auto vcd = read_vcd(run.vcd.string());

    Oracle o;
    for (int i = 0; i < w * h; ++i) {
        o.a.push_back(I(i) / (cfg.core.pixel.m * cfg.core.pixel.c_a_f));
        o.b.push_back(I(i) / cfg.core.pixel.c_px_f);
    }
    o.v_rst = cfg.core.pixel.v_reset_v;
    o.v_th = cfg.core.pixel.v_mid_v;
    o.va_floor = cfg.core.pixel.va_floor_v;
    o.vpx_floor = cfg.core.pixel.vpx_floor_v;
    o.t_adj = cfg.core.sequencer.t_adj_s;
    o.pw = cfg.core.switches.pulse_width_s;
    o.t_max = cfg.core.sequencer.t_max_s;

    std::vector<std::uint64_t> rst_rise, rst_fall;
    for (const auto& c : vcd.at("RST"))
        if (c.t > 0 || c.value == "1") (c.value == "1" ? rst_rise : rst_fall).push_back(c.t);
    REQUIRE(rst_fall.size() >= std::size_t(frames));
    std::vector<std::uint64_t> jumps(rst_rise.begin(), rst_rise.end());  // discontinuities of the waveform
    for (const auto& c : vcd.at("GL_EN"))
        if (c.value == "1" && c.t > 0) jumps.push_back(c.t);
    const std::uint64_t t_max_ps = std::uint64_t(std::llround(o.t_max * 1e12));

    // The exact value of probe p at time tq (ps).
    const auto exact = [&](std::size_t p, double tq, double& va, double& vpx) {
        va = vpx = 0.0;  // before the first RST
        for (std::size_t f = 0; f < rst_rise.size(); ++f) {
            if (tq < double(rst_rise[f])) break;
            if (f < rst_fall.size() && tq >= double(rst_fall[f])) {
                const double t = std::min((tq - double(rst_fall[f])) * 1e-12, o.t_max);
                o.at(std::size_t(picks[p]), t, va, vpx);
            } else {
                va = vpx = o.v_rst;
            }
        }
    };

    // Breakpoints land on the first 1 ps tick after them: the drawn line may
    // be off by one tick's worth of the fastest slew.
    double slew_max = 0;
    for (std::size_t i = 0; i < o.a.size(); ++i) slew_max = std::max({slew_max, o.a[i], o.b[i]});
    const double tol_v = slew_max * 1.5e-12 + 1e-12;
    double worst = 0;
    std::uint64_t t_end = rst_fall[frames - 1] + t_max_ps + 5'000'000'000ull;
    std::vector<double> grid;
    for (int k = 0; k <= 40000; ++k) grid.push_back(double(t_end) * k / 40000.0);
    for (auto tj : jumps)
        for (double d : {-1e6, -3.0, -1.0, 2.0, 3.0, 1e3, 1e6}) grid.push_back(double(tj) + d);
    for (std::size_t p = 0; p < picks.size(); ++p) {
        const auto va_tr = viewer_trace(vcd.at("chip.probe.p" + std::to_string(p) + ".va"));
        const auto vpx_tr = viewer_trace(vcd.at("chip.probe.p" + std::to_string(p) + ".vpx"));
        for (double tq : grid) {
            if (tq < 0 || tq > double(t_end)) continue;
            // The jump itself: drawn over the one tick after it.
            bool near_jump = false;
            for (auto tj : jumps) near_jump |= tq >= double(tj) && tq <= double(tj) + 1.0;
            if (near_jump) continue;
            double va, vpx;
            exact(p, tq, va, vpx);
            INFO("probe " << p << " at " << tq << " ps");
            const double e = std::max(std::abs(va_tr.at(tq) - va), std::abs(vpx_tr.at(tq) - vpx));
            worst = std::max(worst, e);
            REQUIRE(std::abs(va_tr.at(tq) - va) < tol_v);
            REQUIRE(std::abs(vpx_tr.at(tq) - vpx) < tol_v);
        }
    }
    CHECK(tol_v < 1e-8);  // vs millivolt phantom ramps
    WARN("largest difference viewer vs exact: " << worst << " V (bound " << tol_v << " V)");
}

TEST_CASE("VCD: inside a finite-RC pulse each probe's Va is sampled from the exact transient and relaxes to the mean",
          "[system][vcd][rc]")
{
    // Left half lit 100x the right: at the pulse the two halves' Va differ and
    // diffuse towards each other through the R_on grid (RC = 1 us, slowest
    // mode ~ 15 us for 12 columns) during a 40 us pulse.
    const int w = 12, h = 6;
    auto cfg = test_config(w, h);
    cfg.core.switches.model = switches::Kind::rc;
    cfg.rc.r_on_ohm = 1e-6 / cfg.core.pixel.c_a_f;
    cfg.core.switches.pulse_width_s = 40e-6;
    cfg.core.sequencer.t_adj_s = 3e-3;
    cfg.core.output.vcd_rc_samples = 10;
    cv::Mat_<double> I(h, w, 2e-14);
    I(cv::Rect(0, 0, w / 2, h)) = 2e-12;
    const auto run = run_system(cfg, I, 1, "sehdr_test_rc_samples", {{1, 3}, {w - 2, 3}});
    const auto vcd = read_vcd(run.vcd.string());
    std::uint64_t rise = 0, fall = 0;
    for (const auto& c : vcd.at("GL_EN")) {
        if (c.t > 0 && c.value == "1" && rise == 0) rise = c.t;
        if (rise && c.value == "0" && c.t > rise) {
            fall = c.t;
            break;
        }
    }
    REQUIRE(rise > 0);
    REQUIRE(fall == rise + 40'000'000);
    const auto lit = viewer_trace(vcd.at("chip.probe.p0.va")), dark = viewer_trace(vcd.at("chip.probe.p1.va"));
    // Records strictly inside the pulse: the display samples.
    int inside = 0;
    for (auto t : lit.t) inside += t > rise + 1 && t < fall;
    CHECK(inside >= 10);
    // The two nodes approach each other: their difference shrinks sample by sample.
    double prev = std::abs(lit.at(double(rise) + 1) - dark.at(double(rise) + 1));
    CHECK(prev > 0.05);
    int steps = 0;
    for (std::size_t i = 0; i < lit.t.size(); ++i) {
        const double t = double(lit.t[i]);
        if (!(t > double(rise) + 1 && t < double(fall))) continue;
        const double d = std::abs(lit.at(t) - dark.at(t));
        CHECK(d < prev);
        prev = d;
        ++steps;
    }
    CHECK(steps >= 10);
    CHECK(prev < 0.2 * std::abs(lit.at(double(rise) + 1) - dark.at(double(rise) + 1)));
}
