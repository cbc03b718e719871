// host_tuner: the host PC closing the loop (docs/design.md §5).
//
// Receives each frame from the FPGA over the host link (TLM target), measures
// it (histogram with the counts of cv::calcHist, sat_pixels, the configured criterion),
// runs the tuning policy on the T_adj the frame was *captured* with, and
// writes the next T_adj back to the FPGA (TLM initiator) with the host compute
// time and the link latency annotated; every response status is checked.
#pragma once

#include "sc/fpga_register_bank.hpp"
#include "sc/frame_info.hpp"
#include "tuner/metrics_engine.hpp"
#include "tuner/policy.hpp"

#include <systemc>
#include <tlm>
#include <tlm_utils/simple_initiator_socket.h>
#include <tlm_utils/simple_target_socket.h>

#include <deque>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace sehdr::sc {

struct TunedFrame {
    FrameInfo info;
    tuner::FrameMetrics metrics;
    tuner::Decision decision;
    double mean_code = 0;
    sc_core::sc_time arrived, t_adj_written;  // host-side times
};

class host_tuner : public sc_core::sc_module {
public:
    tlm_utils::simple_target_socket<host_tuner> frames;   // from the FPGA
    tlm_utils::simple_initiator_socket<host_tuner> regs;  // to the FPGA registers
    sc_core::sc_in<bool> frame_irq;

    // Properties.
    sc_core::sc_time compute_time;  // annotated host computation per frame
    sc_core::sc_time link_latency;  // PC -> FPGA register write latency

    SC_HAS_PROCESS(host_tuner);
    host_tuner(sc_core::sc_module_name nm, std::unique_ptr<tuner::MetricsEngine> metrics,
               std::unique_ptr<tuner::Policy> policy);

    // Called for every frame after the decision (outputs, tests).
    std::function<void(const TunedFrame&, const cv::Mat& codes)> on_frame;
    void trace(sc_core::sc_trace_file* tf) const override;
    // Frames measured so far and the latest one.  No per-frame history is kept
    // (memory stays flat in the frame count): on_frame streams each record out.
    std::int64_t frames_tuned() const { return tuned_; }
    const TunedFrame& last() const { return last_; }
    std::int64_t register_writes() const { return writes_; }

    // A checked 32-bit register access over the link (also used by tests).
    std::uint32_t read_register(std::uint32_t offset, sc_core::sc_time delay);
    void write_register(std::uint32_t offset, std::uint32_t value, sc_core::sc_time delay);

private:
    void frames_b_transport(tlm::tlm_generic_payload& gp, sc_core::sc_time& delay);
    void run();
    void access(tlm::tlm_command cmd, std::uint32_t offset, std::uint32_t& value, sc_core::sc_time delay);

    std::unique_ptr<tuner::MetricsEngine> metrics_;
    std::unique_ptr<tuner::Policy> policy_;
    struct Pending {
        FrameInfo info;
        cv::Mat codes;
        sc_core::sc_time arrival;
    };
    std::deque<Pending> queue_;
    sc_core::sc_event arrived_;
    TunedFrame last_;
    // The frame being tuned lives here, not in run()'s locals, for the reason given at reg_gp_:
    // run() waits on register writes while it holds them.
    Pending current_;
    TunedFrame tuning_;
    std::int64_t tuned_ = 0;
    std::int64_t writes_ = 0;
    // The register-access payload is a member, not a local of access(): the target synchronises
    // (waits) inside b_transport, and a thread suspended there when the simulation stops never
    // returns, so a local payload would never be destroyed.  Accesses are blocking and come from
    // this module's thread only, so one payload serves them all.
    tlm::tlm_generic_payload reg_gp_;
    sc_core::sc_signal<double> sig_t_adj_s_, sig_corr_;
    sc_core::sc_signal<std::int64_t> sig_sat_;
    sc_core::sc_signal<int> sig_phase_;               // 0 fixed, 1 tuning, 2 locked
    sc_core::sc_signal<int> sig_event_;               // tuner_event_codes()
    sc_core::sc_signal<std::int64_t> sig_decisions_;  // one per frame: repeated events stay visible
};

// Codes of the tuner phase and events in the VCD (host.phase, host.event);
// waveforms/tuner_phase.txt and tuner_event.txt translate them to names.
const std::vector<std::pair<int, std::string>>& tuner_phase_codes();
const std::vector<std::pair<int, std::string>>& tuner_event_codes();
int tuner_code(const std::vector<std::pair<int, std::string>>& table, const std::string& name);

}  // namespace sehdr::sc
