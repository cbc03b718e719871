// Switch off-leakage (switches.r_off, switches/leaky_switches.hpp) through the
// full SystemC system, one simulation per TEST_CASE.  Scene: a dark field with
// a lattice of bright 2x2 spots, so that dark nodes next to the spots leak into
// them between pulses.  On the paper's pixel (k = 1) and the shared-Va node
// grid (pixel.va_share = 2: node current from the architecture, node
// capacitance pixel.c_a) the SystemC frame is checked against
//  - the kernels composed directly (ideal pulses + the leakage solver on the
//    node grid): the array's segment bookkeeping, to rounding;
//  - an independent fine-step integration of the whole frame (explicit
//    midpoint between pulses, buffers interpolated inside each tiny step),
//    within the solver's own reported Vpx bound.
// Probes, the VCD and the analog planes (dumps) follow the leaky planes.
#include "system_harness.hpp"

#include "config/sim_config.hpp"
#include "kernels/interval_update.hpp"
#include "pixel/architecture_factory.hpp"
#include "rc/off_leakage.hpp"
#include "vcd_reader.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdlib>
#include <iostream>

using namespace sehdr;
using namespace sehdr::testing;

namespace {

const double kLsb = 1.5 / 255.0;

cv::Mat_<double> spot_scene(int w, int h)
{
    cv::Mat_<double> I(h, w, 2e-14);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            if (x % 8 < 2 && y % 8 < 2) I(y, x) = 2e-11;  // bright spots: reach the Va rail between pulses
            if (x >= w / 2) I(y, x) *= 3;                 // right half brighter overall
        }
    return I;
}

app::FullConfig leak_config(int w, int h, double r_off, int k = 1)
{
    auto cfg = test_config(w, h);
    cfg.core.sequencer.t_adj_s = 5.6e-3;
    cfg.core.output.vcd_samples_per_frame = 0;
    cfg.core.pixel.va_share = k;
    cfg.rc.off.r_off_ohm = r_off;
    return cfg;
}

struct Direct {
    cv::Mat_<double> vpx, q_px, qerr_node;
    double va_bound_v = 0;      // at the end of the frame (V)
    double va_bound_max_v = 0;  // the largest at any stretch's end (V): the per-node bound can fall after a pulse
};

// What a composition records of a few nodes (paper pixel: node = pixel): buffer
// transitions (time from the start of integration, state after), Va after every
// fine step, and Va just before every pulse (the planes at each pass).
struct NodeTrace {
    std::vector<cv::Point> nodes;
    std::vector<std::vector<std::pair<double, bool>>> events;
    std::vector<std::vector<std::pair<double, double>>> va;
    std::vector<std::vector<double>> va_at_pass;
};

// One frame from the kernels alone, on the architecture's node grid: ideal
// pulses (every node to the mean, buffers re-decide, common ramp) and, between
// them, either the leakage solver (`fine_dt_s` = 0) or an independent
// fine-step midpoint integration of C dV/dt = G ΔV - C g a with the rail.
Direct frame_from_kernels(const app::FullConfig& cfg, const cv::Mat_<double>& I, double r_off, double fine_dt_s = 0,
                          NodeTrace* tr = nullptr, rc::BoundStart after_pulse = rc::BoundStart::weighted_mean)
{
    if (tr) {
        tr->events.assign(tr->nodes.size(), {});
        tr->va.assign(tr->nodes.size(), {});
        tr->va_at_pass.assign(tr->nodes.size(), {});
    }
    auto watched = [&](int y, int x) -> int {
        if (!tr) return -1;
        for (std::size_t k = 0; k < tr->nodes.size(); ++k)
            if (tr->nodes[k] == cv::Point(x, y)) return int(k);
        return -1;
    };
    const auto& p = cfg.core.pixel;
    const auto arch = pixel::make_architecture(p.va_share, I.cols, I.rows);
    const int W = arch->node_width(), H = arch->node_height();
    const double t_max = cfg.core.sequencer.t_max_s, t_adj = cfg.core.sequencer.t_adj_s;
    const double pw = cfg.core.switches.pulse_width_s;
    const double k_a = 1.0 / (p.m * p.c_a_f);
    const cv::Mat_<double> slew = arch->node_current(I) * k_a;
    const double vth = config::uniform_threshold_v(cfg.core);
    const double window = config::derive(cfg.core).window_end_s(t_max);
    const auto th = kernels::make_thresholds(vth, cfg.core.buffers.hysteresis_v);
    cv::Mat_<double> va(H, W, p.v_reset_v), q(H, W, 0.0), qerr(H, W, 0.0);
    cv::Mat_<std::uint8_t> on(H, W, std::uint8_t(p.v_reset_v > vth ? 1 : 0));
    rc::OffLeakageSolver sol({W, H, r_off, p.c_a_f, {}, {}}, rc::OffLeakageOptions{cfg.rc.off.step_rel});
    const rc::LeakageInputs in{&slew, nullptr, vth, cfg.core.buffers.hysteresis_v, p.va_floor_v, false};
    const double g = 1.0 / r_off;
    auto fine = [&](double t0, double t1) {
        const int n = std::max(1, int(std::ceil((t1 - t0) / fine_dt_s)));
        const double dt = (t1 - t0) / n;
        auto rate = [&](const cv::Mat_<double>& v, int y, int x) {
            double s = 0;
            if (x > 0) s += v(y, x - 1) - v(y, x);
            if (x + 1 < W) s += v(y, x + 1) - v(y, x);
            if (y > 0) s += v(y - 1, x) - v(y, x);
            if (y + 1 < H) s += v(y + 1, x) - v(y, x);
            const double r = g * s / p.c_a_f - slew(y, x);
            return v(y, x) <= p.va_floor_v && r < 0 ? 0.0 : r;  // held at the rail while discharging
        };
        cv::Mat_<double> mid(H, W), nv(H, W);
        if (tr)
            for (std::size_t w = 0; w < tr->nodes.size(); ++w)
                tr->va[w].push_back({t0, va(tr->nodes[w].y, tr->nodes[w].x)});
        for (int k = 0; k < n; ++k) {
            const double ts = t0 + k * dt;
            const double win = std::clamp(window - ts, 0.0, dt);
            for (int y = 0; y < H; ++y)
                for (int x = 0; x < W; ++x) mid(y, x) = std::max(va(y, x) + 0.5 * dt * rate(va, y, x), p.va_floor_v);
            for (int y = 0; y < H; ++y)
                for (int x = 0; x < W; ++x) {
                    const double v0 = va(y, x);
                    const double v1 = std::max(v0 + dt * rate(mid, y, x), p.va_floor_v);
                    nv(y, x) = v1;
                    bool o = on(y, x) != 0;
                    double ton = 0;
                    if (o) {
                        if (v1 < th.fall_v) {
                            ton = std::min(std::clamp((v0 - th.fall_v) / (v0 - v1), 0.0, 1.0) * dt, win);
                            o = false;
                        } else {
                            ton = win;
                        }
                    } else if (v1 > th.rise_v) {
                        ton = std::max(win - std::clamp((th.rise_v - v0) / (v1 - v0), 0.0, 1.0) * dt, 0.0);
                        o = true;
                    }
                    if (const int w = watched(y, x); w >= 0) {
                        if (o != (on(y, x) != 0)) {
                            const double vx = o ? th.rise_v : th.fall_v;
                            tr->events[std::size_t(w)].push_back(
                                {ts + std::clamp((v0 - vx) / (v0 - v1), 0.0, 1.0) * dt, o});
                        }
                        tr->va[std::size_t(w)].push_back({ts + dt, v1});
                    }
                    q(y, x) += ton;
                    on(y, x) = o ? 1 : 0;
                }
            nv.copyTo(va);
        }
    };
    double t = 0, va_bound_max_v = 0;
    for (int k = 1;; ++k) {
        const double t1 = std::min(k * t_adj, t_max);
        if (fine_dt_s > 0)
            fine(t, t1);
        else {
            sol.advance({&va, &on, &q, nullptr, &qerr}, in, {{t1 - t, 1.0, window - t}},
                        k == 1 ? rc::BoundStart::max : after_pulse);
            va_bound_max_v = std::max(va_bound_max_v, sol.va_bound_v());
        }
        if (t1 >= t_max) break;
        if (tr)
            for (std::size_t w = 0; w < tr->nodes.size(); ++w)
                tr->va_at_pass[w].push_back(va(tr->nodes[w].y, tr->nodes[w].x));
        // Ideal pulse of width pw: the common node ramps at the mean slew.
        const double mean = cv::mean(va)[0];
        const double ms = cv::mean(slew)[0];
        const double te = std::min(t1 + pw, t_max);
        for (int y = 0; y < H; ++y)
            for (int x = 0; x < W; ++x) {
                const bool o = kernels::decide_after_jump(on(y, x) != 0, mean, th);
                const auto st = kernels::step_segment(o, mean, ms, te - t1, std::clamp(window - t1, 0.0, te - t1), th,
                                                      p.va_floor_v);
                if (const int w = watched(y, x); w >= 0) {
                    auto& ev = tr->events[std::size_t(w)];
                    if (o != (on(y, x) != 0)) ev.push_back({t1, o});
                    if (st.on_after != o)
                        ev.push_back({t1 + kernels::fall_crossing_s(mean, ms, th.fall_v, p.va_floor_v), false});
                }
                q(y, x) += st.on_time_s;
                on(y, x) = st.on_after;
                va(y, x) = st.v_after;
            }
        t = te;
        if (te >= t_max) break;
    }
    Direct d;
    d.va_bound_v = sol.va_bound_v();
    d.va_bound_max_v = va_bound_max_v;
    d.q_px = arch->to_pixels(q).clone();
    d.qerr_node = qerr;
    kernels::compute_vpx(I, d.q_px, p.v_reset_v, p.c_px_f, p.vpx_floor_v, cfg.core.buffers.delay_s, d.vpx);
    return d;
}

// SystemC against the direct composition, then the composition against the
// fine-step integration within the solver's Vpx bound (I_px * q_error / C_px).
void check_against_kernels(int w, int h, int k, double r_off, const std::string& vcd_name)
{
    const auto I = spot_scene(w, h);
    const auto cfg = leak_config(w, h, r_off, k);
    const auto direct = frame_from_kernels(cfg, I, r_off);
    const auto run = run_system(cfg, I, 1, vcd_name, {{2, 2}, {3, 0}, {w - 3, h - 2}});
    REQUIRE(!run.frames.empty());
    const auto& vpx = run.frames[0].vpx_v;
    const double d = cv::norm(vpx, direct.vpx, cv::NORM_INF);
    std::cout << "k = " << k << ": SystemC vs direct composition: " << d << " V\n";
    CHECK(d <= 1e-9);  // only the mean's summation order differs
    // The analog planes (what the dumps write): q of each pixel's node.
    CHECK(cv::norm(run.frames[0].q_s, direct.q_px, cv::NORM_INF) <= 1e-12);
    // The Va bound too: after each ideal pulse the array lets the solver restart
    // it from the nodes' weighted mean (OpenStretch::after_common), not their largest.
    const double from_max = frame_from_kernels(cfg, I, r_off, 0, nullptr, rc::BoundStart::max).va_bound_v;
    std::cout << "k = " << k << ": Va bound " << run.frames[0].open_va_bound_v * 1e3 << " mV (composition "
              << direct.va_bound_v * 1e3 << " mV; restarting from the largest " << from_max * 1e3 << " mV)\n";
    CHECK(run.frames[0].open_va_bound_v == Approx(direct.va_bound_v).epsilon(1e-6));
    CHECK(from_max > 1.1 * direct.va_bound_v);
    // The effect is real: far from the ideal closed form.
    const auto ideal = closed_form_for(cfg, I, cfg.core.sequencer.t_adj_s).vpx_v;
    const double dev = cv::norm(vpx, ideal, cv::NORM_INF);
    std::cout << "R_off = " << r_off << " Ohm: max |Vpx - ideal| = " << dev * 1e3 << " mV (" << dev / kLsb << " LSB)\n";
    CHECK(dev > 2 * kLsb);
    // Independent fine-step integration of the same frame.
    const auto fine = frame_from_kernels(cfg, I, r_off, 2e-7);
    const auto arch = pixel::make_architecture(k, w, h);
    const cv::Mat_<double> bound = I.mul(arch->to_pixels(direct.qerr_node)) / cfg.core.pixel.c_px_f;
    double worst = -1, dmax = 0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const double e = std::abs(direct.vpx(y, x) - fine.vpx(y, x));
            dmax = std::max(dmax, e);
            worst = std::max(worst, e - bound(y, x));
        }
    std::cout << "k = " << k << ": max |Vpx - fine step| = " << dmax * 1e3 << " mV\n";
    // 20 uV: the fine-step reference's own error (midpoint, dt = 0.2 us, rail and buffer interpolation).
    CHECK(worst <= 20e-6);
    // Probes take the planes' exact values.
    for (const auto& p : run.probes) {
        INFO(p.name);
        CHECK(p.final_vpx_v == Approx(vpx(p.y, p.x)).margin(1e-12));
    }
    if (!vcd_name.empty()) {
        // The VCD's probe waveforms end on the leaky planes' values.
        const auto vcd = read_vcd(run.vcd.string());
        for (std::size_t i = 0; i < run.probes.size(); ++i) {
            const auto it = vcd.find("chip.probe.p" + std::to_string(i) + ".vpx");
            REQUIRE(it != vcd.end());
            REQUIRE_FALSE(it->second.empty());
            const auto& pr = run.probes[i];
            CHECK(std::strtod(it->second.back().value.c_str(), nullptr) == Approx(vpx(pr.y, pr.x)).margin(1e-9));
        }
    }
}

}  // namespace

TEST_CASE("off-leakage, paper pixel: SystemC = kernels composed directly, within the bound of a fine-step frame",
          "[leakage][system]")
{
    check_against_kernels(24, 18, 1, 2e12, "off_leakage_k1");
}

TEST_CASE("off-leakage, shared Va k = 2: the node grid, SystemC = kernels, within the bound of a fine-step frame",
          "[leakage][system]")
{
    check_against_kernels(24, 18, 2, 2e12, "");
}

TEST_CASE("off-leakage: a very high R_off gives the ideal frame", "[leakage][system]")
{
    const auto I = spot_scene(40, 30);
    const auto cfg = leak_config(40, 30, 1e20);
    const auto run = run_system(cfg, I, 1);
    REQUIRE(!run.frames.empty());
    const auto ideal = closed_form_for(cfg, I, cfg.core.sequencer.t_adj_s).vpx_v;
    CHECK(cv::norm(run.frames[0].vpx_v, ideal, cv::NORM_INF) < 1e-6);
}

TEST_CASE("off-leakage with the RC switch model and noise runs and stays within the rails", "[leakage][system]")
{
    const auto I = spot_scene(40, 30);
    auto cfg = leak_config(40, 30, 1e13);
    cfg.core.switches.model = switches::Kind::rc;
    cfg.core.switches.pulse_width_s = 20e-6;
    cfg.core.effects.noise_enabled = true;
    const auto run = run_system(cfg, I, 2);
    REQUIRE(run.frames.size() >= 2);
    double lo = 0, hi = 0;
    cv::minMaxLoc(run.frames[1].vpx_v, &lo, &hi);
    CHECK(lo >= cfg.core.pixel.vpx_floor_v);
    CHECK(hi <= cfg.core.pixel.v_reset_v + 0.01);
    const auto ideal = closed_form_for(cfg, I, cfg.core.sequencer.t_adj_s).vpx_v;
    CHECK(cv::norm(run.frames[1].vpx_v, ideal, cv::NORM_INF) > 2 * kLsb);
}

TEST_CASE("off-leakage probes: buffer edges and Va between pulses on the solver's trajectory, against a fine-step frame",
          "[leakage][system][probes]")
{
    const int w = 24, h = 18;
    const double r_off = 2e12;
    const auto I = spot_scene(w, h);
    const auto cfg = leak_config(w, h, r_off);
    // Bright spot nodes (fall between every two pulses, slowed by the inflow of their dark
    // neighbours), a dark neighbour and a node of the brighter right half.
    const std::vector<std::array<int, 2>> probes = {{1, 1}, {9, 8}, {17, 0}, {2, 1}, {20, 12}};
    NodeTrace fine_tr, direct_tr;
    for (const auto& p : probes) fine_tr.nodes.emplace_back(p[0], p[1]);
    direct_tr.nodes = fine_tr.nodes;
    const auto direct = frame_from_kernels(cfg, I, r_off, 0, &direct_tr);
    frame_from_kernels(cfg, I, r_off, 2e-7, &fine_tr);
    const auto run = run_system(cfg, I, 1, "off_leakage_probes", probes);
    REQUIRE(!run.frames.empty());
    const auto vcd = read_vcd(run.vcd.string());
    const double t0 = cfg.core.sequencer.t_reset_s, t_max = cfg.core.sequencer.t_max_s;
    const double t_adj = cfg.core.sequencer.t_adj_s;
    auto in_frame = [&](std::uint64_t t_ps) { return t_ps * 1e-12 > t0 && t_ps * 1e-12 < t0 + t_max; };
    double worst_dva = 0;
    int between = 0;
    for (std::size_t i = 0; i < probes.size(); ++i) {
        double worst_dt = 0, ideal_dt = 0;
        const std::string name = "chip.probe.p" + std::to_string(i);
        CAPTURE(name);
        const int x = probes[i][0], y = probes[i][1];
        // Buffer transitions: the same sequence, each within the solver's on-time bound of
        // that node (gain 1: an on-time bound is a crossing-time bound) plus the fine step.
        std::vector<std::pair<double, bool>> model;
        for (const auto& c : vcd.at(name + ".buf"))
            if (in_frame(c.t)) model.emplace_back(c.t * 1e-12 - t0, c.value == "1");
        const auto& ref = fine_tr.events[i];
        REQUIRE(model.size() == ref.size());
        const double tol = direct.qerr_node(y, x) + 4e-7;
        for (std::size_t k = 0; k < ref.size(); ++k) {
            CAPTURE(k, model[k].first, ref[k].first, tol);
            CHECK(model[k].second == ref[k].second);
            CHECK(std::abs(model[k].first - ref[k].first) <= tol);
            worst_dt = std::max(worst_dt, std::abs(model[k].first - ref[k].first));
            const double ph = std::fmod(ref[k].first, t_adj);
            if (ph > cfg.core.switches.pulse_width_s + 1e-9 && ph < t_adj - 1e-9) {
                ++between;
                // What a probe on its own ramp from the last pass would show (the behaviour
                // before the solver's trajectory was followed).
                const double t_pass = std::floor(ref[k].first / t_adj) * t_adj;
                const double t_pass_end = t_pass > 0 ? t_pass + cfg.core.switches.pulse_width_s : 0.0;
                const auto& fv = fine_tr.va[i];
                const auto at = std::lower_bound(fv.begin(), fv.end(), std::pair<double, double>{t_pass_end, -9.0});
                REQUIRE(at != fv.end());
                REQUIRE(at->first == t_pass_end);  // the stretch's start
                const double v_start = at->second;
                const double a = I(y, x) / (cfg.core.pixel.m * cfg.core.pixel.c_a_f);
                const double th = config::uniform_threshold_v(cfg.core);
                if (!ref[k].second && a > 0)
                    ideal_dt = std::max(ideal_dt, std::abs(t_pass_end + (v_start - th) / a - ref[k].first));
            }
        }
        std::cout << "probe " << i << " (" << x << ", " << y << "): " << ref.size()
                  << " buffer edges, max |dt| against the fine step " << worst_dt * 1e9
                  << " ns; on its own ramp from the last pass: " << ideal_dt * 1e6 << " us\n";
        // The bright spot nodes next to dark ones (probes 0, 1): a probe on its own ramp would date
        // their edges 10x further off (measured 1.3 us against 14 us).  Elsewhere the leakage moves
        // the edges by less than the model's own error inside a sub-step (first order in the change
        // of the inflow; docs/models/switch_off_leakage.md, section 8).
        if (i < 2) CHECK(ideal_dt > 5 * worst_dt);
        // Va: at every pass the probe's left limit is the planes' value; between passes every
        // record lies on the fine-step trajectory within the solver's Va bound.
        const auto& va = vcd.at(name + ".va");
        std::size_t pass = 0;
        for (double tr = t_adj; tr < t_max; tr += t_adj, ++pass) {
            const auto tick = std::uint64_t(std::llround((t0 + tr) * 1e12));
            const auto it = std::upper_bound(va.begin(), va.end(), tick,
                                             [](std::uint64_t t, const VcdChange& c) { return t < c.t; });
            REQUIRE(it != va.begin());
            REQUIRE(pass < direct_tr.va_at_pass[i].size());
            CHECK(std::strtod(std::prev(it)->value.c_str(), nullptr) ==
                  Approx(direct_tr.va_at_pass[i][pass]).margin(1e-9));
        }
        const auto& fv = fine_tr.va[i];
        for (const auto& c : va) {
            const double t = c.t * 1e-12 - t0;
            if (!in_frame(c.t) || std::fmod(t, t_adj) < cfg.core.switches.pulse_width_s + 1e-6) continue;
            const auto it = std::lower_bound(fv.begin(), fv.end(), std::pair<double, double>{t, -9.0});
            if (it == fv.begin() || it == fv.end()) continue;
            const auto& a = *std::prev(it);
            const auto& b = *it;
            const double vf = a.second + (b.second - a.second) * (t - a.first) / (b.first - a.first);
            const double d = std::abs(std::strtod(c.value.c_str(), nullptr) - vf);
            worst_dva = std::max(worst_dva, d);
            CHECK(d <= direct.va_bound_max_v + 2e-6);
        }
    }
    std::cout << between << " buffer edges between pulses; max |dVa| of the VCD against the fine step "
              << worst_dva * 1e3 << " mV (the solver's largest bound in the frame " << direct.va_bound_max_v * 1e3
              << " mV)\n";
    CHECK(between >= 20);
}
