#include "sc/fpga_sequencer.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstring>

namespace sehdr::sc {

using sc_core::sc_time;

fpga_sequencer::fpga_sequencer(sc_core::sc_module_name nm, const fpga::FrameSettings& reset_values, int w, int h, int b,
                               sc_time t_rst, sc_time t_row)
    : sc_core::sc_module(nm),
      rst("rst"),
      gl_en("gl_en"),
      read("read"),
      frame_irq("frame_irq"),
      t_max_ps("t_max_ps"),
      linear_mode("linear_mode"),
      regs("regs"),
      pixels("pixels"),
      host("host"),
      bank(reset_values, std::string(nm)),
      t_reset(t_rst),
      readout_time_ps(std::uint64_t(h) * t_row.value()),
      width(w),
      height(h),
      bits(b),
      sig_t_adj_ns_("T_ADJ_NS"),
      sig_t_max_ns_("T_MAX_NS"),
      sig_pw_ns_("PULSE_WIDTH_NS"),
      sig_period_ns_("FRAME_PERIOD_NS"),
      sig_shadow_t_adj_ns_("SHADOW_T_ADJ_NS"),
      sig_frame_count_("FRAME_COUNT"),
      sig_reg_writes_("reg_writes"),
      sig_latch_("shadow_latch")
{
    regs.register_b_transport(this, &fpga_sequencer::regs_b_transport);
    regs.register_transport_dbg(this, &fpga_sequencer::regs_dbg);
    regs.register_get_direct_mem_ptr(this, &fpga_sequencer::regs_dmi);
    pixels.register_b_transport(this, &fpga_sequencer::pixels_b_transport);
    const int bpc = b <= 8 ? 1 : 2;
    frame_buf_.assign(std::size_t(w) * h * bpc, 0);
    row_seen_.assign(std::size_t(h), false);
    SC_THREAD(sequence);
    SC_THREAD(grabber);
    SC_METHOD(publish_method);
    sensitive << publish_ev_;
}

void fpga_sequencer::trace(sc_core::sc_trace_file* tf) const
{
    sc_core::sc_trace(tf, sig_t_adj_ns_, "fpga.reg.T_ADJ_NS");
    sc_core::sc_trace(tf, sig_t_max_ns_, "fpga.reg.T_MAX_NS");
    sc_core::sc_trace(tf, sig_pw_ns_, "fpga.reg.PULSE_WIDTH_NS");
    sc_core::sc_trace(tf, sig_period_ns_, "fpga.reg.FRAME_PERIOD_NS");
    sc_core::sc_trace(tf, sig_shadow_t_adj_ns_, "fpga.reg.SHADOW_T_ADJ_NS");
    sc_core::sc_trace(tf, sig_frame_count_, "fpga.reg.FRAME_COUNT");
    sc_core::sc_trace(tf, sig_reg_writes_, "fpga.reg_writes");
    sc_core::sc_trace(tf, sig_latch_, "fpga.shadow_latch");
}

void fpga_sequencer::publish_method()
{
    sig_t_adj_ns_.write(bank.peek(fpga::reg::T_ADJ_NS));
    sig_t_max_ns_.write(bank.peek(fpga::reg::T_MAX_NS));
    sig_pw_ns_.write(bank.peek(fpga::reg::PULSE_WIDTH_NS));
    sig_period_ns_.write(bank.peek(fpga::reg::FRAME_PERIOD_NS));
    sig_shadow_t_adj_ns_.write(bank.peek(fpga::reg::SHADOW_T_ADJ_NS));
    sig_frame_count_.write(bank.frame_count());
    sig_reg_writes_.write(bank.write_count());
    frame_irq.write(bank.irq_pending());
}

void fpga_sequencer::wait_until(const sc_time& t)
{
    const sc_time now = sc_core::sc_time_stamp();
    if (t > now) sc_core::wait(t - now);
}

void fpga_sequencer::sequence()
{
    rst.write(false);
    gl_en.write(false);
    read.write(false);
    publish_registers();
    sc_time t_frame = sc_core::SC_ZERO_TIME;
    for (;;) {
        wait_until(t_frame);
        if (!bank.running()) {  // CTRL.RUN cleared: idle one nominal period and look again
            t_frame += ps(bank.live().frame_period_ps);
            continue;
        }
        const fpga::FrameSettings s = bank.latch_shadow(readout_time_ps);
        sig_latch_.write(!sig_latch_.read());
        bank.frame_started();
        publish_registers();
        t_max_ps.write(s.t_max_ps);
        linear_mode.write(s.linear_test_mode);
        capturing_ = FrameInfo{};
        capturing_.frame = frame_no_++;
        capturing_.t_adj_ps = s.t_adj_ps;
        capturing_.t_max_ps = s.t_max_ps;
        capturing_.width = width;
        capturing_.height = height;
        capturing_.bits = bits;

        rst.write(true);
        sc_core::wait(t_reset);
        rst.write(false);
        const sc_time t0 = sc_core::sc_time_stamp();
        capturing_.capture_start = t0;
        in_capture_ = true;
        const sc_time t_end = t0 + ps(s.t_max_ps);
        if (s.t_adj_ps == 0) {
            gl_en.write(true);  // global adaptation: one node all frame
            wait_until(t_end);
            gl_en.write(false);
        } else {
            // Edges at t0 + k*T_adj computed from k, not accumulated, so they
            // land on the exact tick whatever the frame length.
            for (std::uint64_t k = 1; k * s.t_adj_ps < s.t_max_ps; ++k) {
                wait_until(t0 + ps(k * s.t_adj_ps));
                gl_en.write(true);
                wait_until(t0 + ps(std::min(k * s.t_adj_ps + s.pulse_width_ps, s.t_max_ps)));
                gl_en.write(false);
            }
            wait_until(t_end);
        }
        in_capture_ = false;
        read.write(true);
        capturing_.capture_end = t_end;
        reading_ = capturing_;
        sc_core::wait(ps(readout_time_ps));
        read.write(false);
        t_frame += ps(s.frame_period_ps);
    }
}

sc_time fpga_sequencer::open_stretch_end(const sc_time& now) const
{
    if (!in_capture_ || now < capturing_.capture_start) return sc_core::sc_max_time();
    const sc_time t0 = capturing_.capture_start;
    const std::uint64_t t_adj = capturing_.t_adj_ps, t_max = capturing_.t_max_ps;
    const std::uint64_t dt = (now - t0).value();            // ps
    if (t_adj == 0) return dt == 0 ? now : t0 + ps(t_max);  // GL_EN high from t0 to the READ
    {
        // The rising edges of sequence(): t0 + k*T_adj for k >= 1 while k*T_adj < T_max.
        const std::uint64_t k = std::max<std::uint64_t>(1, (dt + t_adj - 1) / t_adj);
        if (k * t_adj < t_max) return t0 + ps(k * t_adj);
    }
    return t0 + ps(t_max);
}

void fpga_sequencer::pixels_b_transport(tlm::tlm_generic_payload& gp, sc_time& delay)
{
    const std::uint64_t row_bytes = std::uint64_t(width) * (bits <= 8 ? 1 : 2);
    const auto addr = gp.get_address();
    if (gp.get_command() != tlm::TLM_WRITE_COMMAND) {
        gp.set_response_status(tlm::TLM_COMMAND_ERROR_RESPONSE);
        return;
    }
    if (addr % row_bytes != 0 || addr / row_bytes >= std::uint64_t(height)) {
        gp.set_response_status(tlm::TLM_ADDRESS_ERROR_RESPONSE);
        return;
    }
    if (gp.get_data_length() != row_bytes || gp.get_streaming_width() < row_bytes) {
        gp.set_response_status(tlm::TLM_BURST_ERROR_RESPONSE);
        return;
    }
    if (gp.get_byte_enable_ptr()) {
        gp.set_response_status(tlm::TLM_BYTE_ENABLE_ERROR_RESPONSE);
        return;
    }
    const auto row = std::size_t(addr / row_bytes);
    std::memcpy(frame_buf_.data() + addr, gp.get_data_ptr(), row_bytes);
    if (!row_seen_[row]) {
        row_seen_[row] = true;
        ++rows_seen_;
    }
    gp.set_response_status(tlm::TLM_OK_RESPONSE);
    if (rows_seen_ == height) {
        rows_seen_ = 0;
        std::fill(row_seen_.begin(), row_seen_.end(), false);
        // Queued, so that a host link slower than the frame rate delays
        // frames instead of losing them.
        grabbed_.push_back({reading_, frame_buf_});
        if (grabbed_.size() > 2)
            SC_REPORT_WARNING("sehdr/fpga/host_link",
                              fmt::format("{} frames waiting for the host link: its transfer time ({} s per frame) "
                                          "exceeds the frame period",
                                          grabbed_.size(), link.transfer_time(frame_buf_.size()).to_seconds())
                                  .c_str());
        // The last row is complete once its annotated transfer time has passed.
        frame_complete_.notify(delay);
    }
}

void fpga_sequencer::grabber()
{
    // Members, not locals: this thread never returns, so locals would never be
    // destroyed (LeakSanitizer).  The extension is detached after every
    // transport (also when it throws), so the payload never frees it.
    tlm::tlm_generic_payload& gp = link_gp_;
    FrameInfoExtension& ext = link_ext_;
    struct Detach {
        tlm::tlm_generic_payload& gp;
        FrameInfoExtension& ext;
        ~Detach() { gp.clear_extension(&ext); }
    };
    for (;;) {
        if (grabbed_.empty()) sc_core::wait(frame_complete_);
        if (grabbed_.empty()) continue;
        const FrameInfo info = grabbed_.front().info;
        sending_ = std::move(grabbed_.front().codes);
        grabbed_.pop_front();
        bank.frame_done(info.t_adj_ps);
        publish_registers();
        ext.info = info;
        gp.set_command(tlm::TLM_WRITE_COMMAND);
        gp.set_address(0);
        gp.set_data_ptr(sending_.data());
        gp.set_data_length(unsigned(sending_.size()));
        gp.set_streaming_width(unsigned(sending_.size()));
        gp.set_byte_enable_ptr(nullptr);
        gp.set_response_status(tlm::TLM_INCOMPLETE_RESPONSE);
        gp.set_extension(&ext);
        sc_time delay = link.transfer_time(sending_.size());
        {
            Detach detach{gp, ext};
            host->b_transport(gp, delay);
        }
        if (gp.is_response_error())
            SC_REPORT_ERROR(
                "sehdr/fpga/host_link",
                fmt::format("frame {} refused by the host: {}", info.frame, gp.get_response_string()).c_str());
        sc_core::wait(delay);  // the link is busy until the frame is across
        ++frames_sent_;
    }
}

void fpga_sequencer::regs_b_transport(tlm::tlm_generic_payload& gp, sc_time& delay)
{
    // Register writes shape the next frame latch, so they take effect at the
    // initiator's local time: synchronise first, then access.
    if (delay > sc_core::SC_ZERO_TIME) {
        sc_core::wait(delay);
        delay = sc_core::SC_ZERO_TIME;
    }
    delay += bank.transport(gp);
    publish_registers();
}

// NOLINTNEXTLINE(readability-make-member-function-const): a socket callback, non-const by its signature
unsigned fpga_sequencer::regs_dbg(tlm::tlm_generic_payload& gp) { return bank.transport_dbg(gp); }

// NOLINTNEXTLINE(readability-make-member-function-const): a socket callback, non-const by its signature
bool fpga_sequencer::regs_dmi(tlm::tlm_generic_payload& gp, tlm::tlm_dmi& dmi)
{
    return bank.get_direct_mem_ptr(gp, dmi);
}

}  // namespace sehdr::sc
