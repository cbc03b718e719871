// column_adc: column-parallel conversion of Vpx and the row-by-row readout
// to the FPGA over TLM (each row's readout time annotated).
#pragma once

#include "kernels/adc.hpp"

#include <systemc>
#include <tlm>
#include <tlm_utils/simple_initiator_socket.h>

#include <cstdint>
#include <vector>

namespace sehdr::sc {

class column_adc : public sc_core::sc_module {
public:
    tlm_utils::simple_initiator_socket<column_adc> socket;  // rows to the FPGA
    // Properties.
    kernels::AdcParams params;
    sc_core::sc_time t_row{10, sc_core::SC_US};

    SC_HAS_PROCESS(column_adc);
    explicit column_adc(sc_core::sc_module_name nm);

    // Converts the frame and starts sending its rows.
    void start_readout(const cv::Mat_<double>& vpx_v);
    const cv::Mat& codes() const { return codes_; }

private:
    void readout_thread();
    cv::Mat codes_;
    cv::Mat sending_;
    sc_core::sc_event start_;
    tlm::tlm_generic_payload gp_;  // reused for every row
};

}  // namespace sehdr::sc
