// Every figure the array, the buffers and the ADC need, derived once from the
// configuration (config::derive) and handed to the modules, so that a formula
// such as Vth = Vmid + offset or the ADC mapping lives in exactly one place.
// SI units.
#pragma once

#include "kernels/adc_params.hpp"
#include "kernels/pixel_model.hpp"

namespace sehdr::kernels {

struct DerivedParams {
    ElectricalParams electrical;        // as configured (nominal Vmid, C_px, C_a, m, rails, buffer)
    double vth_uniform_v = 0.75;        // threshold of every buffer before per-node offsets: Vmid + offset (V)
    double k_a_uniform = 1.0 / 20e-15;  // 1/(m*C_a): Va slew per ampere of large-photodiode current (1/F)
    double inv_c_px = 1.0 / 20e-15;     // 1/C_px: Vpx slew per ampere (1/F)
    AdcParams adc;                      // Vpx -> code mapping of the column ADC

    Thresholds thresholds(double vth_v) const { return make_thresholds(vth_v, electrical.hysteresis_v); }
    Thresholds uniform_thresholds() const { return thresholds(vth_uniform_v); }
    // On-time counts only before T_max - buffer delay (interval_update.hpp).
    double window_end_s(double t_max_s) const { return t_max_s - electrical.buffer_delay_s; }
};

}  // namespace sehdr::kernels
