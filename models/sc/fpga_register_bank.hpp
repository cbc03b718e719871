// FPGA sequencer register file and its TLM-2.0 target behaviour.
//
// A plain C++ class (no sc_module): the fpga_sequencer module owns one and forwards its
// target socket's b_transport / transport_dbg / get_direct_mem_ptr here. The bank holds the
// live registers the host writes, the shadow copy that shapes the frame in progress (latched
// by the sequencer at frame start), and the hardware-side status (busy, frame counter,
// last-frame T_ADJ, frame-done interrupt).
//
// Register map, error responses, check order, byte-enable/burst handling and latency are
// documented in docs/models/fpga_registers.md; the registers themselves (decoding, behaviour,
// reset values, documentation) are the rows of REGISTERS in sc/fpga_register_map.hpp.
//
// Rule followed throughout (as in qbox register models): a refused access changes no state.
// The only exception is the point of a range refusal: STATUS.ERR_RANGE and ERR_INFO.
#pragma once

#include "sc/fpga_register_map.hpp"

#include <systemc>
#include <tlm>

#include <cstdint>
#include <string>
#include <vector>

namespace sehdr::fpga {

// Host link of the prototype's test board (FPGA <-> PC), used by the sequencer for frame
// transfers and by the tuner for register writes. Estimates (the paper gives no figures; its
// board is reported in its ref. [15]): USB 2.0 high-speed bulk transfers, about 35 MB/s
// sustained, about 1 ms per transaction through the host driver stack. See the doc.
struct HostLinkParams {
    std::uint64_t latency_ps = 1'000'000'000;  // 1 ms per transaction, each direction
    double bandwidth_bytes_per_s = 35.0e6;     // sustained payload bandwidth
    // latency + bytes / bandwidth, rounded up to whole ps.
    sc_core::sc_time transfer_time(std::uint64_t bytes) const;
};

class RegisterBank {
public:
    // Register-bus access cost: one 32-bit AXI4-Lite beat on a 100 MHz FPGA fabric clock.
    static constexpr std::uint64_t ACCESS_LATENCY_PS = 10'000;
    static sc_core::sc_time access_latency();  // not a static sc_time: resolution is set in sc_main

    // Throws std::invalid_argument (naming the field and value) when a reset value is not a
    // whole number of ns, is outside its register's range, or is cross-inconsistent
    // (consistency_problems with readout time 0): the reset shadow must be a valid frame.
    explicit RegisterBank(const FrameSettings& reset_values, std::string name_for_reports);

    // ---- bus side (TLM-2.0 target) ----
    // Decodes gp and checks it in the documented order; on the first failed check sets the
    // precise response status and returns SC_ZERO_TIME (no beat reached a register) or
    // access_latency() (a register answered: RO write, range refusal); on success performs
    // the access, sets TLM_OK_RESPONSE and returns access_latency() (SC_ZERO_TIME for
    // TLM_IGNORE_COMMAND). Add the result to the annotated delay. Always clears dmi_allowed.
    sc_core::sc_time transport(tlm::tlm_generic_payload& gp);
    // Debug transport: reads any byte range inside the map without side effects and returns
    // the number of bytes copied (0 outside the map). Debug writes are not supported (return 0).
    unsigned int transport_dbg(tlm::tlm_generic_payload& gp) const;
    // DMI is not supported: returns false and denies the whole address range.
    bool get_direct_mem_ptr(tlm::tlm_generic_payload& gp, tlm::tlm_dmi& dmi) const;

    // ---- sequencer side ----
    // Frame start: checks the live settings (consistency_problems); if consistent copies
    // live -> shadow and returns it; otherwise keeps the previous shadow, sets
    // STATUS.ERR_CONSISTENCY, SC_REPORT_WARNING("sehdr/fpga/consistency", ...) naming the
    // registers and values, and returns the previous shadow.
    FrameSettings latch_shadow(std::uint64_t readout_time_ps);
    const FrameSettings& shadow() const { return s_.shadow; }
    const FrameSettings& live() const { return s_.live; }

    void frame_started();                          // STATUS.BUSY = 1
    void frame_done(std::uint64_t t_adj_used_ps);  // BUSY = 0, FRAME_COUNT++, LAST_T_ADJ, IRQ FRAME_DONE
    bool irq_pending() const;                      // IRQ_STATUS.FRAME_DONE && CTRL.IRQ_EN
    bool running() const;                          // CTRL.RUN
    bool busy() const { return s_.busy; }

    // ---- observation (VCD, tests, host-side debug) ----
    std::uint64_t write_count() const { return write_count_; }      // applied bus writes
    std::uint64_t refused_count() const { return refused_count_; }  // accesses answered with an error
    std::uint64_t latch_count() const { return latch_count_; }      // successful shadow latches
    std::uint64_t frame_count() const { return s_.frame_count; }    // FRAME_COUNT without 32-bit wrap
    // Current value of the register at `offset` as a bus read would return it (no side
    // effects). Precondition: offset is a mapped, 4-byte aligned offset (else std::out_of_range).
    std::uint32_t peek(std::uint32_t offset) const;
    const std::string& name() const { return name_; }

    // ---- static description ----
    static const std::array<RegisterInfo, REGISTER_COUNT>& map() { return REGISTERS; }
    static const RegisterInfo* find(std::uint32_t offset);  // nullptr when unmapped/unaligned
    // The documented register table (Markdown) generated from map(); the doc embeds it verbatim.
    static std::string map_markdown();
    // "0 .. 4000000000" (value registers), "bits 3:0; 31:4 reserved" (bit fields), "-" (RO).
    static std::string range_text(const RegisterInfo& r);
    // Cross-register problems of `s` for a frame whose readout takes readout_time_ps; empty
    // when consistent. Each entry names the registers and values involved.
    static std::vector<std::string> consistency_problems(const FrameSettings& s, std::uint64_t readout_time_ps);

private:
    void refuse(tlm::tlm_generic_payload& gp, tlm::tlm_response_status st, const char* why);

    std::string name_;
    BankState s_;
    std::uint64_t write_count_ = 0;
    std::uint64_t refused_count_ = 0;
    std::uint64_t latch_count_ = 0;
};

}  // namespace sehdr::fpga
