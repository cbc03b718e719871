#include "app/redistribution_command.hpp"

#include "app/output_dir.hpp"
#include "config/param_registry.hpp"

#include <fmt/core.h>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <filesystem>
#include <fstream>
#include <map>
#include <stdexcept>
#include <utility>
#include <vector>

namespace sehdr::app {

namespace fs = std::filesystem;
using config::ConfigError;

namespace {

void write_text(const fs::path& p, const std::string& text)
{
    std::ofstream f(p, std::ios::binary | std::ios::trunc);
    f << text;
    f.flush();
    if (!f) throw std::runtime_error("cannot write " + p.filename().string());
}

}  // namespace

void check_redistribution_args(const RedistributionArgs& a)
{
    // The step needs at least one node on each side in both directions.
    if (a.width < 2 || a.width > 65536)
        throw ConfigError(fmt::format("--width (array.width) = {}: must be in [2, 65536] pixels "
                                      "for the step test",
                                      a.width));
    if (a.height < 2 || a.height > 65536)
        throw ConfigError(fmt::format("--height (array.height) = {}: must be in [2, 65536] "
                                      "pixels for the step test",
                                      a.height));
    if (!std::isfinite(a.r_on_ohm) || !(a.r_on_ohm > 0.0))
        throw ConfigError(fmt::format("--r-on (switches.r_on) = {}: must be a finite value > 0 Ohm", a.r_on_ohm));
    if (!std::isfinite(a.c_a_f) || !(a.c_a_f > 0.0))
        throw ConfigError(fmt::format("--c-a (pixel.c_a) = {}: must be a finite value > 0 F", a.c_a_f));
    // The ranges of switches.r_on and pixel.c_a, and a time constant the pulse-width
    // sweep can resolve (outside it the widths print as null or absurd values).
    if (a.r_on_ohm > 1e12)
        throw ConfigError(fmt::format("--r-on (switches.r_on) = {} Ohm is out of range (0, 1e+12]", a.r_on_ohm));
    if (a.c_a_f > 1e-9) throw ConfigError(fmt::format("--c-a (pixel.c_a) = {} F is out of range (0, 1e-09]", a.c_a_f));
    const double tau = a.r_on_ohm * a.c_a_f;
    if (!(tau >= 1e-15 && tau <= 1.0))
        throw ConfigError(fmt::format("--r-on x --c-a = {} s: the time constant must lie in [1e-15, 1] s", tau));
    if (a.out_dir.empty()) throw ConfigError("--out: an output directory is required");
}

std::string redistribution_csv(const rc::RedistributionResult& r)
{
    std::string csv = "pulse_width_s,residual_rel\n";
    for (std::size_t k = 0; k < r.pulse_width_s.size(); ++k)
        csv += fmt::format("{:.10e},{:.10e}\n", r.pulse_width_s[k], r.residual_rel[k]);

    return csv;
}

std::string redistribution_json(const RedistributionArgs& a, const rc::RedistributionResult& r)
{
    using nlohmann::json;
    json j;
    j["tau_slow_s"] = r.tau_slow_s;
    j["pulse_width_s_for_residual"] = json::object();
    for (const auto& [k, v] : r.width_for_residual) j["pulse_width_s_for_residual"][k] = v;
    j["inputs"] = {{"width", a.width}, {"height", a.height}, {"r_on_ohm", a.r_on_ohm}, {"c_a_f", a.c_a_f}};
    j["width"] = a.width;
    j["height"] = a.height;
    j["r_on_ohm"] = a.r_on_ohm;
    j["c_a_f"] = a.c_a_f;
    j["rc_s"] = r.rc_s;
    j["tau_slow_over_rc"] = r.tau_slow_s / r.rc_s;
    // One ADC LSB of residual for a full-scale step: 1/(2^bits − 1).
    j["pulse_width_s_for_lsb"] = json::object();
    for (const auto& [bits, v] : r.width_for_lsb)
        j["pulse_width_s_for_lsb"][std::to_string(bits)] = {{"residual_rel", 1.0 / ((1 << bits) - 1)},
                                                            {"pulse_width_s", v}};
    // Slowest-mode estimate t ≈ τ·ln(c/ε): c = 4/π for a square array (both
    // directions equally slow), 2/π when one direction is much slower.
    const int n = std::max(a.width, a.height);
    const double c_est = (a.width == a.height) ? 4.0 / 3.141592653589793 : 2.0 / 3.141592653589793;
    j["pulse_width_s_for_residual_slowest_mode_estimate"] = json::object();
    for (const auto& [eps, key] : rc::residual_targets())
        j["pulse_width_s_for_residual_slowest_mode_estimate"][key] = r.tau_slow_s * std::log(c_est / eps);
    j["residual_monotone"] = r.residual_monotone;
    j["step"] = fmt::format("1 V on nodes with column < {} and row < {}, 0 V elsewhere, no "
                            "photocurrent; N = max(W,H) = {}",
                            a.width / 2, a.height / 2, n);
    j["method"] = "exact modal solution, separable: V = f(x,t) g(y,t) from two 1-D DCT-II "
                  "(mirror-extended DFT for odd lengths) solutions; widths bisected to 1e-12 "
                  "relative";
    j["sweep"] = {{"from_s", r.pulse_width_s.front()},
                  {"to_s", r.pulse_width_s.back()},
                  {"per_decade", 10},
                  {"points", r.pulse_width_s.size()}};

    return j.dump(2) + "\n";
}

int run_redistribution(const RedistributionArgs& a)
{
    check_redistribution_args(a);
    // Staged like `sehdr run`: checked before computing, swapped in whole, removed on failure or signal.
    OutputDir out(a.out_dir);
    const rc::RedistributionResult r = rc::compute_redistribution(a.step());
    write_text(out.path("redistribution.csv"), redistribution_csv(r));
    write_text(out.path("redistribution.json"), redistribution_json(a, r));
    out.commit();
    return 0;
}

}  // namespace sehdr::app
