// builtin:step_wedge, gradient, lognormal, bimodal and the name dispatch.
#include "stimuli/builtin_scenes.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

#include "config/param_registry.hpp"
#include "stimuli/noise.hpp"
#include "stimuli/scene_variants.hpp"

namespace sehdr::stimuli {

const std::vector<std::string>& builtin_names()
{
    static const std::vector<std::string> names = config::name_list<BuiltinScene>();
    return names;
}

bool is_builtin(const std::string& file, std::string* name)
{
    static const std::string prefix = "builtin:";
    if (file.compare(0, prefix.size(), prefix) != 0) return false;
    if (name) *name = file.substr(prefix.size());
    return true;
}

cv::Mat_<double> step_wedge_scene(int width, int height, int steps, double span_db)
{
    // Patch k (left to right) = peak · 10^(span/20 · (k/(steps-1) − 1)): exact
    // ratios of span/(steps-1) dB between neighbours, span dB end to end.
    // Patch edges at floor(k·width/steps), so every patch is 1 px wide or more.
    cv::Mat_<double> out(height, width);
    for (int x = 0; x < width; ++x) {
        const int k = std::min(steps - 1, static_cast<int>(static_cast<long long>(x) * steps / width));
        const double level = kSyntheticPeak_cd_m2 * std::pow(10.0, span_db / 20.0 * (double(k) / (steps - 1) - 1.0));
        for (int y = 0; y < height; ++y) out(y, x) = level;
    }
    return out;
}

cv::Mat_<double> gradient_scene(int width, int height, double span_db)
{
    // Logarithmic ramp left (dim) to right (peak): column x = peak ·
    // 10^(−span/20 · (W−1−x)/(W−1)), exactly span dB from first to last column.
    cv::Mat_<double> out(height, width);
    for (int x = 0; x < width; ++x) {
        const double t = width > 1 ? double(width - 1 - x) / (width - 1) : 0.0;
        const double level = kSyntheticPeak_cd_m2 * std::pow(10.0, -span_db / 20.0 * t);
        for (int y = 0; y < height; ++y) out(y, x) = level;
    }
    return out;
}

cv::Mat_<double> lognormal_scene(int width, int height, std::uint64_t seed, double log_sigma, double correlation_px)
{
    // ln(value) is a correlated Gaussian field, standardised over the plane, so
    // the std dev of ln(value) is exactly log_sigma and the median is peak/10^3
    // (the geometric mean; 60 dB below the synthetic peak).
    cv::Mat_<double> g = noise::gaussian_field(width, height, seed, 101, correlation_px);
    const double median = kSyntheticPeak_cd_m2 * 1e-3;
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) g(y, x) = median * std::exp(log_sigma * g(y, x));
    return g;
}

cv::Mat_<double> bimodal_scene(int width, int height, std::uint64_t seed, double ratio_db, double bright_fraction,
                               double texture_sigma, double correlation_px)
{
    // Blobs: a smooth field thresholded at its (1 − bright_fraction) quantile,
    // so the bright area is the requested fraction to within one pixel (ties
    // have probability zero).  Each mode carries log-normal texture.
    const cv::Mat_<double> shape = noise::gaussian_field(width, height, seed, 201, std::max(4.0, 8.0 * correlation_px));
    const cv::Mat_<double> texture = noise::gaussian_field(width, height, seed, 202, correlation_px);
    std::vector<double> sorted(shape.begin(), shape.end());
    const std::size_t n = sorted.size();
    const auto n_bright = static_cast<std::size_t>(std::llround(bright_fraction * double(n)));
    double threshold = std::numeric_limits<double>::infinity();
    if (n_bright > 0) {
        std::nth_element(sorted.begin(), sorted.begin() + (n - n_bright), sorted.end());
        threshold = sorted[n - n_bright];
    }
    const double bright = kSyntheticPeak_cd_m2 * std::exp(-2.0 * texture_sigma);
    const double dark = bright * std::pow(10.0, -ratio_db / 20.0);
    cv::Mat_<double> out(height, width);
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x)
            out(y, x) = (shape(y, x) >= threshold ? bright : dark) * std::exp(texture_sigma * texture(y, x));
    return out;
}

namespace {
[[noreturn]] void bad(const std::string& key, const std::string& value, const std::string& why)
{
    throw config::ConfigError(fmt::format("{} = {}: {}", key, value, why));
}
}  // namespace

cv::Mat_<double> make_builtin(const std::string& name, int width, int height, std::uint64_t seed,
                              const BuiltinParams& p)
{
    if (width < 1 || height < 1)
        throw config::ConfigError(
            fmt::format("scene.file = builtin:{}: array size {}x{} is empty", name, width, height));
    BuiltinScene scene{};
    if (!from_name(name, scene))
        throw config::ConfigError(fmt::format("scene.file = builtin:{}: unknown builtin scene (known: {})", name,
                                              name_list_text<BuiltinScene>()));
    const auto finite_pos = [](double v) { return std::isfinite(v) && v > 0.0; };
    switch (scene) {
    case BuiltinScene::room: return room_scene(width, height, seed);
    case BuiltinScene::step_wedge:
        if (p.steps < 2 || p.steps > width)
            bad("scene.builtin.steps", std::to_string(p.steps),
                fmt::format("step_wedge needs 2 to array.width ({}) patches", width));
        if (!finite_pos(p.span_db)) bad("scene.builtin.span_db", fmt::format("{}", p.span_db), "must be > 0");
        return step_wedge_scene(width, height, p.steps, p.span_db);
    case BuiltinScene::gradient:
        if (!finite_pos(p.span_db)) bad("scene.builtin.span_db", fmt::format("{}", p.span_db), "must be > 0");
        return gradient_scene(width, height, p.span_db);
    case BuiltinScene::lognormal:
        if (!finite_pos(p.log_sigma)) bad("scene.builtin.log_sigma", fmt::format("{}", p.log_sigma), "must be > 0");
        if (!(p.correlation_px >= 0.0))
            bad("scene.builtin.correlation", fmt::format("{}", p.correlation_px), "must be >= 0");
        return lognormal_scene(width, height, seed, p.log_sigma, p.correlation_px);
    case BuiltinScene::bimodal:
        if (!finite_pos(p.span_db)) bad("scene.builtin.span_db", fmt::format("{}", p.span_db), "must be > 0");
        if (!(p.bright_fraction > 0.0 && p.bright_fraction < 1.0))
            bad("scene.builtin.bright_fraction", fmt::format("{}", p.bright_fraction), "must be in (0, 1)");
        if (!(p.texture_sigma >= 0.0)) bad("scene.builtin.texture", fmt::format("{}", p.texture_sigma), "must be >= 0");
        if (!(p.correlation_px >= 0.0))
            bad("scene.builtin.correlation", fmt::format("{}", p.correlation_px), "must be >= 0");
        return bimodal_scene(width, height, seed, p.span_db, p.bright_fraction, p.texture_sigma, p.correlation_px);
    }
    throw std::logic_error("make_builtin: a BuiltinScene without a generator");
}

namespace {
BuiltinMemo& memo()
{
    static BuiltinMemo m;
    return m;
}
}  // namespace

void set_builtin_memo(BuiltinMemo m) { memo() = std::move(m); }

cv::Mat_<double> make_builtin_memoized(const std::string& name, int width, int height, std::uint64_t seed,
                                       const BuiltinParams& p)
{
    if (!memo()) return make_builtin(name, width, height, seed, p);
    // Every input, values as exact hexadecimal floats.  A key is only ever
    // stored after make_builtin accepted these parameters.
    const std::string key =
        fmt::format("builtin:{} {}x{} seed={} span_db={:a} steps={} log_sigma={:a} correlation_px={:a} "
                    "bright_fraction={:a} texture_sigma={:a}",
                    name, width, height, seed, p.span_db, p.steps, p.log_sigma, p.correlation_px, p.bright_fraction,
                    p.texture_sigma);
    static_assert(sizeof(BuiltinParams) == 6 * sizeof(double), "a new BuiltinParams field belongs in the memo key");
    return memo()(key, width, height, [&] { return make_builtin(name, width, height, seed, p); });
}

}  // namespace sehdr::stimuli
