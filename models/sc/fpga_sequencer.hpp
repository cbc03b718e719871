// fpga_sequencer: the FPGA on the test board.
//
// Produces RST, GL_EN and READ from the frame settings latched out of its
// register bank at every frame start (T_adj = 0: GL_EN high all frame;
// T_adj >= T_max: no pulse), grabs the chip's rows over TLM, and sends each
// complete frame to the host with its metadata, raising the frame interrupt.
//
//   regs   (target)    : register map, docs/models/fpga_registers.md
//   pixels (target)    : rows of codes from the column ADC
//   host   (initiator) : frames to the host PC over the host link
#pragma once

#include "sc/fpga_register_bank.hpp"
#include "sc/frame_info.hpp"

#include <systemc>
#include <tlm>
#include <tlm_utils/simple_initiator_socket.h>
#include <tlm_utils/simple_target_socket.h>

#include <cstdint>
#include <deque>
#include <vector>

namespace sehdr::sc {

class fpga_sequencer : public sc_core::sc_module {
public:
    sc_core::sc_out<bool> rst, gl_en, read, frame_irq;
    sc_core::sc_out<std::uint64_t> t_max_ps;  // the latched T_max, for the chip
    sc_core::sc_out<bool> linear_mode;
    tlm_utils::simple_target_socket<fpga_sequencer> regs;
    tlm_utils::simple_target_socket<fpga_sequencer> pixels;
    tlm_utils::simple_initiator_socket<fpga_sequencer> host;

    fpga::RegisterBank bank;
    // Properties.
    sc_core::sc_time t_reset;       // RST pulse width
    std::uint64_t readout_time_ps;  // rows x row time of the chip
    fpga::HostLinkParams link;
    int width, height, bits;

    SC_HAS_PROCESS(fpga_sequencer);
    fpga_sequencer(sc_core::sc_module_name nm, const fpga::FrameSettings& reset_values, int w, int h, int b,
                   sc_core::sc_time t_rst, sc_core::sc_time t_row);

    void trace(sc_core::sc_trace_file* tf) const override;
    std::int64_t frames_sent() const { return frames_sent_; }
    // End of the GL_EN-low stretch that starts at `now` inside the frame in
    // capture: the next GL_EN rising edge of the latched schedule (fixed for
    // the frame), or the READ edge; sc_max_time() outside a capture.
    sc_core::sc_time open_stretch_end(const sc_core::sc_time& now) const;

private:
    void sequence();
    void grabber();
    void regs_b_transport(tlm::tlm_generic_payload& gp, sc_core::sc_time& delay);
    unsigned regs_dbg(tlm::tlm_generic_payload& gp);
    bool regs_dmi(tlm::tlm_generic_payload& gp, tlm::tlm_dmi& dmi);
    void pixels_b_transport(tlm::tlm_generic_payload& gp, sc_core::sc_time& delay);
    void wait_until(const sc_core::sc_time& t);
    void publish_registers() { publish_ev_.notify(sc_core::SC_ZERO_TIME); }
    void publish_method();  // the one writer of the register views and the IRQ line
    sc_core::sc_event publish_ev_;

    struct Grabbed {
        FrameInfo info;
        std::vector<unsigned char> codes;
    };
    std::deque<Grabbed> grabbed_;  // complete frames waiting for the host link
    std::vector<unsigned char> frame_buf_, sending_;
    std::vector<bool> row_seen_;
    int rows_seen_ = 0;
    FrameInfo capturing_, reading_;
    bool in_capture_ = false;  // between RST falling and READ rising
    sc_core::sc_event frame_complete_;
    FrameInfoExtension link_ext_;       // declared before the payload: destroyed after it
    tlm::tlm_generic_payload link_gp_;  // the host-link transaction, reused per frame
    std::int64_t frame_no_ = 0, frames_sent_ = 0;
    // VCD views of the register file.
    sc_core::sc_signal<std::uint64_t> sig_t_adj_ns_, sig_t_max_ns_, sig_pw_ns_, sig_period_ns_;
    sc_core::sc_signal<std::uint64_t> sig_shadow_t_adj_ns_, sig_frame_count_, sig_reg_writes_;
    sc_core::sc_signal<bool> sig_latch_;
};

}  // namespace sehdr::sc
