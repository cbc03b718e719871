// Procedural scenes selected by scene.file = builtin:NAME.
//
// All are pure functions of (width, height, seed, parameters).  Values are
// nominal scene luminance in cd/m² (the room is laid out with realistic
// levels; the synthetic ones have their brightest level at
// kSyntheticPeak_cd_m2), so they serve `relative` and `luminance` units alike.
#pragma once

#include <functional>

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "stimuli/scene_config.hpp"

namespace sehdr::stimuli {

constexpr double kSyntheticPeak_cd_m2 = 1.0e4;

// "room", "step_wedge", "lognormal", "bimodal", "gradient".
const std::vector<std::string>& builtin_names();

// True when `file` starts with "builtin:"; *name receives what follows.
bool is_builtin(const std::string& file, std::string* name = nullptr);

// Throws config::ConfigError naming scene.file for an unknown name and the
// scene.builtin.* key for an invalid parameter.
cv::Mat_<double> make_builtin(const std::string& name, int width, int height, std::uint64_t seed,
                              const BuiltinParams& p);

// Optional process-wide memo for make_builtin (a start-up cache): given a key
// naming the generator and every input, and the generator itself, it returns
// the width x height plane (the generator's own, or the same bytes kept from an earlier run).
using BuiltinMemo = std::function<cv::Mat_<double>(const std::string& key, int width, int height,
                                                   const std::function<cv::Mat_<double>()>& generate)>;
void set_builtin_memo(BuiltinMemo memo);  // empty: generate every time
// make_builtin through the memo when one is set.
cv::Mat_<double> make_builtin_memoized(const std::string& name, int width, int height, std::uint64_t seed,
                                       const BuiltinParams& p);

// Individual generators (parameters already validated).
cv::Mat_<double> room_scene(int width, int height, std::uint64_t seed);
cv::Mat_<double> step_wedge_scene(int width, int height, int steps, double span_db);
cv::Mat_<double> gradient_scene(int width, int height, double span_db);
cv::Mat_<double> lognormal_scene(int width, int height, std::uint64_t seed, double log_sigma, double correlation_px);
cv::Mat_<double> bimodal_scene(int width, int height, std::uint64_t seed, double ratio_db, double bright_fraction,
                               double texture_sigma, double correlation_px);

// Room layout in normalised coordinates (u = x/width, v = y/height), for
// tests and docs: the window opening (outside view plus its frame) and two
// probe areas that hold only one material each.
struct NormRect {
    double u0, v0, u1, v1;
};
constexpr NormRect kRoomWindow{0.56, 0.12, 0.86, 0.56};
constexpr NormRect kRoomSkyProbe{0.60, 0.15, 0.70, 0.21};    // sky and clouds only
constexpr NormRect kRoomFloorProbe{0.03, 0.90, 0.28, 0.99};  // floor boards in the dark corner
constexpr NormRect kRoomShelfProbe{0.06, 0.32, 0.25, 0.44};  // books and shelf shadows

}  // namespace sehdr::stimuli
