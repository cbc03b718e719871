#include "sc/column_adc.hpp"

#include <fmt/format.h>

namespace sehdr::sc {

column_adc::column_adc(sc_core::sc_module_name nm) : sc_core::sc_module(nm), socket("socket")
{
    SC_THREAD(readout_thread);
}

void column_adc::start_readout(const cv::Mat_<double>& vpx_v)
{
    kernels::convert(vpx_v, params, codes_);
    start_.notify(sc_core::SC_ZERO_TIME);
}

void column_adc::readout_thread()
{
    // A member, not a local: this thread never returns, so a local payload (and
    // its extension array) would never be destroyed (LeakSanitizer).
    tlm::tlm_generic_payload& gp = gp_;
    for (;;) {
        sc_core::wait(start_);
        // The rows in flight stay valid even if the next frame is converted meanwhile.
        codes_.copyTo(sending_);
        const unsigned row_bytes = unsigned(sending_.cols * sending_.elemSize());
        for (int r = 0; r < sending_.rows; ++r) {
            sc_core::sc_time delay = t_row;  // conversion + transfer of one row
            gp.set_command(tlm::TLM_WRITE_COMMAND);
            gp.set_address(std::uint64_t(r) * row_bytes);
            gp.set_data_ptr(sending_.ptr<unsigned char>(r));
            gp.set_data_length(row_bytes);
            gp.set_streaming_width(row_bytes);
            gp.set_byte_enable_ptr(nullptr);
            gp.set_dmi_allowed(false);
            gp.set_response_status(tlm::TLM_INCOMPLETE_RESPONSE);
            socket->b_transport(gp, delay);
            if (gp.is_response_error())
                SC_REPORT_ERROR("sehdr/column_adc",
                                fmt::format("row {} refused by the FPGA: {}", r, gp.get_response_string()).c_str());
            sc_core::wait(delay);
        }
    }
}

}  // namespace sehdr::sc
