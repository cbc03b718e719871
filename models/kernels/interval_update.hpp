// Exact interval update of whole planes (docs/design.md §2).
//
// Between control edges every node is a clipped linear ramp, so the array is
// advanced analytically: a *pass* applies a short list of segments to every
// pixel in one sweep over memory and, on the way, accumulates the
// capacitance-weighted sum of Va that the next GL_EN rising edge needs.
//
// Passes are lazy: the SystemC model records segments at control edges and
// runs a pass only where a value is needed (the mean at a rising edge, Vpx at
// readout, a dump).  With ideal switches every pass starts from a common
// voltage (RST or the mean), so the Va plane itself need not be stored.
//
// Buffer delay d: a buffer output is its comparator delayed by d, so a pixel
// integrates  d + (comparator on-time over [0, T_max - d]).  Passes therefore
// count on-time only up to `window_end_s` = T_max - d and the readout adds d.
#pragma once

#include "kernels/advance.hpp"
#include "kernels/pixel_model.hpp"

#include <opencv2/core.hpp>

#include <cstdint>
#include <vector>

namespace sehdr::kernels {

// Per-pixel state planes, height x width.  Optional planes are empty when
// the effect they carry is off, which selects a leaner loop.
struct ArrayPlanes {
    cv::Mat_<double> i_px_a;    // large-photodiode photocurrent at gain 1 (A)
    cv::Mat_<double> k_a;       // optional: 1/(m_i*C_a,i) (1/F); empty = uniform 1/(m*C_a)
    cv::Mat_<double> c_a_f;     // optional: per-node C_a (F) for the weighted mean; empty = uniform
    cv::Mat_<double> vth_v;     // optional: per-pixel threshold Vmid + delta_i (V); empty = uniform
    cv::Mat_<double> q_s;       // gain-weighted on-time: Vpx drop = I_px * q / C_px
    cv::Mat_<double> tint_s;    // optional: real on-time (s), kept when gain varies in a frame
    cv::Mat_<double> va_v;      // optional: stored Va, for non-uniform starts (RC, noise, dumps)
    cv::Mat_<std::uint8_t> on;  // buffer output state (comparator, before delay)

    int width() const { return i_px_a.cols; }
    int height() const { return i_px_a.rows; }
    // Bytes held per pixel by the planes in use (for the memory target).
    double bytes_per_pixel() const;
};

struct PassSpec {
    bool load_va = false;        // start from the stored Va plane ...
    double v_start_v = 0;        // ... or from this common voltage
    bool jump_at_start = false;  // buffers re-decide at the start (after RST / a mean)
    bool store_va = false;       // write Va at the end into planes.va_v
    double window_end_s = 0;     // on-time counts only before this time (T_max - delay)
    double va_floor_v = 0;
    double hysteresis_v = 0;
    double v_mid_v = 0;                        // uniform threshold when planes.vth_v is empty
    double k_a_uniform = 0;                    // 1/(m*C_a) when planes.k_a is empty (1/F)
    bool force_on = false;                     // linear test mode: every buffer enables integration
    const cv::Mat_<double>* va_end = nullptr;  // end Va of the (single) transient segment
    std::vector<Segment> segments;
};

struct PassResult {
    double weighted_va_sum = 0;  // sum C_a,i * Va_i at the end (uniform C_a: weight 1)
    double weight_sum = 0;
    double weighted_va_sq_sum = 0;  // sum C_a,i * Va_i^2 (same weights): the charge-sharing energy
    std::int64_t pixels_on = 0;     // buffers enabled at the end
    double mean_va() const { return weighted_va_sum / weight_sum; }
};

// Runs one pass over all pixels.  Deterministic: pixels are split into
// fixed row blocks whatever the thread count and the partial sums are added
// in block order, so the result is bit-identical for any number of threads.
PassResult run_pass(ArrayPlanes& planes, const PassSpec& spec);

// Reset of one frame: q (and tint) to 0, buffers to the state Vrst gives them.
void reset_planes(ArrayPlanes& planes, double v_reset_v, double v_mid_v, double hysteresis_v);

// Capacitance-weighted mean slew of the Va nodes at gain 1 (V/s): the slew of
// the single node they form while GL_EN is high.
double mean_slew_a(const ArrayPlanes& planes, double k_a_uniform);

// Final Vpx = max(Vrst - I_px * (q + gain0 * delay) / C_px, VL_px) into `vpx_v`.
void compute_vpx(const ArrayPlanes& planes, double v_reset_v, double c_px_f, double vpx_floor_v, double delay_q_s,
                 cv::Mat_<double>& vpx_v);
// The same from a pixel-grid current and on-time (each pixel's q is its
// node's, see pixel/pixel_architecture.hpp).
void compute_vpx(const cv::Mat_<double>& i_px_a, const cv::Mat_<double>& q_s, double v_reset_v, double c_px_f,
                 double vpx_floor_v, double delay_q_s, cv::Mat_<double>& vpx_v);

// Rows per block of the deterministic split.
constexpr int kRowsPerBlock = 8;

}  // namespace sehdr::kernels
