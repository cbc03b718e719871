// FPGA register bank: register map, every TLM-2.0 error response (directly and through a
// real simple_initiator_socket -> simple_target_socket pair), RW1C, CLEAR_ERR, range
// refusal, shadow latch, frame counter and interrupt.
//
// Test cases whose name starts with "bus:" elaborate and simulate (one sc_start each; ctest
// runs every TEST_CASE in its own process). The others call the bank directly.
#include <catch2/catch.hpp>

#include "sc/fpga_register_bank.hpp"
#include "sc_test_support.hpp"

#include <systemc>
#include <tlm>
#include <tlm_utils/simple_initiator_socket.h>
#include <tlm_utils/simple_target_socket.h>

#include <array>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

using namespace sehdr::fpga;
using sc_core::SC_NS;
using sc_core::sc_time;
using sc_core::SC_ZERO_TIME;
using tlm::tlm_response_status;

namespace {

constexpr std::uint64_t NS = 1000;  // ps per ns
constexpr std::uint64_t MS = 1'000'000'000ull;

RegisterBank make_bank() { return RegisterBank(prototype_frame_settings(), "fpga.regs"); }

// ---- one access, built field by field ----
struct Access1 {
    tlm::tlm_command cmd = tlm::TLM_READ_COMMAND;
    sc_dt::uint64 addr = 0;
    std::uint32_t wdata = 0;
    unsigned int length = 4;
    unsigned int streaming_width = 0;  // 0 -> = length
    bool zero_streaming_width = false;
    std::vector<unsigned char> be;  // empty -> no byte-enable pointer
    bool null_data = false;
};

struct Result1 {
    tlm_response_status status = tlm::TLM_INCOMPLETE_RESPONSE;
    std::uint32_t rdata = 0;
    sc_time latency = SC_ZERO_TIME;
    bool dmi_allowed = true;
};

std::uint32_t le32(const unsigned char* p)
{
    return std::uint32_t{p[0]} | (std::uint32_t{p[1]} << 8) | (std::uint32_t{p[2]} << 16) | (std::uint32_t{p[3]} << 24);
}

// Fills gp from a; the buffer must outlive the call.
void build(tlm::tlm_generic_payload& gp, const Access1& a, std::array<unsigned char, 16>& buf)
{
    buf.fill(0xA5);
    if (a.cmd != tlm::TLM_READ_COMMAND)  // reads start from 0xA5 bytes, to see what the target wrote
        for (int i = 0; i < 4; ++i) buf[i] = static_cast<unsigned char>(a.wdata >> (8 * i));
    gp.set_command(a.cmd);
    gp.set_address(a.addr);
    gp.set_data_ptr(a.null_data ? nullptr : buf.data());
    gp.set_data_length(a.length);
    gp.set_streaming_width(a.zero_streaming_width ? 0 : (a.streaming_width ? a.streaming_width : a.length));
    gp.set_byte_enable_ptr(a.be.empty() ? nullptr : const_cast<unsigned char*>(a.be.data()));
    gp.set_byte_enable_length(static_cast<unsigned int>(a.be.size()));
    gp.set_dmi_allowed(true);
    gp.set_response_status(tlm::TLM_INCOMPLETE_RESPONSE);
}

Result1 access(RegisterBank& bank, const Access1& a)
{
    tlm::tlm_generic_payload gp;
    std::array<unsigned char, 16> buf{};
    build(gp, a, buf);
    Result1 r;
    r.latency = bank.transport(gp);
    r.status = gp.get_response_status();
    r.rdata = le32(buf.data());
    r.dmi_allowed = gp.is_dmi_allowed();
    return r;
}

Result1 rd(RegisterBank& bank, std::uint32_t off)
{
    Access1 a;
    a.addr = off;
    return access(bank, a);
}

Result1 wr(RegisterBank& bank, std::uint32_t off, std::uint32_t v)
{
    Access1 a;
    a.cmd = tlm::TLM_WRITE_COMMAND;
    a.addr = off;
    a.wdata = v;
    return access(bank, a);
}

// Everything observable about the bank, to prove a refused access changed nothing.
struct Snapshot {
    std::vector<std::uint32_t> regs;
    FrameSettings live, shadow;
    std::uint64_t writes, latches, frames;
    bool irq, run, busy;
    bool operator==(const Snapshot& o) const
    {
        return regs == o.regs && live == o.live && shadow == o.shadow && writes == o.writes && latches == o.latches &&
               frames == o.frames && irq == o.irq && run == o.run && busy == o.busy;
    }
};

Snapshot snap(const RegisterBank& b)
{
    Snapshot s;
    for (const auto& r : RegisterBank::map()) s.regs.push_back(b.peek(r.offset));
    s.live = b.live();
    s.shadow = b.shadow();
    s.writes = b.write_count();
    s.latches = b.latch_count();
    s.frames = b.frame_count();
    s.irq = b.irq_pending();
    s.run = b.running();
    s.busy = b.busy();
    return s;
}

// Puts the bank in a non-reset state so that "unchanged" is a meaningful check.
void dirty(RegisterBank& b)
{
    REQUIRE(wr(b, reg::T_ADJ_NS, 5'600'000).status == tlm::TLM_OK_RESPONSE);
    REQUIRE(wr(b, reg::CTRL, bits::CTRL_RUN | bits::CTRL_IRQ_EN).status == tlm::TLM_OK_RESPONSE);
    b.latch_shadow(0);
    b.frame_started();
    b.frame_done(5'600'000 * NS);
    b.frame_started();
}

// Records every SystemC report (then forwards to the test main's handler).
class ReportRecorder {
public:
    struct Entry {
        sc_core::sc_severity severity;
        std::string type, msg;
    };
    ReportRecorder() : prev_(sc_core::sc_report_handler::get_handler())
    {
        instance() = this;
        sc_core::sc_report_handler::set_handler(&ReportRecorder::handler);
    }
    ~ReportRecorder()
    {
        sc_core::sc_report_handler::set_handler(prev_);
        instance() = nullptr;
    }
    std::vector<Entry> of_type(const std::string& type) const
    {
        std::vector<Entry> out;
        for (const auto& e : entries_)
            if (e.type == type) out.push_back(e);
        return out;
    }
    std::size_t warnings() const
    {
        std::size_t n = 0;
        for (const auto& e : entries_) n += e.severity >= sc_core::SC_WARNING;
        return n;
    }

private:
    static ReportRecorder*& instance()
    {
        static ReportRecorder* p = nullptr;
        return p;
    }
    static void handler(const sc_core::sc_report& rep, const sc_core::sc_actions& act)
    {
        ReportRecorder* self = instance();
        self->entries_.push_back({rep.get_severity(), rep.get_msg_type(), rep.get_msg()});
        self->prev_(rep, act);
    }
    sc_core::sc_report_handler_proc prev_;
    std::vector<Entry> entries_;
};

// ---- the bus harness: initiator --TLM--> tiny target module forwarding to the bank ----
struct BankTarget : sc_core::sc_module {
    tlm_utils::simple_target_socket<BankTarget> socket;
    RegisterBank& bank;
    BankTarget(sc_core::sc_module_name n, RegisterBank& b) : sc_module(n), socket("socket"), bank(b)
    {
        socket.register_b_transport(this, &BankTarget::b_transport);
        socket.register_transport_dbg(this, &BankTarget::transport_dbg);
        socket.register_get_direct_mem_ptr(this, &BankTarget::get_direct_mem_ptr);
    }
    void b_transport(tlm::tlm_generic_payload& gp, sc_time& delay) { delay += bank.transport(gp); }
    // NOLINTNEXTLINE(readability-make-member-function-const): a socket callback, non-const by its signature
    unsigned int transport_dbg(tlm::tlm_generic_payload& gp) { return bank.transport_dbg(gp); }
    // NOLINTNEXTLINE(readability-make-member-function-const): a socket callback, non-const by its signature
    bool get_direct_mem_ptr(tlm::tlm_generic_payload& gp, tlm::tlm_dmi& dmi)
    {
        return bank.get_direct_mem_ptr(gp, dmi);
    }
};

struct BusRecord {
    Result1 result;
    sc_time annotated = SC_ZERO_TIME;  // delay returned by b_transport (started at 0)
    sc_time issued_at = SC_ZERO_TIME;  // simulation time when issued
    Snapshot before, after;
};

struct ScriptInitiator : sc_core::sc_module {
    tlm_utils::simple_initiator_socket<ScriptInitiator> socket;
    const RegisterBank& bank;  // observed only, to snapshot state around each access
    std::vector<Access1> script;
    std::vector<BusRecord> records;
    bool finished = false;

    SC_HAS_PROCESS(ScriptInitiator);
    ScriptInitiator(sc_core::sc_module_name n, const RegisterBank& b, std::vector<Access1> s)
        : sc_module(n), socket("socket"), bank(b), script(std::move(s))
    {
        SC_THREAD(run);
    }
    void run()
    {
        for (const auto& a : script) {
            tlm::tlm_generic_payload gp;
            std::array<unsigned char, 16> buf{};
            build(gp, a, buf);
            BusRecord rec;
            rec.before = snap(bank);
            rec.issued_at = sc_core::sc_time_stamp();
            sc_time delay = SC_ZERO_TIME;
            socket->b_transport(gp, delay);
            rec.annotated = delay;
            rec.result.status = gp.get_response_status();
            rec.result.rdata = le32(buf.data());
            rec.result.dmi_allowed = gp.is_dmi_allowed();
            rec.after = snap(bank);
            records.push_back(rec);
            wait(delay);  // loosely timed: consume the annotated delay before the next access
        }
        finished = true;
    }
};

// Elaborates initiator + target around `bank`, runs the script to completion (the one
// sc_start of this process) and returns the per-access records.
std::vector<BusRecord> run_on_bus(RegisterBank& bank, std::vector<Access1> script)
{
    BankTarget target("target", bank);
    ScriptInitiator initiator("initiator", bank, std::move(script));
    initiator.socket.bind(target.socket);
    sc_core::sc_start();
    REQUIRE(initiator.finished);
    return initiator.records;
}

Access1 read_at(sc_dt::uint64 addr)
{
    Access1 a;
    a.addr = addr;
    return a;
}
Access1 write_at(sc_dt::uint64 addr, std::uint32_t v)
{
    Access1 a;
    a.cmd = tlm::TLM_WRITE_COMMAND;
    a.addr = addr;
    a.wdata = v;
    return a;
}

// A refused bus access: given status, nothing changed, no latency consumed (decode failure).
void check_refused_on_bus(const BusRecord& r, tlm_response_status expected, bool latency_expected)
{
    CHECK(r.result.status == expected);
    CHECK(r.before == r.after);
    CHECK(r.annotated == (latency_expected ? RegisterBank::access_latency() : SC_ZERO_TIME));
    CHECK_FALSE(r.result.dmi_allowed);
}

// Asks for DMI and does a debug read through an initiator socket.
struct DmiProbe : sc_core::sc_module {
    tlm_utils::simple_initiator_socket<DmiProbe> socket;
    bool granted = true;
    unsigned int dbg_bytes = 0;
    std::uint32_t dbg_value = 0;
    tlm::tlm_dmi dmi;
    SC_HAS_PROCESS(DmiProbe);
    explicit DmiProbe(sc_core::sc_module_name n) : sc_module(n), socket("socket") { SC_THREAD(run); }
    void run()
    {
        tlm::tlm_generic_payload gp;
        unsigned char buf[4] = {};
        gp.set_command(tlm::TLM_READ_COMMAND);
        gp.set_address(reg::ID);
        gp.set_data_ptr(buf);
        gp.set_data_length(4);
        granted = socket->get_direct_mem_ptr(gp, dmi);
        dbg_bytes = socket->transport_dbg(gp);
        dbg_value = le32(buf);
    }
};

}  // namespace

// =============================================================================================
// Register map
// =============================================================================================

TEST_CASE("map: offsets are unique, 4-byte aligned, contiguous from 0 and end at MAP_SIZE", "[fpga][map]")
{
    const auto& m = RegisterBank::map();
    REQUIRE(m.size() == reg::MAP_SIZE / 4);
    for (std::size_t i = 0; i < m.size(); ++i) {
        CHECK(m[i].offset == 4 * i);
        CHECK(RegisterBank::find(m[i].offset) == &m[i]);
    }
    CHECK(RegisterBank::find(reg::MAP_SIZE) == nullptr);
    CHECK(RegisterBank::find(0x2) == nullptr);
}

TEST_CASE("map: every register reads its documented reset value with the prototype settings", "[fpga][map]")
{
    RegisterBank bank = make_bank();
    for (const auto& r : RegisterBank::map()) {
        INFO(r.name);
        const Result1 res = rd(bank, r.offset);
        CHECK(res.status == tlm::TLM_OK_RESPONSE);
        CHECK(res.rdata == r.reset);
        CHECK(bank.peek(r.offset) == r.reset);
    }
    // and the values the table quotes
    CHECK(bank.peek(reg::ID) == 0x53454844u);
    CHECK(bank.peek(reg::VERSION) == 0x00010000u);
    CHECK(bank.peek(reg::CTRL) == 0x1u);
    CHECK(bank.peek(reg::T_MAX_NS) == 100'000'000u);
    CHECK(bank.peek(reg::PULSE_WIDTH_NS) == 1'000u);
    CHECK(bank.peek(reg::FRAME_PERIOD_NS) == 110'000'000u);
    CHECK(bank.peek(reg::ERR_INFO) == ERR_INFO_NONE);
    CHECK(bank.running());
    CHECK_FALSE(bank.irq_pending());
    CHECK(bank.shadow() == prototype_frame_settings());
}

TEST_CASE("map: settings-derived reset values come from the constructor's FrameSettings", "[fpga][map]")
{
    FrameSettings s;
    s.t_adj_ps = 12'800'000 * NS;
    s.t_max_ps = 50 * MS;
    s.pulse_width_ps = 7'400 * NS;
    s.frame_period_ps = 60 * MS;
    s.linear_test_mode = true;
    RegisterBank bank(s, "fpga.regs");
    CHECK(bank.peek(reg::T_ADJ_NS) == 12'800'000u);
    CHECK(bank.peek(reg::T_MAX_NS) == 50'000'000u);
    CHECK(bank.peek(reg::PULSE_WIDTH_NS) == 7'400u);
    CHECK(bank.peek(reg::FRAME_PERIOD_NS) == 60'000'000u);
    CHECK(bank.peek(reg::CTRL) == (bits::CTRL_RUN | bits::CTRL_LINEAR_TEST_MODE));
    CHECK(bank.peek(reg::SHADOW_T_ADJ_NS) == 12'800'000u);
    CHECK(bank.shadow() == s);
    CHECK(bank.live() == s);
    for (const auto& r : RegisterBank::map())
        if (!r.reset_from_settings) {
            INFO(r.name);
            CHECK(bank.peek(r.offset) == r.reset);
        }
}

TEST_CASE("map: the constructor rejects reset values that are not whole ns, out of range or inconsistent",
          "[fpga][map]")
{
    const FrameSettings good = prototype_frame_settings();
    auto with = [&](auto f) {
        FrameSettings s = good;
        f(s);
        return s;
    };
    CHECK_NOTHROW(RegisterBank(good, "x"));
    CHECK_THROWS_WITH(RegisterBank(with([](FrameSettings& s) { s.t_adj_ps = 1500; }), "x"),
                      Catch::Contains("T_ADJ_NS") && Catch::Contains("whole number of ns"));
    CHECK_THROWS_WITH(RegisterBank(with([](FrameSettings& s) { s.t_max_ps = 500 * NS; }), "x"),
                      Catch::Contains("T_MAX_NS") && Catch::Contains("outside"));
    CHECK_THROWS_WITH(RegisterBank(with([](FrameSettings& s) { s.pulse_width_ps = 0; }), "x"),
                      Catch::Contains("PULSE_WIDTH_NS"));
    CHECK_THROWS_WITH(RegisterBank(with([](FrameSettings& s) { s.t_adj_ps = 4'000'000'001ull * NS; }), "x"),
                      Catch::Contains("T_ADJ_NS"));
    CHECK_THROWS_WITH(RegisterBank(with([](FrameSettings& s) { s.frame_period_ps = 90 * MS; }), "x"),
                      Catch::Contains("FRAME_PERIOD_NS"));
    CHECK_THROWS_WITH(RegisterBank(with([](FrameSettings& s) { s.t_adj_ps = 1'000 * NS; }), "x"),
                      Catch::Contains("PULSE_WIDTH_NS") && Catch::Contains("T_ADJ_NS"));
}

TEST_CASE("doc: docs/models/fpga_registers.md embeds the register table generated from map()", "[fpga][doc]")
{
    const std::string path = std::string(SEHDR_SOURCE_DIR) + "/docs/models/fpga_registers.md";
    std::ifstream in(path);
    REQUIRE(in.good());
    std::stringstream ss;
    ss << in.rdbuf();
    const std::string doc = ss.str();
    INFO("regenerate the table with RegisterBank::map_markdown():\n" << RegisterBank::map_markdown());
    CHECK(doc.find(RegisterBank::map_markdown()) != std::string::npos);
}

// =============================================================================================
// Successful accesses
// =============================================================================================

TEST_CASE("access: a successful read is little-endian, OK, costs one 10 ns beat and clears dmi_allowed",
          "[fpga][access]")
{
    RegisterBank bank = make_bank();
    tlm::tlm_generic_payload gp;
    std::array<unsigned char, 16> buf{};
    Access1 a = read_at(reg::ID);
    build(gp, a, buf);
    const sc_time lat = bank.transport(gp);
    CHECK(gp.get_response_status() == tlm::TLM_OK_RESPONSE);
    CHECK(lat == sc_time(10, SC_NS));
    CHECK(lat == RegisterBank::access_latency());
    CHECK(buf[0] == 0x44);  // 'D'
    CHECK(buf[1] == 0x48);  // 'H'
    CHECK(buf[2] == 0x45);  // 'E'
    CHECK(buf[3] == 0x53);  // 'S'
    CHECK(buf[4] == 0xA5);  // nothing beyond the 4 bytes written
    CHECK_FALSE(gp.is_dmi_allowed());
}

TEST_CASE("access: RW registers accept and read back their range limits", "[fpga][access]")
{
    RegisterBank bank = make_bank();
    for (const auto& r : RegisterBank::map()) {
        if (r.access != Access::RW || r.is_bitfield) continue;
        for (std::uint32_t v : {r.min, r.max}) {
            INFO(r.name << " = " << v);
            const Result1 w = wr(bank, r.offset, v);
            CHECK(w.status == tlm::TLM_OK_RESPONSE);
            CHECK(w.latency == RegisterBank::access_latency());
            CHECK(rd(bank, r.offset).rdata == v);
        }
    }
    CHECK(bank.live().t_adj_ps == 4'000'000'000ull * NS);  // ns -> ps without 32-bit overflow
    CHECK((bank.peek(reg::STATUS) & bits::STATUS_ERR_RANGE) == 0);
}

TEST_CASE("access: CTRL bits RUN, IRQ_EN and LINEAR_TEST_MODE read back and act", "[fpga][access]")
{
    RegisterBank bank = make_bank();
    REQUIRE(wr(bank, reg::CTRL, 0).status == tlm::TLM_OK_RESPONSE);
    CHECK_FALSE(bank.running());
    CHECK(bank.peek(reg::CTRL) == 0u);
    REQUIRE(wr(bank, reg::CTRL, bits::CTRL_RUN | bits::CTRL_IRQ_EN | bits::CTRL_LINEAR_TEST_MODE).status ==
            tlm::TLM_OK_RESPONSE);
    CHECK(bank.running());
    CHECK(bank.peek(reg::CTRL) == 0x7u);
    CHECK(bank.live().linear_test_mode);
    CHECK_FALSE(bank.shadow().linear_test_mode);  // frame-shaping: waits for the latch
    CHECK(bank.latch_shadow(0).linear_test_mode);
}

TEST_CASE("access: write_count counts applied writes only", "[fpga][access]")
{
    sehdr::testing::expect_sc_report("sehdr/fpga/range");
    RegisterBank bank = make_bank();
    CHECK(bank.write_count() == 0);
    wr(bank, reg::T_ADJ_NS, 800'000);
    wr(bank, reg::IRQ_STATUS, 0);             // applied (clears nothing)
    rd(bank, reg::T_ADJ_NS);                  // reads do not count
    wr(bank, reg::ID, 1);                     // refused: RO
    wr(bank, reg::T_ADJ_NS, 4'000'000'001u);  // refused: range
    wr(bank, 0x40, 1);                        // refused: unmapped
    CHECK(bank.write_count() == 2);
    CHECK(bank.refused_count() == 3);
}

// =============================================================================================
// Error responses, bank called directly
// =============================================================================================

TEST_CASE("error: an unmapped address gets TLM_ADDRESS_ERROR_RESPONSE and changes nothing", "[fpga][error]")
{
    RegisterBank bank = make_bank();
    dirty(bank);
    const Snapshot before = snap(bank);
    for (sc_dt::uint64 addr :
         {sc_dt::uint64{reg::MAP_SIZE}, sc_dt::uint64{0x100}, sc_dt::uint64{1} << 32, ~sc_dt::uint64{3}}) {
        INFO("address 0x" << std::hex << addr);
        for (auto cmd : {tlm::TLM_READ_COMMAND, tlm::TLM_WRITE_COMMAND, tlm::TLM_IGNORE_COMMAND}) {
            Access1 a = read_at(addr);
            a.cmd = cmd;
            const Result1 r = access(bank, a);
            CHECK(r.status == tlm::TLM_ADDRESS_ERROR_RESPONSE);
            CHECK(r.latency == SC_ZERO_TIME);
            if (cmd == tlm::TLM_READ_COMMAND) CHECK(r.rdata == 0xA5A5A5A5u);  // read buffer untouched
        }
    }
    CHECK(snap(bank) == before);
}

TEST_CASE("error: a misaligned address gets TLM_ADDRESS_ERROR_RESPONSE and changes nothing", "[fpga][error]")
{
    RegisterBank bank = make_bank();
    dirty(bank);
    const Snapshot before = snap(bank);
    for (sc_dt::uint64 addr : {0x1, 0x2, 0x3, 0x11, 0x12, 0x13}) {
        INFO("address 0x" << std::hex << addr);
        CHECK(access(bank, read_at(addr)).status == tlm::TLM_ADDRESS_ERROR_RESPONSE);
        CHECK(access(bank, write_at(addr, 0)).status == tlm::TLM_ADDRESS_ERROR_RESPONSE);
        Access1 half = write_at(addr, 0);  // a 16-bit access at a half-word is refused on the address too
        half.length = 2;
        CHECK(access(bank, half).status == tlm::TLM_ADDRESS_ERROR_RESPONSE);
    }
    CHECK(snap(bank) == before);
}

TEST_CASE("error: a write to a read-only register gets TLM_COMMAND_ERROR_RESPONSE and changes nothing", "[fpga][error]")
{
    RegisterBank bank = make_bank();
    dirty(bank);
    const Snapshot before = snap(bank);
    int ro = 0;
    for (const auto& r : RegisterBank::map()) {
        if (r.access != Access::RO) continue;
        ++ro;
        INFO(r.name);
        const Result1 w = wr(bank, r.offset, 0);
        CHECK(w.status == tlm::TLM_COMMAND_ERROR_RESPONSE);
        CHECK(w.latency == RegisterBank::access_latency());  // decoded: the register answered
        CHECK(wr(bank, r.offset, 0xFFFFFFFFu).status == tlm::TLM_COMMAND_ERROR_RESPONSE);
    }
    CHECK(ro == 7);  // ID VERSION STATUS FRAME_COUNT LAST_T_ADJ_NS SHADOW_T_ADJ_NS ERR_INFO
    CHECK(snap(bank) == before);
    CHECK((bank.peek(reg::STATUS) & bits::STATUS_ERR_RANGE) == 0);  // not a range error
    CHECK(bank.peek(reg::ERR_INFO) == ERR_INFO_NONE);
}

TEST_CASE("error: an unsupported command gets TLM_COMMAND_ERROR_RESPONSE and changes nothing", "[fpga][error]")
{
    RegisterBank bank = make_bank();
    dirty(bank);
    const Snapshot before = snap(bank);
    Access1 a = write_at(reg::T_ADJ_NS, 1);
    a.cmd = static_cast<tlm::tlm_command>(3);  // not READ, WRITE or IGNORE
    const Result1 r = access(bank, a);
    CHECK(r.status == tlm::TLM_COMMAND_ERROR_RESPONSE);
    CHECK(r.latency == SC_ZERO_TIME);
    a.addr = 0x1000;  // the command is checked first
    CHECK(access(bank, a).status == tlm::TLM_COMMAND_ERROR_RESPONSE);
    CHECK(snap(bank) == before);
}

TEST_CASE("error: TLM_IGNORE_COMMAND is decoded like an access, answered OK and changes nothing", "[fpga][error]")
{
    RegisterBank bank = make_bank();
    dirty(bank);
    const Snapshot before = snap(bank);
    Access1 a = write_at(reg::T_ADJ_NS, 4'000'000'001u);  // would be a range error as a write
    a.cmd = tlm::TLM_IGNORE_COMMAND;
    Result1 r = access(bank, a);
    CHECK(r.status == tlm::TLM_OK_RESPONSE);
    CHECK(r.latency == SC_ZERO_TIME);
    CHECK(r.rdata == 4'000'000'001u);  // data array not touched
    a.addr = reg::ID;                  // read-only: no write is attempted, so OK
    CHECK(access(bank, a).status == tlm::TLM_OK_RESPONSE);
    a.null_data = true;  // the data pointer is not used
    CHECK(access(bank, a).status == tlm::TLM_OK_RESPONSE);
    a.null_data = false;
    a.length = 8;  // but the decode checks apply
    CHECK(access(bank, a).status == tlm::TLM_BURST_ERROR_RESPONSE);
    CHECK(snap(bank) == before);
}

TEST_CASE("error: a data length other than 4 gets TLM_BURST_ERROR_RESPONSE and changes nothing", "[fpga][error]")
{
    RegisterBank bank = make_bank();
    dirty(bank);
    const Snapshot before = snap(bank);
    for (unsigned int len : {0u, 1u, 2u, 3u, 5u, 8u, 16u}) {
        INFO("length " << len);
        Access1 w = write_at(reg::T_ADJ_NS, 1);
        w.length = len;
        Result1 r = access(bank, w);
        CHECK(r.status == tlm::TLM_BURST_ERROR_RESPONSE);
        CHECK(r.latency == SC_ZERO_TIME);
        Access1 rdl = read_at(reg::T_ADJ_NS);
        rdl.length = len;
        r = access(bank, rdl);
        CHECK(r.status == tlm::TLM_BURST_ERROR_RESPONSE);
        CHECK(r.rdata == 0xA5A5A5A5u);
    }
    CHECK(snap(bank) == before);
}

TEST_CASE("error: a streaming width below the length gets TLM_BURST_ERROR_RESPONSE and changes nothing",
          "[fpga][error]")
{
    RegisterBank bank = make_bank();
    dirty(bank);
    const Snapshot before = snap(bank);
    for (unsigned int sw : {1u, 2u, 3u}) {
        Access1 w = write_at(reg::T_ADJ_NS, 1);
        w.streaming_width = sw;
        CHECK(access(bank, w).status == tlm::TLM_BURST_ERROR_RESPONSE);
    }
    Access1 zero = write_at(reg::T_ADJ_NS, 1);
    zero.zero_streaming_width = true;
    CHECK(access(bank, zero).status == tlm::TLM_BURST_ERROR_RESPONSE);
    CHECK(snap(bank) == before);
    Access1 wide = write_at(reg::T_ADJ_NS, 1);  // streaming width >= length: no streaming, accepted
    wide.streaming_width = 64;
    CHECK(access(bank, wide).status == tlm::TLM_OK_RESPONSE);
    CHECK(bank.peek(reg::T_ADJ_NS) == 1u);
}

TEST_CASE("error: byte enables not all 0xFF get TLM_BYTE_ENABLE_ERROR_RESPONSE and change nothing", "[fpga][error]")
{
    RegisterBank bank = make_bank();
    dirty(bank);
    const Snapshot before = snap(bank);
    const std::vector<std::vector<unsigned char>> bad = {
        {0x00, 0xFF, 0xFF, 0xFF}, {0xFF, 0xFF, 0xFF, 0x00}, {0xFF, 0xFF, 0x00, 0x00},
        {0x0F, 0xFF, 0xFF, 0xFF}, {0x00, 0x00, 0x00, 0x00}, {0xFF, 0x00},  // cyclic: bytes 1, 3 off
    };
    for (const auto& be : bad) {
        Access1 w = write_at(reg::T_ADJ_NS, 1);
        w.be = be;
        const Result1 r = access(bank, w);
        CHECK(r.status == tlm::TLM_BYTE_ENABLE_ERROR_RESPONSE);
        CHECK(r.latency == SC_ZERO_TIME);
        Access1 rr = read_at(reg::T_ADJ_NS);
        rr.be = be;
        CHECK(access(bank, rr).status == tlm::TLM_BYTE_ENABLE_ERROR_RESPONSE);
    }
    // a byte-enable pointer with length 0 is malformed
    tlm::tlm_generic_payload gp;
    std::array<unsigned char, 16> buf{};
    build(gp, write_at(reg::T_ADJ_NS, 1), buf);
    unsigned char ff[4] = {0xFF, 0xFF, 0xFF, 0xFF};
    gp.set_byte_enable_ptr(ff);
    gp.set_byte_enable_length(0);
    bank.transport(gp);
    CHECK(gp.get_response_status() == tlm::TLM_BYTE_ENABLE_ERROR_RESPONSE);
    CHECK(snap(bank) == before);
}

TEST_CASE("error: byte enables that enable all 4 bytes are accepted, cyclically too", "[fpga][error]")
{
    RegisterBank bank = make_bank();
    Access1 w = write_at(reg::T_ADJ_NS, 800'000);
    w.be = {0xFF, 0xFF, 0xFF, 0xFF};
    CHECK(access(bank, w).status == tlm::TLM_OK_RESPONSE);
    w.wdata = 1'600'000;
    w.be = {0xFF};
    CHECK(access(bank, w).status == tlm::TLM_OK_RESPONSE);
    CHECK(bank.peek(reg::T_ADJ_NS) == 1'600'000u);
}

TEST_CASE("error: a null data pointer gets TLM_GENERIC_ERROR_RESPONSE and changes nothing", "[fpga][error]")
{
    RegisterBank bank = make_bank();
    dirty(bank);
    const Snapshot before = snap(bank);
    Access1 w = write_at(reg::T_ADJ_NS, 1);
    w.null_data = true;
    CHECK(access(bank, w).status == tlm::TLM_GENERIC_ERROR_RESPONSE);
    Access1 r = read_at(reg::T_ADJ_NS);
    r.null_data = true;
    CHECK(access(bank, r).status == tlm::TLM_GENERIC_ERROR_RESPONSE);
    CHECK(snap(bank) == before);
}

TEST_CASE("error: checks apply in the documented order", "[fpga][error]")
{
    RegisterBank bank = make_bank();
    // unmapped + bad length + bad byte enables -> address
    Access1 a = write_at(0x100, 1);
    a.length = 2;
    a.be = {0x00};
    CHECK(access(bank, a).status == tlm::TLM_ADDRESS_ERROR_RESPONSE);
    // mapped, bad length + bad byte enables -> burst
    a.addr = reg::T_ADJ_NS;
    CHECK(access(bank, a).status == tlm::TLM_BURST_ERROR_RESPONSE);
    // length ok, bad byte enables, read-only target -> byte enable
    a.addr = reg::ID;
    a.length = 4;
    CHECK(access(bank, a).status == tlm::TLM_BYTE_ENABLE_ERROR_RESPONSE);
    // read-only + an out-of-range-looking value -> command
    CHECK(wr(bank, reg::STATUS, 0xFFFFFFFFu).status == tlm::TLM_COMMAND_ERROR_RESPONSE);
}

TEST_CASE("error: DMI is not supported", "[fpga][error]")
{
    RegisterBank bank = make_bank();
    tlm::tlm_generic_payload gp;
    gp.set_address(reg::T_ADJ_NS);
    gp.set_command(tlm::TLM_READ_COMMAND);
    tlm::tlm_dmi dmi;
    dmi.allow_read_write();
    CHECK_FALSE(bank.get_direct_mem_ptr(gp, dmi));
    CHECK(dmi.get_granted_access() == tlm::tlm_dmi::DMI_ACCESS_NONE);
    CHECK(dmi.get_dmi_ptr() == nullptr);
    CHECK(dmi.get_start_address() == 0);
    CHECK(dmi.get_end_address() == ~sc_dt::uint64{0});
    CHECK(wr(bank, reg::T_ADJ_NS, 1).dmi_allowed == false);
}

TEST_CASE("error: every kind of refused access, in sequence, leaves the bank exactly as it was", "[fpga][error]")
{
    RegisterBank bank = make_bank();
    dirty(bank);
    const Snapshot before = snap(bank);
    std::vector<Access1> bad;
    bad.push_back(read_at(reg::MAP_SIZE));
    bad.push_back(write_at(0x7, 1));
    bad.push_back(write_at(reg::FRAME_COUNT, 0));
    Access1 a = write_at(reg::T_MAX_NS, 1'000);
    a.cmd = static_cast<tlm::tlm_command>(3);
    bad.push_back(a);
    a = write_at(reg::T_MAX_NS, 1'000);
    a.length = 8;
    bad.push_back(a);
    a = write_at(reg::T_MAX_NS, 1'000);
    a.streaming_width = 2;
    bad.push_back(a);
    a = write_at(reg::T_MAX_NS, 1'000);
    a.be = {0xFF, 0xFF, 0xFF, 0x00};
    bad.push_back(a);
    a = write_at(reg::T_MAX_NS, 1'000);
    a.null_data = true;
    bad.push_back(a);
    for (const auto& b : bad) CHECK(access(bank, b).status != tlm::TLM_OK_RESPONSE);
    CHECK(snap(bank) == before);
    CHECK(bank.refused_count() == bad.size());
}

// =============================================================================================
// Range refusal
// =============================================================================================

TEST_CASE("range: an out-of-range value is refused: GENERIC_ERROR, ERR_RANGE, ERR_INFO, warning, value kept",
          "[fpga][range]")
{
    sehdr::testing::expect_sc_report("sehdr/fpga/range");
    RegisterBank bank = make_bank();
    REQUIRE(wr(bank, reg::T_ADJ_NS, 5'600'000).status == tlm::TLM_OK_RESPONSE);
    const FrameSettings live = bank.live();
    const std::uint64_t writes = bank.write_count();
    ReportRecorder rec;
    const Result1 r = wr(bank, reg::T_ADJ_NS, 4'000'000'001u);
    CHECK(r.status == tlm::TLM_GENERIC_ERROR_RESPONSE);
    CHECK(r.latency == RegisterBank::access_latency());
    CHECK(bank.peek(reg::T_ADJ_NS) == 5'600'000u);
    CHECK(bank.live() == live);
    CHECK(bank.write_count() == writes);
    CHECK((bank.peek(reg::STATUS) & bits::STATUS_ERR_RANGE) != 0);
    CHECK(bank.peek(reg::ERR_INFO) == reg::T_ADJ_NS);
    const auto w = rec.of_type("sehdr/fpga/range");
    REQUIRE(w.size() == 1);
    CHECK(w[0].severity == sc_core::SC_WARNING);
    CHECK_THAT(w[0].msg, Catch::Contains("fpga.regs") && Catch::Contains("T_ADJ_NS") && Catch::Contains("4000000001") &&
                             Catch::Contains("0 .. 4000000000"));
    CHECK(rec.warnings() == 1);
}

TEST_CASE("range: values below a register's minimum are refused", "[fpga][range]")
{
    sehdr::testing::expect_sc_report("sehdr/fpga/range");
    RegisterBank bank = make_bank();
    ReportRecorder rec;
    CHECK(wr(bank, reg::T_MAX_NS, 999).status == tlm::TLM_GENERIC_ERROR_RESPONSE);
    CHECK(bank.peek(reg::ERR_INFO) == reg::T_MAX_NS);
    CHECK(wr(bank, reg::PULSE_WIDTH_NS, 0).status == tlm::TLM_GENERIC_ERROR_RESPONSE);
    CHECK(bank.peek(reg::ERR_INFO) == reg::PULSE_WIDTH_NS);  // the last refused write
    CHECK(wr(bank, reg::PULSE_WIDTH_NS, 1'000'000'001u).status == tlm::TLM_GENERIC_ERROR_RESPONSE);
    CHECK(wr(bank, reg::FRAME_PERIOD_NS, 999).status == tlm::TLM_GENERIC_ERROR_RESPONSE);
    CHECK(bank.peek(reg::ERR_INFO) == reg::FRAME_PERIOD_NS);
    CHECK(bank.live() == prototype_frame_settings());
    CHECK(rec.of_type("sehdr/fpga/range").size() == 4);
}

TEST_CASE("range: writing 1 to a reserved CTRL bit is refused and applies none of the write", "[fpga][range]")
{
    sehdr::testing::expect_sc_report("sehdr/fpga/range");
    RegisterBank bank = make_bank();
    ReportRecorder rec;
    // RUN off + IRQ_EN on + a reserved bit: nothing of it is applied
    CHECK(wr(bank, reg::CTRL, bits::CTRL_IRQ_EN | (1u << 4)).status == tlm::TLM_GENERIC_ERROR_RESPONSE);
    CHECK(bank.peek(reg::CTRL) == bits::CTRL_RUN);
    CHECK(bank.running());
    CHECK(bank.peek(reg::ERR_INFO) == reg::CTRL);
    CHECK((bank.peek(reg::STATUS) & bits::STATUS_ERR_RANGE) != 0);
    CHECK(wr(bank, reg::CTRL, 0x80000000u | bits::CTRL_RUN).status == tlm::TLM_GENERIC_ERROR_RESPONSE);
    const auto w = rec.of_type("sehdr/fpga/range");
    REQUIRE(w.size() == 2);
    CHECK_THAT(w[0].msg, Catch::Contains("CTRL") && Catch::Contains("reserved"));
}

TEST_CASE("range: writing 1 to a reserved IRQ_STATUS bit is refused and clears nothing", "[fpga][range]")
{
    sehdr::testing::expect_sc_report("sehdr/fpga/range");
    RegisterBank bank = make_bank();
    bank.frame_started();
    bank.frame_done(0);
    CHECK(wr(bank, reg::IRQ_STATUS, 0x3).status == tlm::TLM_GENERIC_ERROR_RESPONSE);
    CHECK(bank.peek(reg::IRQ_STATUS) == bits::IRQ_FRAME_DONE);
    CHECK(bank.peek(reg::ERR_INFO) == reg::IRQ_STATUS);
}

// =============================================================================================
// RW1C and CLEAR_ERR
// =============================================================================================

TEST_CASE("rw1c: writing 1 to IRQ_STATUS.FRAME_DONE clears it, writing 0 leaves it", "[fpga][irq]")
{
    RegisterBank bank = make_bank();
    bank.frame_started();
    bank.frame_done(0);
    REQUIRE(bank.peek(reg::IRQ_STATUS) == bits::IRQ_FRAME_DONE);
    CHECK(wr(bank, reg::IRQ_STATUS, 0).status == tlm::TLM_OK_RESPONSE);
    CHECK(bank.peek(reg::IRQ_STATUS) == bits::IRQ_FRAME_DONE);
    CHECK(wr(bank, reg::IRQ_STATUS, bits::IRQ_FRAME_DONE).status == tlm::TLM_OK_RESPONSE);
    CHECK(bank.peek(reg::IRQ_STATUS) == 0u);
    CHECK(wr(bank, reg::IRQ_STATUS, bits::IRQ_FRAME_DONE).status == tlm::TLM_OK_RESPONSE);  // idempotent
    CHECK(bank.peek(reg::IRQ_STATUS) == 0u);
}

TEST_CASE("clear_err: CTRL.CLEAR_ERR clears the sticky flags and ERR_INFO and reads back 0", "[fpga][status]")
{
    sehdr::testing::expect_sc_report("sehdr/fpga/");
    RegisterBank bank = make_bank();
    wr(bank, reg::T_ADJ_NS, 4'000'000'001u);     // refused: ERR_RANGE
    wr(bank, reg::PULSE_WIDTH_NS, 200'000'000);  // accepted (T_ADJ = 0: no pulse-width rule)
    wr(bank, reg::T_ADJ_NS, 100'000'000);        // accepted: now PULSE_WIDTH >= T_ADJ > 0
    bank.latch_shadow(0);                        // ERR_CONSISTENCY
    REQUIRE(bank.peek(reg::STATUS) == (bits::STATUS_ERR_RANGE | bits::STATUS_ERR_CONSISTENCY));
    REQUIRE(bank.peek(reg::ERR_INFO) == reg::T_ADJ_NS);
    bank.frame_started();  // BUSY is not an error flag
    // the write carries the bits the host wants in CTRL: here IRQ_EN on, RUN off
    CHECK(wr(bank, reg::CTRL, bits::CTRL_CLEAR_ERR | bits::CTRL_IRQ_EN).status == tlm::TLM_OK_RESPONSE);
    CHECK(bank.peek(reg::STATUS) == bits::STATUS_BUSY);
    CHECK(bank.peek(reg::ERR_INFO) == ERR_INFO_NONE);
    CHECK(bank.peek(reg::CTRL) == bits::CTRL_IRQ_EN);  // CLEAR_ERR self-clears
    CHECK_FALSE(bank.running());
}

// =============================================================================================
// Shadow latch
// =============================================================================================

TEST_CASE("shadow: writes after a latch do not reach the shadow until the next latch", "[fpga][shadow]")
{
    RegisterBank bank = make_bank();
    REQUIRE(wr(bank, reg::T_ADJ_NS, 800'000).status == tlm::TLM_OK_RESPONSE);
    CHECK(bank.shadow().t_adj_ps == 0);  // before any latch: the reset values
    CHECK(bank.peek(reg::SHADOW_T_ADJ_NS) == 0u);
    FrameSettings s = bank.latch_shadow(1 * MS);
    CHECK(s.t_adj_ps == 800'000 * NS);
    CHECK(bank.peek(reg::SHADOW_T_ADJ_NS) == 800'000u);
    // the host's next write lands mid-frame
    REQUIRE(wr(bank, reg::T_ADJ_NS, 1'600'000).status == tlm::TLM_OK_RESPONSE);
    REQUIRE(wr(bank, reg::T_MAX_NS, 90'000'000).status == tlm::TLM_OK_RESPONSE);
    REQUIRE(wr(bank, reg::CTRL, bits::CTRL_RUN | bits::CTRL_LINEAR_TEST_MODE).status == tlm::TLM_OK_RESPONSE);
    CHECK(bank.shadow() == s);
    CHECK(bank.shadow().t_max_ps == 100 * MS);
    CHECK(bank.peek(reg::SHADOW_T_ADJ_NS) == 800'000u);
    CHECK(bank.peek(reg::T_ADJ_NS) == 1'600'000u);  // the live register shows the write
    // next frame start
    s = bank.latch_shadow(1 * MS);
    CHECK(s.t_adj_ps == 1'600'000 * NS);
    CHECK(s.t_max_ps == 90 * MS);
    CHECK(s.linear_test_mode);
    CHECK(bank.shadow() == s);
    CHECK(bank.peek(reg::SHADOW_T_ADJ_NS) == 1'600'000u);
    CHECK(bank.latch_count() == 2);
    CHECK((bank.peek(reg::STATUS) & bits::STATUS_ERR_CONSISTENCY) == 0);
}

TEST_CASE("shadow: a pulse width not below T_ADJ keeps the previous shadow, flags and warns", "[fpga][shadow]")
{
    sehdr::testing::expect_sc_report("sehdr/fpga/consistency");
    RegisterBank bank = make_bank();
    REQUIRE(wr(bank, reg::T_ADJ_NS, 5'600'000).status == tlm::TLM_OK_RESPONSE);
    const FrameSettings good = bank.latch_shadow(1 * MS);
    REQUIRE(wr(bank, reg::T_ADJ_NS, 10'000).status == tlm::TLM_OK_RESPONSE);
    REQUIRE(wr(bank, reg::PULSE_WIDTH_NS, 10'000).status == tlm::TLM_OK_RESPONSE);  // = T_ADJ
    ReportRecorder rec;
    const FrameSettings s = bank.latch_shadow(1 * MS);
    CHECK(s == good);
    CHECK(bank.shadow() == good);
    CHECK(bank.peek(reg::SHADOW_T_ADJ_NS) == 5'600'000u);
    CHECK((bank.peek(reg::STATUS) & bits::STATUS_ERR_CONSISTENCY) != 0);
    CHECK(bank.latch_count() == 1);
    const auto w = rec.of_type("sehdr/fpga/consistency");
    REQUIRE(w.size() == 1);
    CHECK(w[0].severity == sc_core::SC_WARNING);
    CHECK_THAT(w[0].msg, Catch::Contains("PULSE_WIDTH_NS = 10000 ns") && Catch::Contains("T_ADJ_NS = 10000 ns") &&
                             Catch::Contains("fpga.regs"));
    // the live registers keep what the host wrote (the host can read and fix them)
    CHECK(bank.peek(reg::PULSE_WIDTH_NS) == 10'000u);
}

TEST_CASE("shadow: T_MAX plus readout beyond the frame period keeps the previous shadow, flags and warns",
          "[fpga][shadow]")
{
    sehdr::testing::expect_sc_report("sehdr/fpga/consistency");
    RegisterBank bank = make_bank();
    const FrameSettings good = bank.latch_shadow(10 * MS);  // 100 + 10 <= 110 ms: accepted
    REQUIRE((bank.peek(reg::STATUS) & bits::STATUS_ERR_CONSISTENCY) == 0);
    REQUIRE(wr(bank, reg::T_ADJ_NS, 800'000).status == tlm::TLM_OK_RESPONSE);
    ReportRecorder rec;
    const FrameSettings s = bank.latch_shadow(10 * MS + 1);  // 1 ps too long
    CHECK(s == good);
    CHECK(s.t_adj_ps == 0);
    CHECK((bank.peek(reg::STATUS) & bits::STATUS_ERR_CONSISTENCY) != 0);
    const auto w = rec.of_type("sehdr/fpga/consistency");
    REQUIRE(w.size() == 1);
    CHECK_THAT(w[0].msg, Catch::Contains("T_MAX_NS = 100000000 ns") &&
                             Catch::Contains("readout time 10000000.001 ns") &&
                             Catch::Contains("FRAME_PERIOD_NS = 110000000 ns"));
    // once fixed, the next latch takes the live values (the flag stays until CLEAR_ERR)
    REQUIRE(wr(bank, reg::FRAME_PERIOD_NS, 120'000'000).status == tlm::TLM_OK_RESPONSE);
    CHECK(bank.latch_shadow(10 * MS + 1).t_adj_ps == 800'000 * NS);
    CHECK((bank.peek(reg::STATUS) & bits::STATUS_ERR_CONSISTENCY) != 0);
}

TEST_CASE("shadow: T_ADJ = 0 ignores the pulse width and T_ADJ >= T_MAX is a valid no-pulse frame", "[fpga][shadow]")
{
    RegisterBank bank = make_bank();
    REQUIRE(wr(bank, reg::PULSE_WIDTH_NS, 1'000'000'000).status == tlm::TLM_OK_RESPONSE);  // T_ADJ = 0
    CHECK(bank.latch_shadow(0).pulse_width_ps == 1'000'000'000ull * NS);
    REQUIRE(wr(bank, reg::PULSE_WIDTH_NS, 1'000).status == tlm::TLM_OK_RESPONSE);
    REQUIRE(wr(bank, reg::T_ADJ_NS, 4'000'000'000u).status == tlm::TLM_OK_RESPONSE);
    CHECK(bank.latch_shadow(0).t_adj_ps == 4'000'000'000ull * NS);
    CHECK(bank.peek(reg::STATUS) == 0u);
    CHECK(RegisterBank::consistency_problems(bank.live(), 0).empty());
}

TEST_CASE("shadow: consistency_problems names every violated rule", "[fpga][shadow]")
{
    FrameSettings s;
    s.t_adj_ps = 5 * NS;
    s.t_max_ps = 0;
    s.pulse_width_ps = 0;
    s.frame_period_ps = 0;
    auto p = RegisterBank::consistency_problems(s, 0);
    REQUIRE(p.size() == 2);  // T_MAX = 0, PULSE_WIDTH = 0 (then pw < T_ADJ and 0 + 0 <= 0 hold)
    CHECK_THAT(p[0], Catch::Contains("T_MAX_NS"));
    CHECK_THAT(p[1], Catch::Contains("PULSE_WIDTH_NS"));
    s.pulse_width_ps = 5 * NS;
    s.t_max_ps = 10 * NS;
    p = RegisterBank::consistency_problems(s, 1);
    REQUIRE(p.size() == 2);
    CHECK_THAT(p[0], Catch::Contains("PULSE_WIDTH_NS = 5 ns") && Catch::Contains("T_ADJ_NS = 5 ns"));
    CHECK_THAT(p[1], Catch::Contains("FRAME_PERIOD_NS = 0 ns"));
}

// =============================================================================================
// Frame counter, LAST_T_ADJ, BUSY, interrupt
// =============================================================================================

TEST_CASE("frame: frame_done counts frames, records LAST_T_ADJ and toggles BUSY", "[fpga][frame]")
{
    RegisterBank bank = make_bank();
    CHECK(bank.peek(reg::FRAME_COUNT) == 0u);
    bank.frame_started();
    CHECK(bank.peek(reg::STATUS) == bits::STATUS_BUSY);
    CHECK(bank.busy());
    CHECK(bank.peek(reg::FRAME_COUNT) == 0u);  // counts completed frames
    bank.frame_done(5'600'000 * NS);
    CHECK_FALSE(bank.busy());
    CHECK(bank.peek(reg::STATUS) == 0u);
    CHECK(bank.peek(reg::FRAME_COUNT) == 1u);
    CHECK(bank.peek(reg::LAST_T_ADJ_NS) == 5'600'000u);
    bank.frame_started();
    bank.frame_done(12'800'000 * NS);
    CHECK(bank.peek(reg::FRAME_COUNT) == 2u);
    CHECK(rd(bank, reg::FRAME_COUNT).rdata == 2u);
    CHECK(rd(bank, reg::LAST_T_ADJ_NS).rdata == 12'800'000u);
    CHECK(bank.frame_count() == 2u);
}

TEST_CASE("irq: irq_pending is FRAME_DONE and IRQ_EN", "[fpga][irq]")
{
    RegisterBank bank = make_bank();  // IRQ_EN off at reset
    bank.frame_started();
    bank.frame_done(0);
    CHECK(bank.peek(reg::IRQ_STATUS) == bits::IRQ_FRAME_DONE);  // status set regardless
    CHECK_FALSE(bank.irq_pending());
    REQUIRE(wr(bank, reg::CTRL, bits::CTRL_RUN | bits::CTRL_IRQ_EN).status == tlm::TLM_OK_RESPONSE);
    CHECK(bank.irq_pending());  // enabling exposes the pending status
    REQUIRE(wr(bank, reg::CTRL, bits::CTRL_RUN).status == tlm::TLM_OK_RESPONSE);
    CHECK_FALSE(bank.irq_pending());
    REQUIRE(wr(bank, reg::CTRL, bits::CTRL_RUN | bits::CTRL_IRQ_EN).status == tlm::TLM_OK_RESPONSE);
    REQUIRE(wr(bank, reg::IRQ_STATUS, bits::IRQ_FRAME_DONE).status == tlm::TLM_OK_RESPONSE);
    CHECK_FALSE(bank.irq_pending());  // acknowledged
    bank.frame_started();
    CHECK_FALSE(bank.irq_pending());
    bank.frame_done(0);
    CHECK(bank.irq_pending());
}

// =============================================================================================
// Debug transport, peek, host link
// =============================================================================================

TEST_CASE("debug: transport_dbg reads any byte range of the map without side effects and refuses writes",
          "[fpga][debug]")
{
    RegisterBank bank = make_bank();
    dirty(bank);
    const Snapshot before = snap(bank);
    std::array<unsigned char, 64> buf{};
    tlm::tlm_generic_payload gp;
    gp.set_command(tlm::TLM_READ_COMMAND);
    gp.set_address(0x2);
    gp.set_data_ptr(buf.data());
    gp.set_data_length(64);
    CHECK(bank.transport_dbg(gp) == reg::MAP_SIZE - 2);
    CHECK(buf[0] == 0x45);  // ID bytes 2, 3 = 'E', 'S'
    CHECK(buf[1] == 0x53);
    CHECK(le32(&buf[reg::T_ADJ_NS - 2]) == 5'600'000u);
    gp.set_address(reg::MAP_SIZE);
    CHECK(bank.transport_dbg(gp) == 0);
    gp.set_address(reg::T_ADJ_NS);
    gp.set_command(tlm::TLM_WRITE_COMMAND);
    gp.set_data_length(4);
    CHECK(bank.transport_dbg(gp) == 0);
    CHECK(snap(bank) == before);
    CHECK(bank.refused_count() == 0);
}

TEST_CASE("debug: peek throws on an offset that is not a register", "[fpga][debug]")
{
    RegisterBank bank = make_bank();
    CHECK_THROWS_AS(bank.peek(reg::MAP_SIZE), std::out_of_range);
    CHECK_THROWS_AS(bank.peek(0x6), std::out_of_range);
}

TEST_CASE("link: HostLinkParams transfer time is latency plus size over bandwidth", "[fpga][link]")
{
    HostLinkParams link;
    CHECK(link.transfer_time(0) == sc_time(1, sc_core::SC_MS));
    // QVGA 8-bit frame: 76800 B at 35 MB/s = 2.194285714... ms, rounded up to the ps
    CHECK(link.transfer_time(320 * 240) == sc_time(1, sc_core::SC_MS) + sc_time(2'194'285'715, sc_core::SC_PS));
    link.latency_ps = 0;
    link.bandwidth_bytes_per_s = 1e9;
    CHECK(link.transfer_time(4) == sc_time(4, SC_NS));
}

// =============================================================================================
// Through a real TLM socket pair (each case elaborates and simulates once)
// =============================================================================================

TEST_CASE("bus: reads and writes through the sockets: OK, 10 ns per access annotated and consumed", "[fpga][bus]")
{
    RegisterBank bank = make_bank();
    const auto recs = run_on_bus(bank, {read_at(reg::ID), write_at(reg::T_ADJ_NS, 5'600'000), read_at(reg::T_ADJ_NS),
                                        write_at(reg::CTRL, 0x3), read_at(reg::CTRL)});
    REQUIRE(recs.size() == 5);
    for (std::size_t i = 0; i < recs.size(); ++i) {
        INFO("access " << i);
        CHECK(recs[i].result.status == tlm::TLM_OK_RESPONSE);
        CHECK(recs[i].annotated == sc_time(10, SC_NS));
        CHECK(recs[i].issued_at == sc_time(10.0 * static_cast<double>(i), SC_NS));
        CHECK_FALSE(recs[i].result.dmi_allowed);
    }
    CHECK(recs[0].result.rdata == ID_VALUE);
    CHECK(recs[2].result.rdata == 5'600'000u);
    CHECK(recs[4].result.rdata == 0x3u);
    CHECK(sc_core::sc_time_stamp() == sc_time(50, SC_NS));
    CHECK(bank.write_count() == 2);
    CHECK(bank.irq_pending() == false);
}

TEST_CASE("bus: unmapped address -> TLM_ADDRESS_ERROR_RESPONSE, state unchanged", "[fpga][bus]")
{
    RegisterBank bank = make_bank();
    const auto recs = run_on_bus(bank, {read_at(reg::MAP_SIZE), write_at(0x1000, 1)});
    REQUIRE(recs.size() == 2);
    for (const auto& r : recs) check_refused_on_bus(r, tlm::TLM_ADDRESS_ERROR_RESPONSE, false);
    CHECK(recs[0].result.rdata == 0xA5A5A5A5u);
    CHECK(sc_core::sc_time_stamp() == SC_ZERO_TIME);
}

TEST_CASE("bus: misaligned address -> TLM_ADDRESS_ERROR_RESPONSE, state unchanged", "[fpga][bus]")
{
    RegisterBank bank = make_bank();
    const auto recs = run_on_bus(bank, {write_at(reg::T_ADJ_NS + 2, 1), read_at(0x1)});
    REQUIRE(recs.size() == 2);
    for (const auto& r : recs) check_refused_on_bus(r, tlm::TLM_ADDRESS_ERROR_RESPONSE, false);
}

TEST_CASE("bus: write to a read-only register -> TLM_COMMAND_ERROR_RESPONSE, state unchanged", "[fpga][bus]")
{
    RegisterBank bank = make_bank();
    const auto recs = run_on_bus(bank, {write_at(reg::ID, 0), write_at(reg::STATUS, 0), write_at(reg::FRAME_COUNT, 7)});
    REQUIRE(recs.size() == 3);
    for (const auto& r : recs) check_refused_on_bus(r, tlm::TLM_COMMAND_ERROR_RESPONSE, true);
}

TEST_CASE("bus: unsupported command -> TLM_COMMAND_ERROR_RESPONSE, state unchanged", "[fpga][bus]")
{
    RegisterBank bank = make_bank();
    Access1 a = write_at(reg::T_ADJ_NS, 1);
    a.cmd = static_cast<tlm::tlm_command>(3);
    const auto recs = run_on_bus(bank, {a});
    REQUIRE(recs.size() == 1);
    check_refused_on_bus(recs[0], tlm::TLM_COMMAND_ERROR_RESPONSE, false);
}

TEST_CASE("bus: TLM_IGNORE_COMMAND -> TLM_OK_RESPONSE, no delay, state unchanged", "[fpga][bus]")
{
    RegisterBank bank = make_bank();
    Access1 a = write_at(reg::T_ADJ_NS, 1);
    a.cmd = tlm::TLM_IGNORE_COMMAND;
    const auto recs = run_on_bus(bank, {a});
    REQUIRE(recs.size() == 1);
    CHECK(recs[0].result.status == tlm::TLM_OK_RESPONSE);
    CHECK(recs[0].before == recs[0].after);
    CHECK(recs[0].annotated == SC_ZERO_TIME);
}

TEST_CASE("bus: data length other than 4 -> TLM_BURST_ERROR_RESPONSE, state unchanged", "[fpga][bus]")
{
    RegisterBank bank = make_bank();
    Access1 w8 = write_at(reg::T_ADJ_NS, 1);
    w8.length = 8;
    Access1 r2 = read_at(reg::T_ADJ_NS);
    r2.length = 2;
    const auto recs = run_on_bus(bank, {w8, r2});
    REQUIRE(recs.size() == 2);
    for (const auto& r : recs) check_refused_on_bus(r, tlm::TLM_BURST_ERROR_RESPONSE, false);
}

TEST_CASE("bus: streaming width below the length -> TLM_BURST_ERROR_RESPONSE, state unchanged", "[fpga][bus]")
{
    RegisterBank bank = make_bank();
    Access1 a = write_at(reg::T_ADJ_NS, 1);
    a.streaming_width = 2;
    const auto recs = run_on_bus(bank, {a});
    REQUIRE(recs.size() == 1);
    check_refused_on_bus(recs[0], tlm::TLM_BURST_ERROR_RESPONSE, false);
}

TEST_CASE("bus: partial byte enables -> TLM_BYTE_ENABLE_ERROR_RESPONSE, state unchanged", "[fpga][bus]")
{
    RegisterBank bank = make_bank();
    Access1 a = write_at(reg::T_ADJ_NS, 1);
    a.be = {0xFF, 0xFF, 0x00, 0x00};
    Access1 b = read_at(reg::CTRL);
    b.be = {0x00, 0xFF, 0xFF, 0xFF};
    const auto recs = run_on_bus(bank, {a, b});
    REQUIRE(recs.size() == 2);
    for (const auto& r : recs) check_refused_on_bus(r, tlm::TLM_BYTE_ENABLE_ERROR_RESPONSE, false);
}

TEST_CASE("bus: out-of-range write -> TLM_GENERIC_ERROR_RESPONSE, ERR_RANGE, ERR_INFO, warning, value kept",
          "[fpga][bus]")
{
    sehdr::testing::expect_sc_report("sehdr/fpga/range");
    RegisterBank bank = make_bank();
    ReportRecorder rec;
    const auto recs = run_on_bus(bank, {write_at(reg::PULSE_WIDTH_NS, 1'000'000'001u), read_at(reg::STATUS),
                                        read_at(reg::ERR_INFO), read_at(reg::PULSE_WIDTH_NS)});
    REQUIRE(recs.size() == 4);
    CHECK(recs[0].result.status == tlm::TLM_GENERIC_ERROR_RESPONSE);
    CHECK(recs[0].annotated == RegisterBank::access_latency());
    // only the error flags and ERR_INFO changed
    Snapshot expected = recs[0].before;
    expected.regs[reg::STATUS / 4] |= bits::STATUS_ERR_RANGE;
    expected.regs[reg::ERR_INFO / 4] = reg::PULSE_WIDTH_NS;
    CHECK(recs[0].after == expected);
    CHECK(recs[1].result.rdata == bits::STATUS_ERR_RANGE);
    CHECK(recs[2].result.rdata == reg::PULSE_WIDTH_NS);
    CHECK(recs[3].result.rdata == 1'000u);
    const auto w = rec.of_type("sehdr/fpga/range");
    REQUIRE(w.size() == 1);
    CHECK_THAT(w[0].msg, Catch::Contains("PULSE_WIDTH_NS") && Catch::Contains("1000000001"));
}

TEST_CASE("bus: DMI request through the socket is refused", "[fpga][bus]")
{
    RegisterBank bank = make_bank();
    BankTarget target("target", bank);
    DmiProbe probe("probe");
    probe.socket.bind(target.socket);
    sc_core::sc_start();
    CHECK_FALSE(probe.granted);
    CHECK(probe.dmi.get_granted_access() == tlm::tlm_dmi::DMI_ACCESS_NONE);
    CHECK(probe.dbg_bytes == 4);
    CHECK(probe.dbg_value == ID_VALUE);
}
