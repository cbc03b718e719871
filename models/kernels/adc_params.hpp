// Column ADC mapping (docs/models/column_adc.md): no OpenCV, so that the
// configuration's derived parameters can hold it.
#pragma once

namespace sehdr::kernels {

struct AdcParams {
    int bits = 8;
    double v_dark_v = 1.5;  // voltage mapped to code 0 (no light: Vpx stays at Vrst)
    double v_sat_v = 0.0;   // voltage mapped to the top code (= saturated)

    int top_code() const { return (1 << bits) - 1; }
    double lsb_v() const { return (v_dark_v - v_sat_v) / top_code(); }
};

}  // namespace sehdr::kernels
