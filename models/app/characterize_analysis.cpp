#include "app/characterize_analysis.hpp"

#include "config/param_registry.hpp"
#include "config/sim_config.hpp"
#include "kernels/adc.hpp"
#include "kernels/derived_params.hpp"
#include "noise/emva_analysis.hpp"
#include "noise/emva_quantization.hpp"
#include "noise/noise_config.hpp"
#include "stimuli/scene_config.hpp"
#include "tuner/tuner_config.hpp"
#include "tuner/tuner_variants.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <stdexcept>
#include <utility>

namespace fs = std::filesystem;
using nlohmann::json;

namespace sehdr::app {

using noise::dark_current_at;
using noise::kBoltzmann_J_per_K;
using noise::kElementaryCharge_C;
namespace emva = noise::emva;

namespace {

// Histogram of a non-uniformity image for the EMVA 1288 DSNU / PRNU plots:
// bins as wide as the image's resolution (an average of L integer codes moves
// in steps of 1/L DN), centred on its values, at most 256 of them.
json histogram_json(const cv::Mat& values, double resolution, const char* unit)
{
    double lo = 0, hi = 0;
    cv::minMaxLoc(values, &lo, &hi);
    if (!std::isfinite(lo) || !std::isfinite(hi))  // no signal at the 50 % level: nothing to bin
        return {{"unit", unit}, {"bin_width", 0.0}, {"first_bin_centre", 0.0}, {"counts", json::array()}};
    double w = resolution > 0 && std::isfinite(resolution) ? resolution : 1.0;
    const double span = hi - lo;
    if (span / w + 1 > 256) w *= std::ceil((span / w + 1) / 256.0);
    const double first = std::floor(lo / w + 0.5) * w;  // centre of the first bin
    const std::size_t n = std::size_t(std::floor((hi - first) / w + 0.5)) + 1;
    std::vector<long long> counts(n, 0);
    for (auto it = values.begin<double>(); it != values.end<double>(); ++it) {
        if (!std::isfinite(*it)) continue;
        const long long b = std::llround((*it - first) / w);
        counts[std::size_t(std::clamp<long long>(b, 0, (long long)n - 1))]++;
    }
    return {{"unit", unit}, {"bin_width", w}, {"first_bin_centre", first}, {"counts", counts}};
}

// One-frame tone curve for identical pixels at scene-mean slew (no clipping
// of the mean): intervals Δ_k and headrooms D_k = max(V̄_k - Vth, 0).
struct Intervals {
    std::vector<double> delta, headroom;
};
Intervals intervals_for(double t_adj, double t_max, double v_reset, double vth, double va_floor, double mean_slew)
{
    Intervals iv;
    if (t_adj <= 0) {  // GL_EN high all frame: one interval ending at the global crossing
        iv.delta.push_back(t_max);
        iv.headroom.push_back(std::max(v_reset - vth, 0.0));
        return iv;  // a common node: every pixel stops at t_g = D/ā (handled by the caller)
    }
    double v = v_reset, t = 0;
    while (t < t_max) {
        const double d = std::min(t_adj, t_max - t);
        iv.delta.push_back(d);
        iv.headroom.push_back(std::max(v - vth, 0.0));
        v = std::max(v - mean_slew * d, va_floor);
        t += t_adj;
    }
    return iv;
}

}  // namespace

double CharacterizationPlan::photons(double i_a) const { return i_a * t_exp_s / (kElementaryCharge_C * eta_analytic); }

CharacterizationPlan plan_characterization(const FullConfig& cfg_in)
{
    CharacterizationPlan plan;
    plan.cfg = cfg_in;
    FullConfig& cfg = plan.cfg;
    cfg.tuner.policy = tuner::PolicyKind::fixed;
    cfg.core.sequencer.t_adj_s = 0.0;
    // Out of reset in linear test mode: frame 0 latches it, and the host's
    // start-up read-modify-write of CTRL over the link keeps it.
    cfg.core.sequencer.linear_test_mode = true;
    cfg.core.output.vcd.clear();
    cfg.core.output.probes.clear();
    validate_all(cfg);
    const auto& core = cfg.core;
    const auto& kc = cfg.noise.characterize;
    const double e = kElementaryCharge_C;
    const kernels::DerivedParams derived = config::derive(core);  // the ADC mapping the chip uses
    kernels::AdcParams& adc = plan.adc;
    adc = derived.adc;
    const double lsb = adc.lsb_v();
    const int top = adc.top_code();
    const double t_exp = core.sequencer.t_max_s + core.buffers.delay_s;
    const double c_px = core.pixel.c_px_f;
    const auto& rad = cfg.scene.radiometry;
    const double eta_analytic = rad.quantum_efficiency * rad.fill_factor;

    // Analytic figures of the linear mode.
    const double K_analytic = (e / c_px) / lsb;  // DN per electron
    const double drop_top_v = std::min((top - 0.5) * lsb - (adc.v_dark_v - core.pixel.v_reset_v),
                                       core.pixel.v_reset_v - core.pixel.vpx_floor_v);
    const double dark_a =
        core.effects.noise_enabled
            ? dark_current_at(cfg.noise.noise.dark.large_a, cfg.noise.noise.dark, cfg.noise.noise.temperature_k)
            : 0.0;
    const double sat_light_e = drop_top_v * c_px / e - dark_a * t_exp / e;
    if (!(sat_light_e > 0))
        throw config::ConfigError(
            fmt::format("adc.v_dark = {} V / adc.v_sat = {} V: the dark level already reaches the top code",
                        adc.v_dark_v, adc.v_sat_v));
    const double i_sat_light = sat_light_e * e / t_exp;

    // Frame plan: L dark, P pairs from dark to overdrive x saturation, L at 50 %.
    const int L = kc.spatial_frames, P = kc.points;
    std::vector<double> levels(std::size_t(std::max(L, 0)), 0.0);
    std::vector<double> point_i;
    for (int k = 1; k <= P; ++k) {
        const double I = i_sat_light * kc.overdrive * double(k) / double(P);
        point_i.push_back(I);
        levels.push_back(I);
        levels.push_back(I);
    }
    const double i50 = 0.5 * i_sat_light;
    for (int i = 0; i < L; ++i) levels.push_back(i50);

    plan.t_exp_s = t_exp;
    plan.K_analytic = K_analytic;
    plan.eta_analytic = eta_analytic;
    plan.drop_top_v = drop_top_v;
    plan.dark_a = dark_a;
    plan.sat_light_e = sat_light_e;
    plan.dark_frames = L;
    plan.points = P;
    plan.levels_a = std::move(levels);
    plan.point_a = std::move(point_i);
    plan.i50_a = i50;
    return plan;
}

Characterization analyse_characterization(const CharacterizationPlan& plan, const std::vector<cv::Mat>& codes)
{
    if (int(codes.size()) != plan.frames())
        throw std::invalid_argument(
            fmt::format("characterize: {} code images for a plan of {} frames", codes.size(), plan.frames()));
    const FullConfig& cfg = plan.cfg;
    const auto& core = cfg.core;
    const auto& kc = cfg.noise.characterize;
    const int W = core.array.width, H = core.array.height;
    const double e = kElementaryCharge_C;
    const kernels::AdcParams& adc = plan.adc;
    const double t_exp = plan.t_exp_s;
    const double c_px = core.pixel.c_px_f;
    const double eta_analytic = plan.eta_analytic, K_analytic = plan.K_analytic;
    const double drop_top_v = plan.drop_top_v, dark_a = plan.dark_a, sat_light_e = plan.sat_light_e;
    const int L = plan.dark_frames, P = plan.points;
    const std::vector<double>& point_i = plan.point_a;

    // ---- EMVA 1288 analysis: the standard's figures, computed its way ----
    emva::Series series;
    series.dark = emva::pair_stats(codes[0], codes[1]);
    for (int k = 0; k < P; ++k) {
        series.photons.push_back(point_i[std::size_t(k)] * t_exp / (e * eta_analytic));
        series.bright.push_back(emva::pair_stats(codes[std::size_t(L) + 2 * std::size_t(k)],
                                                 codes[std::size_t(L) + 2 * std::size_t(k) + 1]));
    }
    const std::vector<cv::Mat> dark_series(codes.begin(), codes.begin() + L);
    const std::vector<cv::Mat> s50(codes.end() - L, codes.end());
    series.spatial_dark = emva::spatial_stats(dark_series);
    series.spatial_bright = emva::spatial_stats(s50);
    const emva::LinearResult std1288 = emva::evaluate(series);
    const emva::QuantizedFit qfit = emva::fit_quantized_ptc(series, std1288);
    const double K = std1288.K_dn_per_e, eta = std1288.eta;
    const double sat_e = std1288.u_e_sat, mu_e_min = std1288.u_e_min;
    const double mu_dark = series.dark.mean_dn, var_dark = series.dark.var_dn2;
    const double dark_noise_e = std1288.sigma_d_e;
    std::vector<double> mu_p = series.photons, mu_y, var_y;
    for (const auto& b : series.bright) mu_y.push_back(b.mean_dn), var_y.push_back(b.var_dn2);

    // ---- HDR dynamic ranges (one model, three definitions) ----
    const auto& px = core.pixel;
    const kernels::DerivedParams derived = config::derive(core);
    const double vth = derived.vth_uniform_v;   // Vmid + offset, as the buffers use it
    const double d0 = px.v_reset_v - vth;       // Va headroom after RST
    const double r = c_px / (px.m * px.c_a_f);  // a/b: Va slew per Vpx slew
    const double swing = drop_top_v;            // Vpx drop to the top code
    const double t_min = kc.t_int_min_s + core.buffers.delay_s;
    const double t_max = core.sequencer.t_max_s;
    const double floor_e = mu_e_min;  // SNR = 1 (EMVA threshold, electrons)
    // Inter-scene: uniform scenes the loop brings to mid-range, from the
    // darkest detected at T_max to the brightest whose mean crosses Vth at t_min.
    const double i_hi_inter = px.m * px.c_a_f * d0 / t_min;
    const double i_lo_inter = e * floor_e / t_max;
    const double dr_inter = 20 * std::log10(i_hi_inter / i_lo_inter);
    const double dr_inter_fit = 20 * std::log10(t_max / t_min);
    // One frame at scene mean Ī, over T_adj = 0, k·ΔT_adj (< T_max) and no pulse.
    const double abar = kc.scene_mean_a / (px.m * px.c_a_f);
    std::vector<double> tadjs{0.0};
    const double dta = cfg.tuner.delta_t_adj_s > 0 ? cfg.tuner.delta_t_adj_s : 800e-6;
    for (double t = dta; t < t_max; t += dta) tadjs.push_back(t);
    tadjs.push_back(t_max);
    json per_tadj = json::array();
    double best_intra = -1e9, best_intra_t = 0, best_ns = -1e9, best_ns_t = 0;
    for (double ta : tadjs) {
        double b_lo, b_hi, b_ns;
        if (ta <= 0) {
            // Global: every pixel integrates until the common node crosses, t_g.
            const double tg = std::clamp(d0 / abar, t_min, t_max);
            b_lo = e * floor_e / (c_px * tg);
            b_hi = swing / tg;  // linear up to saturation
            b_ns = b_hi;
        } else {
            const Intervals iv = intervals_for(ta, t_max, px.v_reset_v, vth, px.va_floor_v, abar);
            double tdark = 0, knee = 0, flat = 0;
            int active = 0;
            for (std::size_t k = 0; k < iv.delta.size(); ++k)
                if (iv.headroom[k] > 0) {
                    tdark += iv.delta[k];
                    knee = std::max(knee, iv.headroom[k] / (r * iv.delta[k]));
                    flat += iv.headroom[k] / r;
                    ++active;
                }
            b_lo = e * floor_e / (c_px * tdark);
            // F(b) = sum min(b Δ_k, D_k / r): increasing up to the highest knee.
            auto F = [&](double b, double tm) {
                double s = 0;
                for (std::size_t k = 0; k < iv.delta.size(); ++k)
                    if (iv.headroom[k] > 0) s += std::min(b * iv.delta[k], std::max(iv.headroom[k] / r, b * tm));
                return s;
            };
            auto solve = [&](double tm) {  // F(b) = swing by bisection in log b
                double lo = b_lo, hi = b_lo;
                for (int i = 0; i < 200 && F(hi, tm) < swing; ++i) hi *= 2;
                if (F(hi, tm) < swing) return std::numeric_limits<double>::infinity();
                for (int i = 0; i < 200; ++i) {
                    const double mid = std::sqrt(lo * hi);
                    (F(mid, tm) < swing ? lo : hi) = mid;
                }
                return lo;
            };
            b_hi = flat < swing ? knee : std::min(knee, solve(0.0));
            b_ns = solve(t_min);
            (void)active;
        }
        const double dri = 20 * std::log10(b_hi / b_lo), drn = 20 * std::log10(b_ns / b_lo);
        per_tadj.push_back({{"t_adj_s", ta}, {"dr_intra_scene_db", dri}, {"dr_non_saturation_db", drn}});
        if (dri > best_intra) best_intra = dri, best_intra_t = ta;
        if (drn > best_ns) best_ns = drn, best_ns_t = ta;
    }
    const double target = std::pow(10.0, 102.0 / 20.0);
    const double t_min_for_102_inter = px.m * px.c_a_f * d0 / (i_lo_inter * target);
    const double floor_for_102_emva_e = sat_e / target;

    Characterization out;
    out.K_dn_per_e = K;
    out.K_analytic = K_analytic;
    out.saturation_e = sat_e;
    out.saturation_analytic_e = sat_light_e;
    out.eta = eta;
    out.eta_analytic = eta_analytic;
    out.dark_noise_e = dark_noise_e;
    out.dark_noise_quantization_limited = std1288.quantization_limited;
    out.K_quantization_corrected = qfit.K_dn_per_e;
    out.dark_noise_quantization_corrected_e = qfit.sigma_d_e;
    json& j = out.json;
    j["standard"] = "EMVA 1288 Release 4.0 (linear model), photon transfer with illumination variation";
    j["operating_point"] = {{"mode", "linear test mode (CTRL.LINEAR_TEST_MODE: buffers forced on)"},
                            {"exposure_s", t_exp},
                            {"width", W},
                            {"height", H},
                            {"bits", adc.bits},
                            {"noise_enabled", core.effects.noise_enabled},
                            {"mismatch_enabled", core.effects.mismatch_enabled},
                            {"temperature_k", cfg.noise.noise.temperature_k}};
    // The standard's figures, computed as EMVA 1288 Release 4.0 and its
    // reference implementation compute them (emva_analysis.hpp).
    j["system_gain_K_dn_per_e"] = K;
    j["conversion_gain_uv_per_e"] = 1e6 * e / c_px;
    j["quantum_efficiency_eta"] = eta;
    j["responsivity_dn_per_photon"] = std1288.R_dn_per_photon;
    j["temporal_dark_noise_e"] = dark_noise_e;
    j["temporal_dark_noise_dn"] = std1288.sigma_y_dark_dn;
    j["temporal_dark_noise_measured_dn"] = std::sqrt(std::max(var_dark, 0.0));
    j["temporal_dark_noise_quantization_limited"] = std1288.quantization_limited;
    j["absolute_sensitivity_threshold_e"] = mu_e_min;
    j["absolute_sensitivity_threshold_photons"] = std1288.u_p_min;
    j["saturation_capacity_e"] = sat_e;
    j["saturation_capacity_photons"] = std1288.u_p_sat;
    j["snr_max"] = std1288.snr_max;
    j["snr_max_db"] = std1288.snr_max_db;
    j["dynamic_range_db"] = std1288.dr_db;
    j["dsnu_e"] = std1288.dsnu_e;  // null when the spatial dark variance is negative
    j["dsnu_dn"] = std1288.dsnu_dn;
    j["prnu_percent"] = std1288.prnu_percent;
    j["linearity_error_percent"] = std1288.linearity_error_percent;
    j["linearity_error_min_percent"] = std1288.linearity_error_min_percent;
    j["linearity_error_max_percent"] = std1288.linearity_error_max_percent;
    j["dark_signal_dn"] = mu_dark;
    // The project's own estimates, beyond the linear model's quantization
    // treatment (emva_quantization.hpp); never mixed with the keys above.
    {
        const double kq = qfit.K_dn_per_e, eta_q = std1288.R_dn_per_photon / kq;
        const double sat_q = eta_q * std1288.u_p_sat;
        const double emin_q = 0.5 + std::sqrt((qfit.sigma0_dn2 + emva::kQuantizationVariance_dn2) / (kq * kq) + 0.25);
        j["beyond_standard"] = {
            {"converged", qfit.ok},
            {"system_gain_K_quantization_corrected_dn_per_e", kq},
            {"temporal_dark_noise_quantization_corrected_e", qfit.sigma_d_e},
            {"temporal_dark_noise_quantization_corrected_dn", std::sqrt(qfit.sigma0_dn2)},
            {"quantum_efficiency_quantization_corrected_eta", eta_q},
            {"saturation_capacity_quantization_corrected_e", sat_q},
            {"absolute_sensitivity_threshold_quantization_corrected_e", emin_q},
            {"dynamic_range_quantization_corrected_db", 20 * std::log10(sat_q / emin_q)},
            {"dark_level_dn", qfit.dark_level_dn},
            {"dark_level_spread_dn", std::sqrt(qfit.dsnu_dn2)},
            {"fit_points", qfit.points},
            {"fit_rms_relative_residual", qfit.rms_relative_residual},
            {"method", "means and pair variances of the dark pair and of the points of the standard's K fit, "
                       "fitted with the exact moments of a rounded Gaussian (temporal variance sigma0^2 + K x, level "
                       "mu_d + x with x = R mu_p, levels spread over the pixels by s_d and the standard's PRNU) "
                       "instead of 'variance - 1/12 DN^2' and the 0.24 DN^2 floor; saturation at the standard's "
                       "point, responsivity the standard's"}};
    }
    {
        const auto& nz = cfg.noise.noise;
        const double ktc_e = nz.reset_ktc ? std::sqrt(kBoltzmann_J_per_K * nz.temperature_k * c_px) / e : 0.0;
        const double read_e = nz.read_sigma_v * c_px / e;
        const double dark_shot_e2 = nz.photon_shot ? dark_a * t_exp / e : 0.0;
        const double dn_e =
            core.effects.noise_enabled ? std::sqrt(ktc_e * ktc_e + read_e * read_e + dark_shot_e2) : 0.0;
        out.dark_noise_analytic_e = dn_e;
        j["analytic"] = {{"system_gain_K_dn_per_e", K_analytic},
                         {"saturation_capacity_e", sat_light_e},
                         {"quantum_efficiency_eta", eta_analytic},
                         {"temporal_dark_noise_e", dn_e},
                         {"note", "K = (q/C_px)/LSB; saturation = light electrons that bring the mean Vpx to the top "
                                  "code's lower edge (top - 1/2 LSB) at the exposure; eta = QE x fill factor; dark "
                                  "noise = reset kTC on C_px + read noise + shot noise of the mean dark current "
                                  "(mismatch-free)"}};
    }
    j["dr_inter_scene_db"] = dr_inter;
    j["dr_intra_scene_db"] = best_intra;
    j["dr_non_saturation_db"] = best_ns;
    j["hdr"] = {{"t_int_min_s", t_min},
                {"t_max_s", t_max},
                {"noise_floor_e", floor_e},
                {"scene_mean_a", kc.scene_mean_a},
                {"inter_scene",
                 {{"i_max_a", i_hi_inter},
                  {"i_min_a", i_lo_inter},
                  {"fit_only_db", dr_inter_fit},
                  {"definition", "brightest uniform scene whose mean crosses Vth after t_int_min over the "
                                 "darkest detected (SNR = 1) with T_max"}}},
                {"intra_scene",
                 {{"best_t_adj_s", best_intra_t},
                  {"definition", "one frame at scene_mean: highest knee of the tone curve (above it the output "
                                 "is flat) or saturation, over the SNR = 1 floor of a dark pixel"}}},
                {"non_saturation",
                 {{"best_t_adj_s", best_ns_t},
                  {"definition", "one frame at scene_mean: brightest pixel that stays below the top code when "
                                 "every self-stopped interval lasts at least t_int_min, over the same floor"}}},
                {"per_t_adj", per_tadj},
                {"reproduce_102_db",
                 {{"inter_scene_t_int_min_s", t_min_for_102_inter}, {"emva_noise_floor_e", floor_for_102_emva_e}}}};
    json pts = json::array();
    for (int k = 0; k < P; ++k)
        pts.push_back({{"photons", mu_p[std::size_t(k)]},
                       {"mean_dn", mu_y[std::size_t(k)]},
                       {"var_dn2", var_y[std::size_t(k)]},
                       {"var_quantized_model_dn2", emva::fitted_variance(qfit, mu_p[std::size_t(k)])}});
    j["points"] = pts;
    j["dark"] = {
        {"mean_dn", mu_dark}, {"var_dn2", var_dark}, {"var_quantized_model_dn2", emva::fitted_variance(qfit, 0.0)}};
    {
        // Non-uniformity histograms (EMVA 1288 section 8): the L-frame average
        // images, dark minus its mean (DN) and the 50 % response relative to
        // its mean (%).
        const auto& sd = series.spatial_dark;
        const auto& sb = series.spatial_bright;
        const cv::Mat dsnu_img = sd.average - sd.mean_dn;
        const double dmu = sb.mean_dn - sd.mean_dn;
        const cv::Mat prnu_img = (sb.average - sd.average) * (100.0 / dmu) - 100.0;
        j["histograms"] = {{"dsnu", histogram_json(dsnu_img, 1.0 / sd.frames, "DN")},
                           {"prnu", histogram_json(prnu_img, 100.0 / (sb.frames * dmu), "%")},
                           {"frames_averaged", sd.frames}};
    }
    j["fits"] = {{"ptc_slope", K},
                 {"ptc_offset", 0.0},
                 {"resp_slope", std1288.R_dn_per_photon},
                 {"resp_offset", 0.0},
                 {"saturation_index", std1288.index_saturation},
                 {"fit_max_index", std1288.index_fit_max},
                 {"linearity_min_index", std1288.index_linearity_min},
                 {"linearity_max_index", std1288.index_linearity_max},
                 {"linearity_slope", std1288.linearity_slope},
                 {"linearity_offset", std1288.linearity_offset}};

    return out;
}

std::string summary_text(const Characterization& c, const fs::path& out_dir)
{
    const json& j = c.json;
    const auto& bs = j["beyond_standard"];
    std::string dark;
    if (c.dark_noise_quantization_limited)
        dark = fmt::format("<= {:.3g} e- (EMVA value: quantization-limited, sigma_y.dark {:.2f} DN < 0.49 DN, an upper "
                           "limit); quantization-corrected estimate {:.3g} e-",
                           c.dark_noise_e, j["temporal_dark_noise_measured_dn"].get<double>(),
                           c.dark_noise_quantization_corrected_e);
    else
        dark = fmt::format("{:.3g} e- (quantization-corrected {:.3g} e-)", c.dark_noise_e,
                           c.dark_noise_quantization_corrected_e);
    auto num = [&](const char* k) { return j[k].is_number() ? fmt::format("{:.3g}", j[k].get<double>()) : "n/a"; };
    return fmt::format(
        "sehdr characterize: EMVA 1288 Release 4.0, linear test mode, exposure {:.4g} s\n"
        "  system gain K         {:.4g} DN/e-  (quantization-corrected {:.4g}, analytic {:.4g})\n"
        "  quantum efficiency    {:.3f}\n"
        "  temporal dark noise   {}\n"
        "  saturation capacity   {:.4g} e-  (analytic {:.4g})\n"
        "  dynamic range         {:.1f} dB  (quantization-corrected {:.1f} dB)\n"
        "  DSNU / PRNU           {} e- / {} %\n"
        "  HDR dynamic range     inter-scene {:.1f} dB, intra-scene {:.1f} dB, non-saturation {:.1f} dB\n"
        "  outputs in {}\n",
        j["operating_point"]["exposure_s"].get<double>(), c.K_dn_per_e, c.K_quantization_corrected, c.K_analytic, c.eta,
        dark, c.saturation_e, c.saturation_analytic_e, j["dynamic_range_db"].get<double>(),
        bs["dynamic_range_quantization_corrected_db"].get<double>(), num("dsnu_e"), num("prnu_percent"),
        j["dr_inter_scene_db"].get<double>(), j["dr_intra_scene_db"].get<double>(),
        j["dr_non_saturation_db"].get<double>(), out_dir.string());
}

}  // namespace sehdr::app
