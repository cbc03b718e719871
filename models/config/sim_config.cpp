#include "config/sim_config.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <cctype>
#include <cmath>
#include <cstddef>
#include <initializer_list>
#include <limits>
#include <utility>

namespace sehdr::config {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::vector<Probe> parse_probes(const YAML::Node& n, const std::string& origin)
{
    if (!n.IsSequence()) throw ConfigError(fmt::format("{}: output.probes: expected a list of {{name, x, y}}", origin));
    std::vector<Probe> out;
    for (std::size_t i = 0; i < n.size(); ++i) {
        const auto& e = n[i];
        const std::string at = fmt::format("{}: output.probes[{}]", origin, i);
        if (!e.IsMap()) throw ConfigError(at + ": expected a map with name, x, y");
        Probe p;
        for (const auto& kv : e) {
            const auto k = kv.first.as<std::string>();
            if (k != "name" && k != "x" && k != "y")
                throw ConfigError(fmt::format("{}: unknown key '{}' (expected name, x, y)", at, k));
        }
        if (!e["x"] || !e["y"]) throw ConfigError(at + ": x and y (pixel column and row) are required");
        try {
            p.x = e["x"].as<int>();
            p.y = e["y"].as<int>();
        } catch (const YAML::Exception&) {
            throw ConfigError(at + ": x and y must be integers");
        }
        if (e["name"] && !e["name"].IsScalar()) throw ConfigError(at + ": name must be a plain word");
        p.name = e["name"] ? e["name"].as<std::string>() : fmt::format("p{}", i);
        if (p.name.empty()) throw ConfigError(at + ": name is empty");
        if (p.name.size() > 64)
            throw ConfigError(fmt::format("{}: name of {} characters (at most 64)", at, p.name.size()));
        for (const auto& q : out)
            if (q.name == p.name)
                throw ConfigError(
                    fmt::format("{}: name '{}' is used twice (each probe needs its own name)", at, p.name));
        for (char c : p.name)
            if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_'))
                throw ConfigError(fmt::format("{}: name '{}' must be letters, digits or _", at, p.name));
        out.push_back(p);
    }
    return out;
}

}  // namespace

void register_core_params(Registry& r, CoreConfig& c)
{
    r.add_int("array.width", &c.array.width, 320)
        .unit("pixels")
        .range(1, 16384)
        .describe("columns of the pixel array (prototype: QVGA 320)");
    r.add_int("array.height", &c.array.height, 240)
        .unit("pixels")
        .range(1, 16384)
        .describe("rows of the pixel array (prototype: QVGA 240)");

    r.add_real("pixel.v_reset", &c.pixel.v_reset_v, 1.5)
        .unit("V")
        .range(0, 5)
        .open_below()
        .describe("Vrst: both nodes after RST (estimate for a 1.8 V 0.18 um pixel)");
    r.add_real("pixel.v_mid", &c.pixel.v_mid_v, 0.75)
        .unit("V")
        .range(0, 5)
        .describe("Vmid: buffer input threshold, middle of the Va signal range");
    r.add_real("pixel.va_floor", &c.pixel.va_floor_v, 0.0)
        .unit("V")
        .range(-1, 5)
        .describe("VL_a: lower rail of the Va node (junction stops discharging)");
    r.add_real("pixel.vpx_floor", &c.pixel.vpx_floor_v, 0.0)
        .unit("V")
        .range(-1, 5)
        .describe("VL_px: lower rail of the Vpx node");
    // The m / C_a rule: C_a follows the small photodiode's area (c_px / m)
    // until pixel.c_a itself is given.
    c.pixel.c_a_given = false;
    auto follow = [&c] {
        if (!c.pixel.c_a_given) c.pixel.c_a_f = c.pixel.c_px_f / c.pixel.m;
    };
    r.add_real("pixel.c_px", &c.pixel.c_px_f, 20e-15)
        .unit("F")
        .range(0, 1e-9)
        .open_below()
        .describe("large (image-forming) photodiode node capacitance (estimate)")
        .on_set(follow);
    r.add_real("pixel.c_a", &c.pixel.c_a_f, 20e-15)
        .unit("F")
        .range(0, 1e-9)
        .open_below()
        .describe("small photodiode (Va) node capacitance; default c_px/m (the capacitance follows the "
                  "small photodiode's area, so both nodes slew alike); a value given here is kept, with a "
                  "warning when it is not c_px/m")
        .on_set([&c] { c.pixel.c_a_given = true; });
    r.add_real("pixel.m", &c.pixel.m, 1.0)
        .range(0, 1e6)
        .open_below()
        .describe("area ratio large/small photodiode: I_a = I_px / m (prototype: 1); pixel.c_a follows as c_px/m "
                  "unless given")
        .on_set(follow);

    r.add_int("pixel.va_share", &c.pixel.va_share, 1)
        .range(1, 1024)
        .describe("pixel architecture: one small photodiode, Va node and buffer per k x k block of large "
                  "photodiodes (block current = block mean / m, node capacitance pixel.c_a, partial blocks at "
                  "the right and bottom edges); 1 = the paper's pixel");
    r.add_real("pixel.area.buffer", &c.pixel.area_buffer_m2, 20e-12)
        .unit("m^2")
        .range(0, 1e-6)
        .describe("area of one buffer (comparator inverter with its share of n-well spacing; estimate for "
                  "0.18 um): the area figure of pixel.va_share only");
    r.add_real("pixel.area.switch", &c.pixel.area_switch_m2, 2e-12)
        .unit("m^2")
        .range(0, 1e-6)
        .describe("area of one GL_EN switch with its contacts (2 per node; estimate for 0.18 um): the area "
                  "figure of pixel.va_share only");

    r.add_real("buffers.offset", &c.buffers.offset_v, 0.0)
        .unit("V")
        .range(-1, 1)
        .describe("systematic threshold offset of every buffer: Vth = Vmid + offset");
    r.add_real("buffers.hysteresis", &c.buffers.hysteresis_v, 0.0)
        .unit("V")
        .range(0, 1)
        .describe("buffer hysteresis, full width: off below Vth-h/2, on above Vth+h/2");
    r.add_real("buffers.delay", &c.buffers.delay_s, 0.0)
        .unit("s")
        .range(0, 1e-3)
        .describe("buffer propagation delay (both transitions)");

    r.add_int("adc.bits", &c.adc.bits, 8).unit("bits").range(1, 16).describe("column ADC resolution (prototype: 8)");
    r.add_real("adc.v_dark", &c.adc.v_dark_v, 1.5).unit("V").range(-1, 5).describe("Vpx mapped to code 0");
    r.add_real("adc.v_sat", &c.adc.v_sat_v, 0.0)
        .unit("V")
        .range(-1, 5)
        .describe("Vpx mapped to the top code (top code = saturated)");

    r.add_enum("switches.model", &c.switches.model, switches::Kind::ideal, switches::names(switches::Kind{}))
        .describe("Va interconnect: ideal (instant weighted mean) or rc (finite R_on, exact DCT)");
    r.add_real("switches.pulse_width", &c.switches.pulse_width_s, 1e-6)
        .unit("s")
        .range(0, 1)
        .open_below()
        .describe("width of each GL_EN pulse");

    r.add_real("sequencer.t_adj", &c.sequencer.t_adj_s, 0.0)
        .unit("s")
        .range(0, 4.0)
        .describe(
            "T_adj: GL_EN pulse period; 0 = GL_EN high all frame (global), >= t_max = no pulse (local); initial value for the tuner");
    r.add_real("sequencer.t_max", &c.sequencer.t_max_s, 0.1)
        .unit("s")
        .range(1e-6, 4.0)
        .describe("T_max: integration time limit (prototype: 100 ms)");
    r.add_real("sequencer.frame_period", &c.sequencer.frame_period_s, 0.11)
        .unit("s")
        .range(0, 4.2)
        .open_below()
        .describe("time from one RST to the next; must hold t_reset + t_max + readout");
    r.add_real("sequencer.t_reset", &c.sequencer.t_reset_s, 1e-6)
        .unit("s")
        .range(0, 1e-2)
        .open_below()
        .describe("RST pulse width; integration starts at its falling edge");
    r.add_real("sequencer.t_row", &c.sequencer.t_row_s, 10e-6)
        .unit("s")
        .range(0, 1e-2)
        .open_below()
        .describe("readout time of one row (column-parallel ADC conversion + transfer)");

    r.add_bool("sequencer.linear_test_mode", &c.sequencer.linear_test_mode, false)
        .describe(
            "reset value of CTRL.LINEAR_TEST_MODE: every buffer forced to enable integration, exposure = t_max (EMVA 1288 characterization)");
    r.add_bool("output.dump_analog", &c.output.dump_analog, false)
        .describe("write analog/frame_NNNN_{vpx,va,tint}.exr (32-bit float, V and s)");
    r.add_int("output.png_every", &c.output.png_every, 1)
        .range(0, 1000000)
        .describe("write frame_NNNN.png for every n-th frame (0 = none)");
    r.add_text("output.vcd", &c.output.vcd, "")
        .describe(
            "VCD file: any path (relative paths are inside --out); written atomically; empty = none; --vcd sets it");
    r.add_int("output.vcd_samples_per_frame", &c.output.vcd_samples_per_frame, 400)
        .range(0, 1000000)
        .describe("display-rate samples of each probe per frame, besides its exact breakpoints");
    r.add_int("output.vcd_rc_samples", &c.output.vcd_rc_samples, 8)
        .range(0, 10000)
        .describe("probe samples of Va inside each finite-RC pulse transient (switches.model = rc), evenly spaced, "
                  "from the exact modal solution (one grid solve each); 0 = drawn flat");
    r.add_bool("output.fst", &c.output.fst, false)
        .describe("also write the VCD as FST (GTKWave's compressed, indexed format; vcd2fst) for long runs");
    r.add_bool("output.plots", &c.output.plots, true)
        .describe("render plots and index.md with scripts/plot_run.py (needs /usr/bin/python3 + matplotlib)");
    r.add_node(
         "output.probes",
         [&c](const YAML::Node& n, const std::string& origin) { c.output.probes = parse_probes(n, origin); },
         [&c] {
             std::string s = "[";
             for (const auto& p : c.output.probes)
                 s += fmt::format("{}{{name: {}, x: {}, y: {}}}", s.size() > 1 ? ", " : "", p.name, p.x, p.y);
             return s + "]";
         })
        .describe("probed pixels [{name, x, y}] traced in the VCD; [] = automatic dark, mid and bright pixel");

    r.add_int("run.frames", &c.run.frames, 40).range(1, 10000000).describe("frames to simulate");
    r.add_int("run.threads", &c.run.threads, 0)
        .range(0, 1024)
        .describe("worker threads of the plane kernels (0 = all cores); results do not depend on it");

    r.add_bool("noise.enabled", &c.effects.noise_enabled, false)
        .describe("master switch of every temporal noise source");
    r.add_bool("mismatch.enabled", &c.effects.mismatch_enabled, false)
        .describe("master switch of every fixed-pattern mismatch");
}

std::string c_a_rule_warning(const CoreConfig& c)
{
    const auto& p = c.pixel;
    const double follows = p.c_px_f / p.m;
    if (!p.c_a_given || std::fabs(p.c_a_f - follows) <= 1e-9 * follows) return {};
    return fmt::format(
        "pixel.c_a = {} F is not pixel.c_px / pixel.m = {} F / {} = {} F: the small photodiode's capacitance does "
        "not follow its area, so Va slews {:.4g} times as fast as Vpx for the same light (drop pixel.c_a to let it "
        "follow, or keep it to model a different node capacitance)",
        p.c_a_f, p.c_px_f, p.m, follows, p.c_px_f / (p.m * p.c_a_f));
}

void validate_core(const CoreConfig& c)
{
    const auto& p = c.pixel;
    if (!(p.v_mid_v > p.va_floor_v && p.v_mid_v < p.v_reset_v))
        throw ConfigError(fmt::format(
            "pixel.v_mid = {} V is outside the Va signal range (pixel.va_floor = {} V, pixel.v_reset = {} V)",
            p.v_mid_v, p.va_floor_v, p.v_reset_v));
    if (!(p.vpx_floor_v < p.v_reset_v))
        throw ConfigError(
            fmt::format("pixel.vpx_floor = {} V must be below pixel.v_reset = {} V", p.vpx_floor_v, p.v_reset_v));
    const double vth = uniform_threshold_v(c);
    if (!(vth - 0.5 * c.buffers.hysteresis_v > p.va_floor_v && vth + 0.5 * c.buffers.hysteresis_v < p.v_reset_v))
        throw ConfigError(fmt::format(
            "buffers.offset = {} V / buffers.hysteresis = {} V put the buffer thresholds outside the Va range ({} .. {} V)",
            c.buffers.offset_v, c.buffers.hysteresis_v, p.va_floor_v, p.v_reset_v));
    if (!(c.adc.v_dark_v > c.adc.v_sat_v))
        throw ConfigError(fmt::format("adc.v_dark = {} V must be above adc.v_sat = {} V (Vpx falls with light)",
                                      c.adc.v_dark_v, c.adc.v_sat_v));
    const auto& s = c.sequencer;
    if (s.t_adj_s > 0 && s.t_adj_s < s.t_max_s && !(c.switches.pulse_width_s < s.t_adj_s))
        throw ConfigError(fmt::format(
            "switches.pulse_width = {} s must be shorter than sequencer.t_adj = {} s (pulses would overlap)",
            c.switches.pulse_width_s, s.t_adj_s));
    const double need = s.t_reset_s + s.t_max_s + readout_time_s(c);
    if (s.frame_period_s < need)
        throw ConfigError(fmt::format(
            "sequencer.frame_period = {} s is shorter than t_reset + t_max + readout = {} + {} + {}*{} rows = {} s",
            s.frame_period_s, s.t_reset_s, s.t_max_s, s.t_row_s, c.array.height, need));
    // Sequencer registers hold nanoseconds; SystemC runs at 1 ps.
    for (auto [key, v] : {std::pair{"sequencer.t_adj", s.t_adj_s},
                          {"sequencer.t_max", s.t_max_s},
                          {"switches.pulse_width", c.switches.pulse_width_s},
                          {"sequencer.frame_period", s.frame_period_s}}) {
        const double ns = v * 1e9;
        if (std::fabs(ns - std::round(ns)) > 1e-3)  // 1 ps: only decimal round-off passes
            throw ConfigError(
                fmt::format("{} = {} s is not a whole number of nanoseconds (register resolution)", key, v));
    }
    if (c.output.fst && c.output.vcd.empty())
        throw ConfigError("output.fst = true needs a VCD to convert: set output.vcd (or --vcd FILE)");
    for (const auto& pr : c.output.probes)
        if (pr.x < 0 || pr.y < 0 || pr.x >= c.array.width || pr.y >= c.array.height)
            throw ConfigError(fmt::format("output.probes: probe '{}' at ({}, {}) is outside the {}x{} array", pr.name,
                                          pr.x, pr.y, c.array.width, c.array.height));
}

}  // namespace sehdr::config
