#include "sc/host_tuner.hpp"

#include "sc/fpga_register_map.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstring>

namespace sehdr::sc {

using sc_core::sc_time;

host_tuner::host_tuner(sc_core::sc_module_name nm, std::unique_ptr<tuner::MetricsEngine> metrics,
                       std::unique_ptr<tuner::Policy> policy)
    : sc_core::sc_module(nm),
      frames("frames"),
      regs("regs"),
      frame_irq("frame_irq"),
      metrics_(std::move(metrics)),
      policy_(std::move(policy)),
      sig_t_adj_s_("t_adj_s"),
      sig_corr_("corr"),
      sig_sat_("sat_pixels"),
      sig_phase_("phase"),
      sig_event_("event"),
      sig_decisions_("decisions")
{
    frames.register_b_transport(this, &host_tuner::frames_b_transport);
    SC_THREAD(run);
}

void host_tuner::trace(sc_core::sc_trace_file* tf) const
{
    sc_core::sc_trace(tf, sig_t_adj_s_, "host.t_adj_s");
    sc_core::sc_trace(tf, sig_sat_, "host.sat_pixels");
    sc_core::sc_trace(tf, sig_corr_, "host.corr");
    sc_core::sc_trace(tf, sig_phase_, "host.phase");
    sc_core::sc_trace(tf, sig_event_, "host.event");
    sc_core::sc_trace(tf, sig_decisions_, "host.decisions");
}

const std::vector<std::pair<int, std::string>>& tuner_phase_codes()
{
    static const std::vector<std::pair<int, std::string>> t = [] {
        std::vector<std::pair<int, std::string>> v;
        for (const auto& [p, n] : tuner::names(tuner::Phase{})) v.emplace_back(int(p), n);
        return v;
    }();
    return t;
}

const std::vector<std::pair<int, std::string>>& tuner_event_codes()
{
    // 0: before the first decision; 99: an event of a policy not listed here.
    static const std::vector<std::pair<int, std::string>> t{
        {0, "none"}, {1, "improve"},  {2, "stop"},  {3, "restart"}, {4, "pending"}, {5, "lock_hold"},
        {6, "cap"},  {7, "cap_stop"}, {8, "fixed"}, {9, "worse"},   {99, "other"}};
    return t;
}

int tuner_code(const std::vector<std::pair<int, std::string>>& table, const std::string& name)
{
    for (const auto& [code, n] : table)
        if (n == name) return code;
    return 99;
}

void host_tuner::frames_b_transport(tlm::tlm_generic_payload& gp, sc_time& delay)
{
    FrameInfoExtension* ext = nullptr;
    gp.get_extension(ext);
    if (gp.get_command() != tlm::TLM_WRITE_COMMAND) {
        gp.set_response_status(tlm::TLM_COMMAND_ERROR_RESPONSE);
        return;
    }
    if (!ext || gp.get_address() != 0) {
        gp.set_response_status(tlm::TLM_ADDRESS_ERROR_RESPONSE);  // not a frame transfer
        return;
    }
    const auto& info = ext->info;
    const std::size_t bytes = std::size_t(info.width) * info.height * info.bytes_per_code();
    if (gp.get_data_length() != bytes || gp.get_streaming_width() < bytes) {
        gp.set_response_status(tlm::TLM_BURST_ERROR_RESPONSE);
        return;
    }
    if (gp.get_byte_enable_ptr()) {
        gp.set_response_status(tlm::TLM_BYTE_ENABLE_ERROR_RESPONSE);
        return;
    }
    Pending p;
    p.info = info;
    p.codes.create(info.height, info.width, info.bits <= 8 ? CV_8UC1 : CV_16UC1);
    std::memcpy(p.codes.data, gp.get_data_ptr(), bytes);
    p.arrival = sc_core::sc_time_stamp() + delay;  // the frame is across once the transfer time has passed
    queue_.push_back(std::move(p));
    arrived_.notify(delay);
    gp.set_response_status(tlm::TLM_OK_RESPONSE);
}

void host_tuner::access(tlm::tlm_command cmd, std::uint32_t offset, std::uint32_t& value, sc_time delay)
{
    tlm::tlm_generic_payload& gp = reg_gp_;
    unsigned char data[4];
    std::memcpy(data, &value, 4);  // registers are little-endian, as is the host
    gp.set_command(cmd);
    gp.set_address(offset);
    gp.set_data_ptr(data);
    gp.set_data_length(4);
    gp.set_streaming_width(4);
    gp.set_byte_enable_ptr(nullptr);
    gp.set_dmi_allowed(false);
    gp.set_response_status(tlm::TLM_INCOMPLETE_RESPONSE);
    regs->b_transport(gp, delay);
    if (gp.is_response_error())
        SC_REPORT_ERROR("sehdr/host/register_access",
                        fmt::format("{} of register 0x{:02x} failed: {}",
                                    cmd == tlm::TLM_WRITE_COMMAND ? "write" : "read", offset, gp.get_response_string())
                            .c_str());
    sc_core::wait(delay);
    if (cmd == tlm::TLM_READ_COMMAND) std::memcpy(&value, data, 4);
    if (cmd == tlm::TLM_WRITE_COMMAND) ++writes_;
}

std::uint32_t host_tuner::read_register(std::uint32_t offset, sc_time delay)
{
    std::uint32_t v = 0;
    access(tlm::TLM_READ_COMMAND, offset, v, delay);
    return v;
}

void host_tuner::write_register(std::uint32_t offset, std::uint32_t value, sc_time delay)
{
    access(tlm::TLM_WRITE_COMMAND, offset, value, delay);
}

void host_tuner::run()
{
    // Start-up: the policy's first command (the flowchart starts from T_adj = 0).
    const auto first_ns = std::uint32_t(std::llround(policy_->initial_command_s() * 1e9));
    sig_t_adj_s_.write(first_ns * 1e-9);
    write_register(fpga::reg::T_ADJ_NS, first_ns, link_latency);
    // Read-modify-write: keep whatever else CTRL holds (e.g. the linear test mode).
    const std::uint32_t ctrl = read_register(fpga::reg::CTRL, link_latency);
    write_register(fpga::reg::CTRL,
                   (ctrl & ~fpga::bits::CTRL_CLEAR_ERR) | fpga::bits::CTRL_RUN | fpga::bits::CTRL_IRQ_EN, link_latency);
    for (;;) {
        while (queue_.empty() || queue_.front().arrival > sc_core::sc_time_stamp()) sc_core::wait(arrived_);
        current_ = std::move(queue_.front());
        Pending& p = current_;
        queue_.pop_front();
        // The FPGA raises FRAME_IRQ when a frame is done; a frame without it
        // means the interrupt path is broken (or was disabled in CTRL).
        if (!frame_irq.read())
            SC_REPORT_WARNING("sehdr/host/irq",
                              fmt::format("frame {} arrived without the frame interrupt", p.info.frame).c_str());
        tuning_ = TunedFrame{};
        TunedFrame& t = tuning_;
        t.info = p.info;
        t.arrived = p.arrival;
        metrics_->measure(p.codes, t.metrics);
        t.mean_code = cv::mean(p.codes)[0];
        tuner::Observation obs;
        obs.frame = p.info.frame;
        obs.t_adj_captured_s = double(p.info.t_adj_ps) / 1e12;  // correctly rounded seconds
        obs.sat_pixels = t.metrics.sat_pixels;
        obs.corr = t.metrics.corr;
        t.decision = policy_->observe(obs);
        sig_sat_.write(t.metrics.sat_pixels);
        sig_corr_.write(t.metrics.corr);
        sig_phase_.write(int(t.decision.phase));
        sig_event_.write(tuner_code(tuner_event_codes(), t.decision.event));
        sig_decisions_.write(sig_decisions_.read() + 1);
        // The write leaves after the computation and crosses the link.
        const auto ns = std::uint32_t(std::llround(t.decision.next_t_adj_s * 1e9));
        write_register(fpga::reg::T_ADJ_NS, ns, compute_time + link_latency);
        t.t_adj_written = sc_core::sc_time_stamp();
        sig_t_adj_s_.write(ns * 1e-9);
        write_register(fpga::reg::IRQ_STATUS, fpga::bits::IRQ_FRAME_DONE, link_latency);
        last_ = std::move(t);
        ++tuned_;
        if (on_frame) on_frame(last_, p.codes);
    }
}

}  // namespace sehdr::sc
