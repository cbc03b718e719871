// Metadata that travels with a frame from the FPGA to the host (a TLM
// extension of the frame transfer) and with every row from the chip.
#pragma once

#include <systemc>
#include <tlm>

#include <cstdint>

namespace sehdr::sc {

struct FrameInfo {
    std::int64_t frame = -1;     // frame number, from 0
    std::uint64_t t_adj_ps = 0;  // T_adj the frame was captured with
    std::uint64_t t_max_ps = 0;
    sc_core::sc_time capture_start;  // RST falling edge (integration start)
    sc_core::sc_time capture_end;    // end of integration (READ rising edge)
    int width = 0, height = 0, bits = 8;
    int bytes_per_code() const { return bits <= 8 ? 1 : 2; }
};

class FrameInfoExtension : public tlm::tlm_extension<FrameInfoExtension> {
public:
    FrameInfo info;
    tlm::tlm_extension_base* clone() const override { return new FrameInfoExtension(*this); }
    void copy_from(const tlm::tlm_extension_base& e) override { info = static_cast<const FrameInfoExtension&>(e).info; }
};

inline sc_core::sc_time ps(std::uint64_t v) { return sc_core::sc_time::from_value(v); }

}  // namespace sehdr::sc
