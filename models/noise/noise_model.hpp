// Noise and mismatch of the array (docs/design.md §3), as kernels::FrameEffects.
//
// Fixed patterns (PRNU, ratio, thresholds, DSNU and hot pixels, C_a) are
// generated once, from mismatch.seed, at construction and shared by every
// frame; temporal noise (kTC at RST and at every pulse end, Va shot-noise
// jitter, photon and dark shot noise, read noise) is drawn per frame from
// (noise.seed, frame index) with counter-based generators, so a frame's noise
// does not depend on thread count, order, or which frames were simulated
// before.  With both master switches off, frame() returns an empty
// FrameEffects: the array is then the closed form, bit for bit.
#pragma once

#include "config/sim_config.hpp"
#include "kernels/frame_effects.hpp"
#include "noise/noise_config.hpp"

#include <opencv2/core.hpp>

#include <cstdint>

namespace sehdr::noise {

class NoiseModel {
public:
    // `c_a_plane`: per-node C_a (F) when C_a mismatch is on (rc::make_c_a_plane
    // from mismatch.c_a_sigma_rel / mismatch.rc_seed), else empty.
    // `node_width` x `node_height`: the pixel architecture's Va node grid
    // (0 = the pixel grid).  Effects of the large photodiodes (PRNU, their
    // dark current, kTC of Vpx, shot and read noise) are drawn per pixel;
    // effects of the Va nodes (ratio, threshold offsets, small-photodiode dark
    // current, C_a, kTC of Va, Va shot noise) per node.
    NoiseModel(const config::CoreConfig& core, const NoiseConfig& cfg, cv::Mat_<double> c_a_plane = {},
               int node_width = 0, int node_height = 0);

    bool active() const { return noise_on_ || mismatch_on_; }

    // Everything the array applies to frame `frame` (>= 0).
    kernels::FrameEffects frame(std::int64_t frame) const;

    // Fixed patterns (empty when the effect is off), for tests and docs.
    const cv::Mat_<double>& prnu_gain() const { return prnu_; }
    const cv::Mat_<double>& small_ratio_gain() const { return ratio_; }
    const cv::Mat_<double>& vth_offset_v() const { return vth_fpn_; }
    const cv::Mat_<double>& dark_px_a() const { return dark_px_; }
    const cv::Mat_<double>& dark_a_a() const { return dark_a_; }
    const cv::Mat_<double>& c_a_f() const { return c_a_; }

private:
    // Threshold jitter (V) of the Va shot noise for a pixel of threshold vth_v and C_a c_a_f.
    double va_shot_sigma_v(double vth_v, double c_a_f) const;

    int w_, h_;    // pixel grid
    int nw_, nh_;  // Va node grid
    NoiseConfig cfg_;
    double v_reset_v_, vth_uniform_v_, c_px_f_, c_a_uniform_f_, delay_s_;
    bool noise_on_, mismatch_on_;
    double dark_large_a_ = 0, dark_small_a_ = 0;
    cv::Mat_<double> prnu_, ratio_, vth_fpn_, dark_px_, dark_a_, c_a_;
};

}  // namespace sehdr::noise
