// Non-idealities of one frame, as the photodiode array applies them (plain C++:
// the noise models fill it without depending on SystemC).
//
// The noise and mismatch models (models/noise) fill this per frame; the array
// only knows where each effect enters the exact interval update.  Every
// member is optional: an empty plane or function means the effect is off, and
// with everything empty the model is exactly the closed form again.
#pragma once

#include <opencv2/core.hpp>

#include <functional>

namespace sehdr::kernels {

struct FrameEffects {
    // Photocurrents: I_px,eff = I_px * prnu_gain + dark_px_a (A); the small
    // photodiode gets (I_px * prnu_gain * small_ratio_gain + dark_a_a) / m.
    cv::Mat_<double> prnu_gain;         // PRNU (gain, ~1)
    cv::Mat_<double> dark_px_a;         // dark current of the large photodiode (A)
    cv::Mat_<double> dark_a_a;          // dark current of the small photodiode (A)
    cv::Mat_<double> small_ratio_gain;  // mismatch of the area ratio m (gain on I_a)
    cv::Mat_<double> c_a_f;             // per-node C_a (F), mismatch
    // Buffer thresholds: Vth_i = Vmid + offset + vth_offset_v (fixed pattern
    // plus any per-frame jitter the noise model folds in, e.g. Va shot noise).
    cv::Mat_<double> vth_offset_v;
    // Temporal, at reset: added to Va and Vpx at the RST falling edge (V).
    cv::Mat_<double> va_reset_noise_v;
    cv::Mat_<double> vpx_reset_noise_v;
    // Temporal, each time the switches open (kTC on the isolated Va nodes):
    // called with the Va plane at the falling edge of GL_EN; adds its noise.
    std::function<void(cv::Mat_<double>& va_v)> at_pulse_end;
    // At readout: shot noise of the collected charge, read noise...  Called
    // with Vpx (V, before the rail), the gain-weighted integration time q (s)
    // and the effective photocurrent (A); modifies vpx in place.
    std::function<void(cv::Mat_<double>& vpx_v, const cv::Mat_<double>& q_s, const cv::Mat_<double>& i_px_a)> at_readout;

    bool needs_va_plane() const { return !va_reset_noise_v.empty() || bool(at_pulse_end); }
};

}  // namespace sehdr::kernels
