// Every refused access of the frame path gets its precise TLM response and
// changes nothing (register-map errors: testbenches/sc/test_fpga_registers.cpp).
#include "app/sehdr_system.hpp"

#include <catch2/catch.hpp>
#include <tlm_utils/simple_initiator_socket.h>
#include <tlm_utils/simple_target_socket.h>

using namespace sehdr;

namespace {

struct Poker : sc_core::sc_module {
    tlm_utils::simple_initiator_socket<Poker> socket;
    std::function<void(Poker&)> script;
    SC_HAS_PROCESS(Poker);
    explicit Poker(sc_core::sc_module_name n) : sc_core::sc_module(n), socket("socket") { SC_THREAD(run); }
    void run() { script(*this); }
    tlm::tlm_response_status send(tlm::tlm_command cmd, std::uint64_t addr, unsigned char* data, unsigned len,
                                  unsigned char* be = nullptr, unsigned be_len = 0, unsigned width = 0,
                                  sc::FrameInfoExtension* ext = nullptr)
    {
        tlm::tlm_generic_payload gp;
        gp.set_command(cmd);
        gp.set_address(addr);
        gp.set_data_ptr(data);
        gp.set_data_length(len);
        gp.set_streaming_width(width ? width : len);
        gp.set_byte_enable_ptr(be);
        gp.set_byte_enable_length(be_len);
        gp.set_response_status(tlm::TLM_INCOMPLETE_RESPONSE);
        if (ext) gp.set_extension(ext);
        sc_core::sc_time d = sc_core::SC_ZERO_TIME;
        socket->b_transport(gp, d);
        if (ext) gp.clear_extension(ext);
        return gp.get_response_status();
    }
};

// Answers every access OK (stands in for the unused side of a module).
struct Sink : sc_core::sc_module {
    tlm_utils::simple_target_socket<Sink> socket;
    explicit Sink(sc_core::sc_module_name n) : sc_core::sc_module(n), socket("socket")
    {
        socket.register_b_transport(this, &Sink::bt);
    }
    void bt(tlm::tlm_generic_payload& gp, sc_core::sc_time&) { gp.set_response_status(tlm::TLM_OK_RESPONSE); }
};

}  // namespace

TEST_CASE("FPGA pixel port: read, unmapped row, misaligned, wrong length and byte enables are refused", "[tlm]")
{
    fpga::FrameSettings s = app::frame_settings_from(config::CoreConfig{[] {
        config::Registry r;
        config::CoreConfig c;
        config::register_core_params(r, c);
        return c;
    }()});
    sc::fpga_sequencer fpga("fpga", s, 8, 4, 8, sc_core::sc_time(1, sc_core::SC_US),
                            sc_core::sc_time(1, sc_core::SC_US));
    sc_core::sc_signal<bool> rst, gl, rd, irq, lin;
    sc_core::sc_signal<std::uint64_t> tmax;
    fpga.rst(rst);
    fpga.gl_en(gl);
    fpga.read(rd);
    fpga.frame_irq(irq);
    fpga.t_max_ps(tmax);
    fpga.linear_mode(lin);
    Sink host("host");
    fpga.host.bind(host.socket);
    Poker chip("chip");
    chip.socket.bind(fpga.pixels);
    Poker regs_master("regs_master");  // the register map is tested in test_fpga_registers.cpp
    regs_master.script = [](Poker&) {};
    regs_master.socket.bind(fpga.regs);
    std::vector<tlm::tlm_response_status> got;
    chip.script = [&](Poker& p) {
        unsigned char row[16] = {1, 2, 3, 4, 5, 6, 7, 8};
        unsigned char be[8] = {0xff, 0xff, 0, 0xff, 0xff, 0xff, 0xff, 0xff};
        got.push_back(p.send(tlm::TLM_READ_COMMAND, 0, row, 8));
        got.push_back(p.send(tlm::TLM_WRITE_COMMAND, 4 * 8, row, 8));             // row 4 of 4
        got.push_back(p.send(tlm::TLM_WRITE_COMMAND, 3, row, 8));                 // not a row start
        got.push_back(p.send(tlm::TLM_WRITE_COMMAND, 0, row, 16));                // two rows at once
        got.push_back(p.send(tlm::TLM_WRITE_COMMAND, 0, row, 8, nullptr, 0, 4));  // streaming width 4
        got.push_back(p.send(tlm::TLM_WRITE_COMMAND, 0, row, 8, be, 8));
        got.push_back(p.send(tlm::TLM_WRITE_COMMAND, 8, row, 8));  // row 1: fine
    };
    sc_core::sc_start(sc_core::sc_time(1, sc_core::SC_MS));
    REQUIRE(got.size() == 7);
    CHECK(got[0] == tlm::TLM_COMMAND_ERROR_RESPONSE);
    CHECK(got[1] == tlm::TLM_ADDRESS_ERROR_RESPONSE);
    CHECK(got[2] == tlm::TLM_ADDRESS_ERROR_RESPONSE);
    CHECK(got[3] == tlm::TLM_BURST_ERROR_RESPONSE);
    CHECK(got[4] == tlm::TLM_BURST_ERROR_RESPONSE);
    CHECK(got[5] == tlm::TLM_BYTE_ENABLE_ERROR_RESPONSE);
    CHECK(got[6] == tlm::TLM_OK_RESPONSE);
    CHECK(fpga.frames_sent() == 0);  // one good row does not make a frame
}

TEST_CASE("host frame port: transfers without metadata, reads, wrong sizes and byte enables are refused", "[tlm]")
{
    tuner::TunerConfig tc;
    tc.policy = sehdr::tuner::PolicyKind::fixed;
    sc::host_tuner host("host", std::make_unique<tuner::MetricsEngine>(8, 0, tuner::make_criterion("corr")),
                        tuner::make_policy(tc, 32, 0.1, 0.0));
    sc_core::sc_signal<bool> irq("irq", true);  // as if the FPGA had raised FRAME_IRQ
    host.frame_irq(irq);
    Sink regs("regs");
    host.regs.bind(regs.socket);
    Poker fpga("fpga");
    fpga.socket.bind(host.frames);
    std::vector<tlm::tlm_response_status> got;
    fpga.script = [&](Poker& p) {
        std::vector<unsigned char> frame(32, 7);
        unsigned char be[4] = {0xff, 0, 0xff, 0xff};
        sc::FrameInfoExtension ext;
        ext.info.frame = 0;
        ext.info.width = 8;
        ext.info.height = 4;
        ext.info.bits = 8;
        got.push_back(p.send(tlm::TLM_WRITE_COMMAND, 0, frame.data(), 32));  // no metadata
        got.push_back(p.send(tlm::TLM_READ_COMMAND, 0, frame.data(), 32, nullptr, 0, 0, &ext));
        got.push_back(p.send(tlm::TLM_WRITE_COMMAND, 0, frame.data(), 16, nullptr, 0, 0, &ext));
        got.push_back(p.send(tlm::TLM_WRITE_COMMAND, 0, frame.data(), 32, be, 4, 0, &ext));
        got.push_back(p.send(tlm::TLM_WRITE_COMMAND, 64, frame.data(), 32, nullptr, 0, 0, &ext));
        got.push_back(p.send(tlm::TLM_WRITE_COMMAND, 0, frame.data(), 32, nullptr, 0, 0, &ext));
    };
    sc_core::sc_start(sc_core::sc_time(10, sc_core::SC_MS));
    REQUIRE(got.size() == 6);
    CHECK(got[0] == tlm::TLM_ADDRESS_ERROR_RESPONSE);
    CHECK(got[1] == tlm::TLM_COMMAND_ERROR_RESPONSE);
    CHECK(got[2] == tlm::TLM_BURST_ERROR_RESPONSE);
    CHECK(got[3] == tlm::TLM_BYTE_ENABLE_ERROR_RESPONSE);
    CHECK(got[4] == tlm::TLM_ADDRESS_ERROR_RESPONSE);
    CHECK(got[5] == tlm::TLM_OK_RESPONSE);
    REQUIRE(host.frames_tuned() == 1);  // only the good frame was measured
    CHECK(host.last().metrics.sat_pixels == 0);
}
