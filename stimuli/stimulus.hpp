// Stimuli: what the sensor sees, as large-photodiode photocurrent planes (A).
//
// One entry point for the simulator: register_scene_params() binds every
// scene.*, optics.*, sequence.* and radiometric pixel key to a SceneConfig;
// make_stimulus() validates it, loads everything up front, and returns a
// StimulusSource that yields a deterministic FrameStimulus per frame index.
// See docs/models/stimuli.md for formats, formulas, builtin scenes and the
// sequence syntax.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "stimuli/scene_config.hpp"

namespace sehdr::config {
class Registry;
}

namespace sehdr::stimuli {

// Piecewise-constant illumination gain in time, from the start of integration.
struct GainSegment {
    double t_start_s;
    double gain;
};

struct FrameStimulus {
    // Large-photodiode photocurrent per pixel (A); rows = height, cols = width;
    // finite, >= 0.  May share the source's own plane (a still frame is not
    // copied): read it, or clone it before writing into it.
    cv::Mat_<double> photocurrent_a;
    // Multiplies the whole plane within the frame: first t_start_s = 0, strictly
    // increasing; {{0, 1}} when the illumination is constant.  Segment k holds
    // from its t_start_s to the next one's (the last to the end of integration).
    std::vector<GainSegment> gain;
};

class StimulusSource {
public:
    virtual ~StimulusSource() = default;
    virtual int width() const = 0;
    virtual int height() const = 0;
    // Deterministic in (config, seed, index).  t_max_s (end of integration)
    // lets in-frame flicker build its segments up to the end of integration.
    virtual FrameStimulus frame(int index, double t_max_s) const = 0;
    // One line for summary.json.
    virtual std::string describe() const = 0;
};

// Registers every key SceneConfig holds, with default, unit, description, range.
void register_scene_params(config::Registry& reg, SceneConfig& cfg);

// Validates cfg (values and cross-key consistency), loads and converts every
// frame up front, and throws config::ConfigError naming the key, value and file
// on any problem: nothing is simulated from half-loaded data.
std::unique_ptr<StimulusSource> make_stimulus(const SceneConfig& cfg, int width, int height);

// Span of a plane in dB: 20·log10(max / min) over its finite, strictly
// positive entries (zeros and non-finite entries are ignored); 0 when there is
// no positive entry.
double span_db(const cv::Mat_<double>& plane);

// Robust span: 20·log10(q_hi / q_lo) of the positive entries' quantiles
// lo_fraction and hi_fraction (e.g. 0.001 and 0.999), nearest-rank.
double span_db_quantile(const cv::Mat_<double>& plane, double lo_fraction, double hi_fraction);

}  // namespace sehdr::stimuli
