#include "energy/energy_params.hpp"

#include <memory>

namespace sehdr::energy {

void register_energy_params(config::Registry& r, Coefficients& c)
{
    const Coefficients d;
    r.add_real("energy.vdd", &c.vdd_v, d.vdd_v)
        .unit("V")
        .range(0, 10)
        .open_below()
        .describe("supply of the GL_EN drivers, the pixel buffers and reset (estimate: 1.8 V, the core supply of the "
                  "prototype's standard 0.18 um CMOS process)");
    r.add_real("energy.switch_gate_c", &c.switch_gate_c_f, d.switch_gate_c_f)
        .unit("F")
        .range(0, 1e-9)
        .describe("gate capacitance of one GL_EN switch plus its share of the GL_EN wire (estimate: a "
                  "0.5 um / 0.18 um NMOS, Cox ~ 8.5 fF/um^2 -> 0.8 fF, + 0.7 fF of wire across a 19.6 um pitch)");
    r.add_real("energy.buffer_load_c", &c.buffer_load_c_f, d.buffer_load_c_f)
        .unit("F")
        .range(0, 1e-9)
        .describe("load of one pixel buffer output: the integration switch gate and local wiring (estimate)");
    r.add_real("energy.adc_fom", &c.adc_fom_j, d.adc_fom_j)
        .unit("J")
        .range(0, 1e-6)
        .describe("ADC Walden figure of merit, energy per conversion step: E = FoM * 2^bits per sample "
                  "(estimate: 0.5 pJ, column-parallel ADCs of image sensors in published ADC surveys span "
                  "~0.1-1 pJ)");
    r.add_real("energy.readout_per_bit", &c.readout_j_per_bit, d.readout_j_per_bit)
        .unit("J")
        .range(0, 1e-6)
        .describe("chip -> FPGA readout energy per bit (estimate: LVDS-class pads, 3.5 mA at 3.3 V over a few "
                  "hundred Mb/s ~ 30 pJ/bit)");
    r.add_real("energy.host_link_per_bit", &c.host_link_j_per_bit, d.host_link_j_per_bit)
        .unit("J")
        .range(0, 1e-6)
        .describe("FPGA -> PC host-link energy per payload bit (estimate: a USB 2.0 high-speed PHY, ~50 mW at 480 Mb/s "
                  "~ 100 pJ/bit)");
}

}  // namespace sehdr::energy
