// make_stimulus: validation, up-front loading, and the per-frame source.
#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "config/param_registry.hpp"
#include "stimuli/builtin_scenes.hpp"
#include "stimuli/fit.hpp"
#include "stimuli/flicker.hpp"
#include "stimuli/image_header.hpp"
#include "stimuli/radiometry.hpp"
#include "stimuli/scene_file.hpp"
#include "stimuli/sequence_eval.hpp"
#include "stimuli/stimulus.hpp"

namespace sehdr::stimuli {

namespace {

using config::ConfigError;

[[noreturn]] void fail(const std::string& msg) { throw ConfigError(msg); }

void validate_scalars(const SceneConfig& c, int width, int height)
{
    if (width < 1 || height < 1) fail(fmt::format("array size {}x{}: width and height must be >= 1", width, height));
    if (c.file.empty()) fail("scene.file is empty: give a path or builtin:NAME");
    if (!in_table(c.units))
        fail(fmt::format("scene.units = #{}: not one of {}", int(c.units), name_list_text<SceneUnits>()));
    if (!in_table(c.fit)) fail(fmt::format("scene.fit = #{}: not one of {}", int(c.fit), name_list_text<SceneFit>()));
    if (!(c.mean_photocurrent_a > 0.0 && std::isfinite(c.mean_photocurrent_a)))
        fail(fmt::format("scene.mean_photocurrent = {}: must be > 0 (A)", c.mean_photocurrent_a));
    if (!(c.scale > 0.0 && std::isfinite(c.scale))) fail(fmt::format("scene.scale = {}: must be > 0", c.scale));
    if (c.crop_x < 0) fail(fmt::format("scene.crop_x = {}: must be >= 0", c.crop_x));
    if (c.crop_y < 0) fail(fmt::format("scene.crop_y = {}: must be >= 0", c.crop_y));
    if (!(c.sequence.frame_period_s >= 0.0 && std::isfinite(c.sequence.frame_period_s)))
        fail(fmt::format("sequence.frame_period = {}: must be >= 0 (s; 0 = t_max)", c.sequence.frame_period_s));
    if (!in_table(c.sequence.after_end))
        fail(fmt::format("sequence.after_end = #{}: not one of {}", int(c.sequence.after_end),
                         name_list_text<AfterEnd>()));
    validate_radiometry(c.radiometry);
    validate_flicker(c.sequence.flicker);
}

// Places a decoded scene on the array according to scene.fit (or keeps it
// whole when panning).  `what` names the source in errors.
cv::Mat_<double> place(const cv::Mat_<double>& scene, const SceneConfig& c, int width, int height,
                       const std::string& what)
{
    if (c.sequence.pan.enabled) {
        if (c.fit != SceneFit::crop)
            fail(fmt::format("sequence.pan ({}) needs scene.fit = crop (is {}): the window moves over the scene at its "
                             "native size",
                             c.sequence.pan.origin, name(c.fit)));
        const Pan& p = c.sequence.pan;
        for (auto [x, y, end] : {std::tuple{p.x0, p.y0, "from"}, std::tuple{p.x1, p.y1, "to"}})
            if (x + width > scene.cols || y + height > scene.rows)
                fail(fmt::format("sequence.pan.{} ({}): window {}x{} at ({}, {}) leaves {} ({}x{})", end, p.origin,
                                 width, height, x, y, what, scene.cols, scene.rows));
        return scene;
    }
    if (c.fit == SceneFit::exact) {
        if (scene.cols != width || scene.rows != height)
            fail(fmt::format("scene.fit = exact: {} is {}x{} but the array is {}x{}", what, scene.cols, scene.rows,
                             width, height));
        return scene;
    }
    if (c.fit == SceneFit::crop) {
        if (c.crop_x + width > scene.cols || c.crop_y + height > scene.rows)
            fail(fmt::format("scene.fit = crop: window {}x{} at scene.crop_x = {}, scene.crop_y = {} leaves {} ({}x{})",
                             width, height, c.crop_x, c.crop_y, what, scene.cols, scene.rows));
        return scene(cv::Rect(c.crop_x, c.crop_y, width, height)).clone();
    }
    if (c.fit == SceneFit::contain) return fit_contain(scene, width, height);
    if (c.fit == SceneFit::cover) return fit_cover(scene, width, height);
    return resize_area(scene, width, height);
}

double plane_mean(const cv::Mat_<double>& m)
{
    double s = 0.0;  // fixed order: reproducible to the bit
    for (int y = 0; y < m.rows; ++y) {
        const double* r = m[y];
        for (int x = 0; x < m.cols; ++x) s += r[x];
    }
    return s / double(m.total());
}

}  // namespace

std::unique_ptr<StimulusSource> make_stimulus(const SceneConfig& c, int width, int height)
{
    validate_scalars(c, width, height);
    const SequenceSpec& seq = c.sequence;
    validate_sequence_geometry(seq, width, height);

    // Decoded, fitted scene planes in file/builtin units.
    std::vector<cv::Mat_<double>> planes;
    std::vector<std::string> names;
    std::string builtin;
    if (!seq.files.paths.empty()) {
        // Every file is decoded and kept (8 bytes per pixel): bound the total first.
        const double held = double(seq.files.paths.size()) * double(width) * double(height);
        if (held > double(max_sequence_pixels))
            fail(fmt::format("sequence.files ({}): {} files of {}x{} pixels would hold {:.4g} pixels in memory, above "
                             "the limit of {} ({} GiB)",
                             seq.files.origin, seq.files.paths.size(), width, height, held, max_sequence_pixels,
                             max_sequence_pixels * 8 >> 30));
        for (std::size_t i = 0; i < seq.files.paths.size(); ++i) {
            const std::string key = fmt::format("sequence.files[{}] ({})", i, seq.files.origin);
            const std::string& path = seq.files.paths[i];
            cv::Mat_<double> p =
                place(load_scene_file(path, key), c, width, height, fmt::format("{} = '{}'", key, path));
            if (!planes.empty() && p.size() != planes.front().size())
                fail(fmt::format("{} = '{}' is {}x{} but frame 0 ('{}') is {}x{}: pan needs equal sizes", key, path,
                                 p.cols, p.rows, seq.files.paths[0], planes[0].cols, planes[0].rows));
            planes.push_back(std::move(p));
            names.push_back(path);
        }
    } else if (is_builtin(c.file, &builtin)) {
        if (c.units == SceneUnits::photocurrent || c.units == SceneUnits::illuminance)
            fail(fmt::format("scene.units = {} with scene.file = {}: builtin scenes are luminance maps (cd/m²); use "
                             "relative or luminance",
                             name(c.units), c.file));
        if (c.crop_x != 0 || c.crop_y != 0)
            fail(fmt::format("scene.crop_x/crop_y = {}/{} with scene.file = {}: builtin scenes are generated at the "
                             "array size; crop offsets do not apply",
                             c.crop_x, c.crop_y, c.file));
        int w = width, h = height;
        if (seq.pan.enabled) {
            // Generate a scene that just holds the whole pan path.
            if (c.fit != SceneFit::crop)
                fail(fmt::format("sequence.pan ({}) needs scene.fit = crop (is {})", seq.pan.origin, name(c.fit)));
            w += static_cast<int>(std::ceil(std::max(seq.pan.x0, seq.pan.x1)));
            h += static_cast<int>(std::ceil(std::max(seq.pan.y0, seq.pan.y1)));
            if (double(w) * double(h) > double(max_scene_pixels))
                fail(fmt::format(
                    "sequence.pan ({}): a builtin scene holding the whole path would be {}x{} pixels, above "
                    "the limit of {} pixels",
                    seq.pan.origin, w, h, max_scene_pixels));
        }
        planes.push_back(make_builtin_memoized(builtin, w, h, c.seed, c.builtin));
        names.push_back(c.file);
    } else {
        planes.push_back(
            place(load_scene_file(c.file, "scene.file"), c, width, height, fmt::format("scene.file = '{}'", c.file)));
        names.push_back(c.file);
    }

    // Units: one factor for the whole sequence, so illumination changes between
    // files survive `relative` (scaled on frame 0's view).
    double k;
    if (c.units == SceneUnits::relative) {
        const cv::Mat_<double> view0 =
            seq.pan.enabled ? window_area(planes[0], pan_offset(seq.pan, 0).x, pan_offset(seq.pan, 0).y, width, height)
                            : planes[0];
        const double m = plane_mean(view0);
        if (!(m > 0.0))
            fail(fmt::format("scene.units = relative: '{}' is all zero in the array's view; nothing to scale to "
                             "scene.mean_photocurrent",
                             names[0]));
        k = c.mean_photocurrent_a / m;
    } else {
        k = amperes_per_unit(c.units, c.radiometry, c.scale);
    }
    for (std::size_t i = 0; i < planes.size(); ++i) {
        planes[i] *= k;
        double mx = 0.0;
        cv::minMaxLoc(planes[i], nullptr, &mx);
        if (!std::isfinite(mx))
            fail(fmt::format("scene.units = {}: '{}' overflows to a non-finite photocurrent", name(c.units), names[i]));
    }

    const cv::Mat_<double> view0 =
        seq.pan.enabled ? window_area(planes[0], pan_offset(seq.pan, 0).x, pan_offset(seq.pan, 0).y, width, height)
                        : planes[0];
    std::string desc = seq.files.paths.empty() ? c.file : fmt::format("{} files from '{}'", names.size(), names[0]);
    desc += fmt::format(" {}x{} units={} fit={} seed={} frame0: mean {:.4g} A, span {:.1f} dB", width, height,
                        name(c.units), name(c.fit), c.seed, plane_mean(view0), span_db(view0));
    desc += describe_sequence(seq);
    return make_sequence_source(std::move(planes), seq, width, height, std::move(desc));
}

}  // namespace sehdr::stimuli
