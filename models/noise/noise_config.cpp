#include "noise/noise_config.hpp"

#include "config/param_registry.hpp"

#include <fmt/format.h>

#include <cmath>
#include <memory>

namespace sehdr::noise {

void register_noise_params(config::Registry& r, NoiseConfig& c)
{
    auto& n = c.noise;
    r.add_seed("noise.seed", &n.seed, 1)
        .describe("seed of every temporal noise source (each frame draws from seed + frame index)");
    r.add_real("noise.temperature", &n.temperature_k, 300.0)
        .unit("K")
        .range(0, 1000)
        .describe("die temperature: kTC noise sqrt(kT/C) and dark current (x2 per doubling_temperature)");
    r.add_bool("noise.photon_shot", &n.photon_shot, true)
        .describe("Poisson noise on the electrons the large photodiode collects (photo + dark), drawn at readout");
    r.add_bool("noise.va_shot", &n.va_shot, true)
        .describe("shot noise of the self-stopping Va node, as a per-frame buffer threshold jitter "
                  "sigma = sqrt(q (Vrst - Vth) / C_a) (an upper bound per crossing; docs)");
    r.add_bool("noise.reset_ktc", &n.reset_ktc, true)
        .describe("kTC noise sqrt(kT/C) on Vpx and Va at RST (no CDS in the prototype's 3T readout)");
    r.add_bool("noise.pulse_ktc", &n.pulse_ktc, true)
        .describe("kTC noise sqrt(kT/C_a) frozen on every Va node each time the GL_EN switches open");
    r.add_real("noise.read_sigma", &n.read_sigma_v, 0.45e-3)
        .unit("V")
        .range(0, 1)
        .describe("read noise (source follower, column amplifier, ADC input), rms at the Vpx node; "
                  "estimate 0.3-0.6 mV (docs/design.md §3)");
    r.add_real("noise.dark_current.large", &n.dark.large_a, 0.5e-15)
        .unit("A")
        .range(0, 1e-9)
        .describe("mean dark current of the large photodiode at the reference temperature; estimate "
                  "0.5 fA = 3.1e3 e-/s (about 0.5 nA/cm2 over 96 um2, a non-pinned 0.18 um n-well diode)");
    r.add_real("noise.dark_current.small", &n.dark.small_a, 0.5e-15)
        .unit("A")
        .range(0, 1e-9)
        .describe("mean dark current of the small photodiode at the reference temperature (same area "
                  "as the large one for m = 1; scale with 1/m otherwise); estimate");
    r.add_real("noise.dark_current.reference_temperature", &n.dark.reference_k, 300.0)
        .unit("K")
        .range(0, 1000)
        .open_below()
        .describe("temperature at which the dark currents above hold");
    r.add_real("noise.dark_current.doubling_temperature", &n.dark.doubling_k, 7.0)
        .unit("K")
        .range(0, 100)
        .open_below()
        .describe("dark current doubles every this many kelvin (docs/design.md §3: about 7 K)");

    auto& m = c.mismatch;
    r.add_seed("mismatch.seed", &m.seed, 7)
        .describe("seed of every fixed pattern of this area (PRNU, ratio, thresholds, DSNU, hot pixels); "
                  "C_a uses mismatch.rc_seed");
    r.add_real("mismatch.prnu", &m.prnu, 0.01)
        .range(0, 0.5)
        .describe("PRNU: relative sigma of the photo-response gain, common to both photodiodes "
                  "(typical 0.5-2 %; estimate 1 %)");
    r.add_real("mismatch.ratio_sigma", &m.ratio_sigma, 0.02)
        .range(0, 0.5)
        .describe("relative sigma of the small/large photodiode ratio (gain on I_a only; typical 1-3 %)");
    r.add_real("mismatch.threshold_sigma", &m.threshold_sigma_v, 0.010)
        .unit("V")
        .range(0, 0.5)
        .describe("sigma of the per-pixel buffer threshold offset delta_i (typical 5-25 mV; estimate 10 mV "
                  "for a minimum-size inverter in 0.18 um)");
    r.add_real("mismatch.dsnu", &m.dsnu, 0.2)
        .range(0, 10)
        .describe("DSNU: relative sigma of the per-pixel dark current (log-normal, mean kept); estimate");
    r.add_real("mismatch.hot_pixel_fraction", &m.hot_fraction, 1e-3)
        .range(0, 1)
        .describe("share of hot pixels (each photodiode drawn independently); estimate");
    r.add_real("mismatch.hot_pixel_scale", &m.hot_scale, 20.0)
        .range(0, 1e6)
        .describe("a hot pixel's dark current is multiplied by 1 + X, X exponential with this mean; estimate");

    auto& k = c.characterize;
    r.add_int("characterize.points", &k.points, 100)
        .range(50, 10000)
        .describe("illuminated points of the EMVA 1288 sweep, equally spaced from dark to overdrive x saturation "
                  "(each a temporal pair of frames)");
    r.add_int("characterize.spatial_frames", &k.spatial_frames, 16)
        .range(2, 10000)
        .describe("frames averaged for the DSNU (dark) and PRNU (50 % saturation) images");
    r.add_real("characterize.overdrive", &k.overdrive, 1.06)
        .range(1.0, 4.0)
        .open_below()
        .describe("top of the sweep relative to the analytic saturation illumination");
    r.add_real("characterize.t_int_min", &k.t_int_min_s, 1e-6)
        .unit("s")
        .range(0, 1)
        .open_below()
        .describe("shortest integration the closed loop can produce (inter-scene and non-saturation DR); "
                  "estimate: one GL_EN pulse width / buffer response");
    r.add_real("characterize.scene_mean", &k.scene_mean_a, 1.5e-12)
        .unit("A")
        .range(0, 1e-6)
        .open_below()
        .describe("mean photocurrent of the scene assumed by the one-frame DR figures (intra-scene, "
                  "non-saturation); default = scene.mean_photocurrent's default");
}

namespace {
void require(bool ok, const char* key, double v, const char* what)
{
    if (!ok) throw config::ConfigError(fmt::format("{} = {}: {}", key, v, what));
}
}  // namespace

void validate_noise(const NoiseConfig& c)
{
    const auto fin = [](double v) { return std::isfinite(v); };
    const auto& n = c.noise;
    require(fin(n.temperature_k) && n.temperature_k >= 0, "noise.temperature", n.temperature_k,
            "must be >= 0 K (absolute temperature)");
    require(fin(n.read_sigma_v) && n.read_sigma_v >= 0, "noise.read_sigma", n.read_sigma_v, "must be >= 0 V");
    require(fin(n.dark.large_a) && n.dark.large_a >= 0, "noise.dark_current.large", n.dark.large_a, "must be >= 0 A");
    require(fin(n.dark.small_a) && n.dark.small_a >= 0, "noise.dark_current.small", n.dark.small_a, "must be >= 0 A");
    require(fin(n.dark.reference_k) && n.dark.reference_k > 0, "noise.dark_current.reference_temperature",
            n.dark.reference_k, "must be > 0 K");
    require(fin(n.dark.doubling_k) && n.dark.doubling_k > 0, "noise.dark_current.doubling_temperature",
            n.dark.doubling_k, "must be > 0 K");
    const auto& m = c.mismatch;
    require(fin(m.prnu) && m.prnu >= 0, "mismatch.prnu", m.prnu, "must be >= 0");
    require(fin(m.ratio_sigma) && m.ratio_sigma >= 0, "mismatch.ratio_sigma", m.ratio_sigma, "must be >= 0");
    require(fin(m.threshold_sigma_v) && m.threshold_sigma_v >= 0, "mismatch.threshold_sigma", m.threshold_sigma_v,
            "must be >= 0 V");
    require(fin(m.dsnu) && m.dsnu >= 0, "mismatch.dsnu", m.dsnu, "must be >= 0");
    require(fin(m.hot_fraction) && m.hot_fraction >= 0 && m.hot_fraction <= 1, "mismatch.hot_pixel_fraction",
            m.hot_fraction, "must be in [0, 1]");
    require(fin(m.hot_scale) && m.hot_scale >= 0, "mismatch.hot_pixel_scale", m.hot_scale, "must be >= 0");
    const auto& k = c.characterize;
    require(k.points >= 50, "characterize.points", k.points, "EMVA 1288 asks for at least 50 points");
    require(k.spatial_frames >= 2, "characterize.spatial_frames", k.spatial_frames, "must be >= 2");
    require(fin(k.overdrive) && k.overdrive > 1, "characterize.overdrive", k.overdrive,
            "must be > 1 (the sweep must pass saturation)");
    require(fin(k.t_int_min_s) && k.t_int_min_s > 0, "characterize.t_int_min", k.t_int_min_s, "must be > 0 s");
    require(fin(k.scene_mean_a) && k.scene_mean_a > 0, "characterize.scene_mean", k.scene_mean_a, "must be > 0 A");
}

double dark_current_at(double i_ref_a, const DarkCurrentConfig& d, double temperature_k)
{
    return i_ref_a * std::exp2((temperature_k - d.reference_k) / d.doubling_k);
}

}  // namespace sehdr::noise
