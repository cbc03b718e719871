// Energy of one frame of the sensor, its readout and its host link.
//
// Every coefficient is an estimate with its source (docs/models/energy.md);
// the activity counts come from the simulation (pulses, the Va planes at each
// pulse, buffer toggles, the node swings at reset, conversions, bytes).
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>

namespace sehdr::energy {

struct Coefficients {
    double vdd_v = 1.8;                    // energy.vdd: supply of switch gates, buffers, reset
    double switch_gate_c_f = 1.5e-15;      // energy.switch_gate_c: one GL_EN switch gate + its wire share
    double buffer_load_c_f = 5.0e-15;      // energy.buffer_load_c: a buffer output node (switch gate + wire)
    double adc_fom_j = 0.5e-12;            // energy.adc_fom: Walden FoM, J per conversion step
    double readout_j_per_bit = 30e-12;     // energy.readout_per_bit: chip -> FPGA (LVDS-class pads)
    double host_link_j_per_bit = 100e-12;  // energy.host_link_per_bit: FPGA -> PC (USB-class PHY)
};

// What one frame did (filled by the simulation).
struct FrameActivity {
    int width = 0, height = 0, adc_bits = 8;
    std::int64_t pulses = 0;          // GL_EN pulses
    double sharing_loss_j = 0;        // Σ over pulses of the switch dissipation (charge sharing)
    std::int64_t buffer_toggles = 0;  // buffer output transitions
    double reset_charge_c = 0;        // Σ C·(Vrst − V_end) over both nodes of every pixel (C)
    double v_reset_v = 1.5;
    std::int64_t conversions = 0;    // ADC samples
    std::int64_t readout_bytes = 0;  // chip -> FPGA
    std::int64_t host_bytes = 0;     // FPGA -> PC (frame payload)
};

struct Breakdown {
    double gl_en_gate_j = 0, charge_sharing_j = 0, buffers_j = 0, reset_j = 0, adc_j = 0, readout_j = 0,
           host_link_j = 0;
    double total_j() const
    {
        return gl_en_gate_j + charge_sharing_j + buffers_j + reset_j + adc_j + readout_j + host_link_j;
    }
};

// Switches of a W×H grid joining each node to its four neighbours.
std::int64_t switch_count(int width, int height);

Breakdown frame_energy(const FrameActivity& a, const Coefficients& c);

// Ideal switches: closing them joins every node at the capacitance-weighted
// mean V̄ at once; the energy lost is ½ Σ C_i (V_i − V̄)², whatever R.  From
// the sums a pass accumulates: Σ w v², Σ w v, Σ w with weights w = C_i/c_unit.
double sharing_loss_from_sums_j(double sum_wv2, double sum_wv, double sum_w, double c_unit_f);
// The same directly from a plane (uniform C, or per-node c_f when not empty).
double sharing_loss_j(const cv::Mat_<double>& va_v, double c_f, const cv::Mat_<double>& c_plane_f = {});

// Energy stored on the nodes: ½ Σ C_i V_i².
double stored_energy_j(const cv::Mat_<double>& va_v, double c_f);

// Finite switches over a closed stretch of dt_s, from the RC solution's two
// ends va0 -> va1 (uniform C): what the resistors dissipated is the stored
// energy lost minus the work done into the photocurrent sinks, Σ C·a_i·g·∫V_i,
// with ∫V_i taken by the trapezoid rule between the ends (exact without
// photocurrent; O(dt²) otherwise).  slew_v_per_s: gain-1 slews a_i (empty = 0).
double rc_dissipation_j(const cv::Mat_<double>& va0_v, const cv::Mat_<double>& va1_v, double c_f,
                        const cv::Mat_<double>& slew_v_per_s, double gain, double dt_s);

}  // namespace sehdr::energy
