// Closed-form single-frame solution (docs/design.md §2), the oracle of the tests.
//
// Written independently of the plane pass, straight from the formulas:
// pulses at t_k = k*T_adj while t_k < T_max; during a pulse of width t_pw the
// nodes are one node slewing at the mean slew; between pulses each pixel
// follows its own slew; V̄_{k+1} is the plain mean of the clipped Va (uniform
// C_a), and  T_int,i = sum_k min(Δ_k, D_ik / a_i)  with D_ik = max(V_k - Vth_i, 0).
// Buffers are ideal comparators (no hysteresis, no delay).
#pragma once

#include "kernels/pixel_model.hpp"

#include <opencv2/core.hpp>

#include <utility>
#include <vector>

namespace sehdr::kernels {

struct ClosedFormInput {
    cv::Mat_<double> i_px_a;  // large-photodiode photocurrent (A)
    ElectricalParams e;       // hysteresis and delay must be 0
    double t_adj_s = 0;       // 0: GL_EN high all frame; >= t_max: no pulse
    double t_max_s = 0.1;
    double pulse_width_s = 0;  // width of each GL_EN pulse (ideal switches)
    cv::Mat_<double> vth_v;    // optional per-pixel thresholds (else v_mid)
    // Piecewise-constant photocurrent multiplier: (start time s, gain), first at 0.
    std::vector<std::pair<double, double>> gain{{0.0, 1.0}};
    // Shared-Va pixel (pixel.va_share): one Va node per k x k block, driven by
    // the block's mean current (partial blocks at the right and bottom edges);
    // vth_v, when given, is then per node.  Each pixel integrates while its
    // block's buffer is on: Vpx_i = Vrst - I_i * q_block / C_px.
    int va_share = 1;
};

struct ClosedFormResult {
    cv::Mat_<double> tint_s;            // integration time (s)
    cv::Mat_<double> q_s;               // gain-weighted integration time (s)
    cv::Mat_<double> vpx_v;             // final Vpx
    cv::Mat_<double> va_v;              // Va at T_max
    std::vector<double> pulse_times_s;  // rising edges t_k
    std::vector<double> pulse_means_v;  // V̄_k taken by every Va at t_k
};

// tint_s, q_s and va_v are per pixel (each pixel's block values when va_share > 1).
ClosedFormResult closed_form_frame(const ClosedFormInput& in);

// the design document's tone curve for identical pixels (a = b*k): response swing (V) of a
// pixel of slew b given the interval lengths Δ_k and headrooms D_k = V̄_k - Vmid
// (zero-width pulses):  F(b) = sum_k min(b*Δ_k, D_k*b/a) with a = ratio*b.
double tone_curve_swing_v(double b_v_per_s, double a_over_b, const std::vector<double>& delta_s,
                          const std::vector<double>& headroom_v);

}  // namespace sehdr::kernels
