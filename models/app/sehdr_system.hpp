// The whole loop as one SystemC top: FPGA sequencer, sensor chip and host
// tuner, wired by signals and TLM sockets (docs/design.md §6).
#pragma once

#include "app/full_config.hpp"
#include "config/sim_config.hpp"
#include "sc/fpga_register_map.hpp"
#include "sc/fpga_sequencer.hpp"
#include "sc/host_tuner.hpp"
#include "sc/sensor_chip.hpp"
#include "stimuli/stimulus.hpp"

#include <systemc>

#include <cstdint>
#include <memory>

namespace sehdr::app {

// The tuned T_adj against which the default probes are chosen (s).
double default_probe_t_adj_s(const FullConfig& c);

// Reset values of the FPGA registers from the configuration.
fpga::FrameSettings frame_settings_from(const config::CoreConfig& c);

class sehdr_system : public sc_core::sc_module {
public:
    sc_core::sc_signal<bool> rst, gl_en, read, frame_irq, linear_mode;
    sc_core::sc_signal<std::uint64_t> t_max_ps;

    sc::fpga_sequencer fpga;
    sc::sensor_chip chip;
    sc::host_tuner host;

    sehdr_system(sc_core::sc_module_name nm, const FullConfig& cfg, const stimuli::StimulusSource& source);

    // Probes from output.probes, or a dark, a mid and a bright pixel of frame 0
    // chosen as the paper's Figs. 2 and 3 show them (docs/models/system.md).
    void add_default_probes(const stimuli::StimulusSource& source, double t_max_s);
    void trace(sc_core::sc_trace_file* tf) const override;

private:
    const FullConfig& cfg_;
};

}  // namespace sehdr::app
