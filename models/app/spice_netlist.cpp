#include "app/spice_netlist.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <memory>
#include <sstream>

namespace sehdr::app {

std::string va_node(int x, int y) { return fmt::format("va_{}_{}", x, y); }
std::string vpx_node(int x, int y) { return fmt::format("vpx_{}_{}", x, y); }
std::string en_node(int x, int y) { return fmt::format("en_{}_{}", x, y); }
std::string ton_node(int x, int y) { return fmt::format("ton_{}_{}", x, y); }

namespace {
std::string num(double v) { return fmt::format("{:.17g}", v); }
}  // namespace

std::string pwl_source(const ControlEdges& line, double edge_s, double t_stop_s)
{
    // An edge at (or within half a ramp of) t = 0 is the initial level: the
    // sequencer raises RST at t = 0.
    bool level = line.initial;
    std::size_t i = 0;
    while (i < line.edges.size() && double(line.edges[i].first) * 1e-12 <= 0.5 * edge_s) level = line.edges[i++].second;
    std::string s = fmt::format("PWL(0 {}", level ? 1 : 0);
    for (; i < line.edges.size(); ++i) {
        const double t = double(line.edges[i].first) * 1e-12;
        const bool v = line.edges[i].second;
        if (v == level) continue;
        if (t >= t_stop_s) break;  // an edge at or after the end does not act inside the analysis
        s += fmt::format(" {} {} {} {}", num(t - 0.5 * edge_s), level ? 1 : 0, num(t + 0.5 * edge_s), v ? 1 : 0);
        level = v;
    }
    return s + ")";
}

std::string breakpoint_source(const ControlEdges& line, int per_pulse, double edge_s, double t_stop_s)
{
    // High intervals of the line, as pwl_source draws them.
    std::vector<std::pair<double, double>> high;
    bool level = line.initial;
    double since = 0;
    for (const auto& [t_ps, v] : line.edges) {
        const double t = double(t_ps) * 1e-12;
        if (v == level) continue;
        if (t >= t_stop_s) break;
        if (level) high.emplace_back(since, t);
        since = std::max(t, 0.0);
        level = v;
    }
    if (level) high.emplace_back(since, t_stop_s);
    std::string s = "PWL(0 0";
    double last = 0;
    for (const auto& [t0, t1] : high) {
        if (per_pulse < 2 || !(t1 > t0)) continue;
        for (int k = 1; k < per_pulse; ++k) {
            const double t = t0 + (t1 - t0) * k / per_pulse;
            // Keep clear of the control line's own ramp corners and of the previous point.
            if (t <= last + 0.5 * edge_s || t <= t0 + edge_s || t >= t1 - edge_s || t >= t_stop_s) continue;
            s += fmt::format(" {} 0", num(t));
            last = t;
        }
    }
    return s + ")";
}

std::string cell_library(const SpiceNumerics& n)
{
    // Subcircuit parameters the netlist sets per instance: ipx, ia (A), cpx,
    // ca (F), vth (V), hys (V, full width), tau (s, buffer output lag = its
    // delay), vrst, vla, vlpx (V).
    return fmt::format(R"(* sehdr behavioural cells (docs/models/spice.md).
* Replace this file (sehdr spice --cells FILE) with transistor-level cells that keep
* the same ports and parameters to rerun the same comparison.
*
* sehdr_pixel: va vpx   small (Va) and large (Vpx) photodiode nodes
*              en       buffer output (1 = the large photodiode integrates)
*              ton      on-time integrator: V(ton) = integral of V(en) since RST (s)
*              rst      RST control line (0/1 V)
.subckt sehdr_pixel va vpx en ton rst ipx=0 ia=0 cpx=20e-15 ca=20e-15 vth=0.75 hys=0 tau=1e-10 vrst=1.5 vla=0 vlpx=0
Cpx vpx 0 {{cpx}}
Ca va 0 {{ca}}
* photocurrents stop at the rails: linear fall to 0 over the last {clamp} V
Bia va 0 I = {{ia}} * min(1, max(0, (V(va) - {{vla}}) / {clamp}))
Bipx vpx 0 I = {{ipx}} * V(en) * min(1, max(0, (V(vpx) - {{vlpx}}) / {clamp}))
* reset device while RST is high
Brsta va 0 I = V(rst) * (V(va) - {{vrst}}) * {grst}
Brstp vpx 0 I = V(rst) * (V(vpx) - {{vrst}}) * {grst}
* buffer: comparator at vth with hysteresis (falls at vth - hys/2, rises at vth + hys/2) as a
* set/reset latch: its state st is charged towards 1 while V(va) is above vth + hys/2 and towards
* 0 while it is below vth - hys/2, at a rate rising linearly over the first {cmp} V beyond each
* threshold (time constant {lag} s at full rate); it holds its charge in between.  Nothing is fed
* back from st into the threshold, so every time step has one solution however long it is, and
* nothing leaks before a threshold is passed.  The output en follows st with the rest of the delay
* tau as a first-order lag (unit DC gain: the on-time is delayed by tau, its area kept)
Bst 0 st I = {gst} * (min(1, max(0, (V(va) - {{vth}} - 0.5 * {{hys}}) / {cmp})) * (1 - V(st)) - min(1, max(0, ({{vth}} - 0.5 * {{hys}} - V(va)) / {cmp})) * V(st))
Cst st 0 {lagc}
* buffered, so that the two lags do not load each other (their delays add exactly)
Est stb 0 st 0 1
Rlag stb en 1e3
Clag en 0 {{max(tau - {lag}, 1e-12) / 1e3}}
* on-time integrator (1 pF charged at 1 pA per unit of en: 1 V per second on), cleared by RST
Gton 0 ton en 0 1e-12
Brstt ton 0 I = V(rst) * V(ton) * 1e-3
Cton ton 0 1e-12
.ends sehdr_pixel
*
* sehdr_switch: a b   the two Va nodes; gl: GL_EN (0/1 V)
*   conductance V(gl)/r_on while closed, g_off always (0 = no conduction when open)
.subckt sehdr_switch a b gl r_on=10e3 g_off=0
Bsw a b I = (V(a) - V(b)) * (V(gl) / {{r_on}} + {{g_off}})
.ends sehdr_switch
)",
                       fmt::arg("clamp", num(n.clamp_v)), fmt::arg("grst", num(n.g_reset_s)),
                       fmt::arg("cmp", num(n.comparator_v)), fmt::arg("lag", num(n.min_lag_s)),
                       fmt::arg("lagc", num(n.min_lag_s / 1e3)), fmt::arg("gst", num(1e-3)));
}

std::string array_netlist(const SpiceWindow& w, const SpiceNumerics& n, const std::string& include_path,
                          const std::string& raw_name)
{
    std::ostringstream o;
    o << fmt::format("* sehdr spice: {}x{} window at ({}, {}) of the configured array, as an isolated array\n", w.width,
                     w.height, w.x0, w.y0);
    o << fmt::format(".include \"{}\"\n", include_path);
    o << "* control lines from the sequencer's timeline (PWL corners are breakpoints)\n";
    o << "Vrst rst 0 " << pwl_source(w.rst, n.edge_s, w.t_stop_s) << "\n";
    o << "Vgl gl 0 " << pwl_source(w.gl_en, n.edge_s, w.t_stop_s) << "\n";
    o << fmt::format("* breakpoints only (0 V): {} steps inside every GL_EN pulse, so that ngspice resolves the\n"
                     "* redistribution transients there\n",
                     n.pulse_breakpoints);
    o << "Vbrk brk 0 " << breakpoint_source(w.gl_en, n.pulse_breakpoints, n.edge_s, w.t_stop_s) << "\n";
    const double tau = std::max(w.delay_s, n.min_lag_s);  // state lag plus output lag
    o << "* pixels\n";
    for (int y = 0; y < w.height; ++y)
        for (int x = 0; x < w.width; ++x)
            o << fmt::format(
                "Xp_{x}_{y} {va} {vpx} {en} {ton} rst sehdr_pixel ipx={ipx} ia={ia} cpx={cpx} ca={ca} vth={vth} "
                "hys={hys} tau={tau} vrst={vrst} vla={vla} vlpx={vlpx}\n",
                fmt::arg("x", x), fmt::arg("y", y), fmt::arg("va", va_node(x, y)), fmt::arg("vpx", vpx_node(x, y)),
                fmt::arg("en", en_node(x, y)), fmt::arg("ton", ton_node(x, y)), fmt::arg("ipx", num(w.i_px_a(y, x))),
                fmt::arg("ia", num(w.i_a_a(y, x))), fmt::arg("cpx", num(w.c_px_f)), fmt::arg("ca", num(w.c_a_f(y, x))),
                fmt::arg("vth", num(w.vth_v(y, x))), fmt::arg("hys", num(w.hysteresis_v)), fmt::arg("tau", num(tau)),
                fmt::arg("vrst", num(w.v_reset_v)), fmt::arg("vla", num(w.va_floor_v)),
                fmt::arg("vlpx", num(w.vpx_floor_v)));
    const double g_off = w.r_off_ohm ? 1.0 / *w.r_off_ohm : 0.0;
    o << "* GL_EN switches to the 4 neighbours\n";
    for (int y = 0; y < w.height; ++y)
        for (int x = 0; x < w.width; ++x) {
            if (x + 1 < w.width)
                o << fmt::format("Xsr_{}_{} {} {} gl sehdr_switch r_on={} g_off={}\n", x, y, va_node(x, y),
                                 va_node(x + 1, y), num(w.r_right_ohm(y, x)), num(g_off));
            if (y + 1 < w.height)
                o << fmt::format("Xsd_{}_{} {} {} gl sehdr_switch r_on={} g_off={}\n", x, y, va_node(x, y),
                                 va_node(x, y + 1), num(w.r_down_ohm(y, x)), num(g_off));
        }
    o << "* RST is high at t = 0: every node starts at Vrst, every buffer on\n";
    for (int y = 0; y < w.height; ++y)
        for (int x = 0; x < w.width; ++x)
            o << fmt::format(".ic v({})={} v({})={} v({})=1 v(Xp_{}_{}.st)=1 v({})=0\n", va_node(x, y),
                             num(w.v_reset_v), vpx_node(x, y), num(w.v_reset_v), en_node(x, y), x, y, ton_node(x, y));
    o << fmt::format(".options method=gear maxord=2 reltol={:g} abstol={:g} vntol={:g} chgtol={:g} interp\n", n.reltol,
                     n.abstol_a, n.vntol_v, n.chgtol_c);
    o << "* saved vectors (interpolated on the output grid; the last point is t_stop)\n";
    o << ".save v(gl) v(rst)\n";
    for (int y = 0; y < w.height; ++y)
        for (int x = 0; x < w.width; ++x)
            o << fmt::format(".save v({}) v({}) v({}) v({})\n", va_node(x, y), vpx_node(x, y), en_node(x, y),
                             ton_node(x, y));
    o << fmt::format(".tran {} {} 0 {} uic\n", num(n.out_step_s), num(w.t_stop_s), num(n.max_step_s));
    o << ".control\nrun\n" << fmt::format("write {}\n", raw_name) << "quit\n.endc\n.end\n";
    return o.str();
}

}  // namespace sehdr::app
