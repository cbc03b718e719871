// FPGA register file: see fpga_register_bank.hpp and docs/models/fpga_registers.md.
#include "sc/fpga_register_bank.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace sehdr::fpga {

namespace {

// ps -> "123 ns" or "123.456 ns" (exact: readout times need not be whole ns).
std::string ns_text(std::uint64_t ps)
{
    if (ps % PS_PER_NS == 0) return fmt::format("{} ns", ps / PS_PER_NS);
    return fmt::format("{}.{:03d} ns", ps / PS_PER_NS, static_cast<int>(ps % PS_PER_NS));
}

std::uint32_t load_le32(const unsigned char* p)
{
    return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
           (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}

void store_le32(unsigned char* p, std::uint32_t v)
{
    p[0] = static_cast<unsigned char>(v);
    p[1] = static_cast<unsigned char>(v >> 8);
    p[2] = static_cast<unsigned char>(v >> 16);
    p[3] = static_cast<unsigned char>(v >> 24);
}

const char* command_text(tlm::tlm_command c)
{
    switch (c) {
    case tlm::TLM_READ_COMMAND: return "read";
    case tlm::TLM_WRITE_COMMAND: return "write";
    case tlm::TLM_IGNORE_COMMAND: return "ignore";
    }
    return "unknown command";
}

// "T_ADJ_NS" -> "T_ADJ_NS (t_adj_ps)": the register and the FrameSettings field it mirrors.
std::string settings_field_text(const RegisterInfo& r)
{
    std::string field = r.name;
    for (char& c : field) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (field.size() > 3 && field.compare(field.size() - 3, 3, "_ns") == 0) field.replace(field.size() - 3, 3, "_ps");
    return fmt::format("{} ({})", r.name, field);
}

}  // namespace

sc_core::sc_time HostLinkParams::transfer_time(std::uint64_t bytes) const
{
    // bytes * 1e12 first: exact for any realistic size, so whole-ps results are not rounded up.
    const double payload_ps = std::ceil(static_cast<double>(bytes) * 1e12 / bandwidth_bytes_per_s);
    return sc_core::sc_time(static_cast<double>(latency_ps) + payload_ps, sc_core::SC_PS);
}

sc_core::sc_time RegisterBank::access_latency()
{
    return sc_core::sc_time(static_cast<double>(ACCESS_LATENCY_PS), sc_core::SC_PS);
}

const RegisterInfo* RegisterBank::find(std::uint32_t offset)
{
    if (offset % 4 != 0 || offset >= reg::MAP_SIZE) return nullptr;
    return &REGISTERS[offset / 4];  // contiguous map: checked at compile time
}

std::string RegisterBank::range_text(const RegisterInfo& r)
{
    if (r.access == Access::RO) return "-";
    if (!r.is_bitfield) return fmt::format("{} .. {}", r.min, r.max);
    // Writable bits 0..n-1 (every bit field of this map is a low mask): "bits n-1:0; 31:n reserved".
    int n = 0;
    while (n < 32 && (r.max >> n) & 1u) ++n;
    if ((n < 32 ? r.max >> n : 0u) != 0) return fmt::format("mask 0x{:08X}", r.max);
    std::string used = n == 1 ? "bit 0" : fmt::format("bits {}:0", n - 1);
    if (n == 32) return used;
    return n == 31 ? fmt::format("{}; 31 reserved", used) : fmt::format("{}; 31:{} reserved", used, n);
}

std::string RegisterBank::map_markdown()
{
    std::string out = "| offset | name | access | reset | unit | range | description |\n"
                      "|---|---|---|---|---|---|---|\n";
    for (const auto& r : map()) {
        const bool decimal = std::string(r.unit) == "ns" || std::string(r.unit) == "frames";
        std::string reset = decimal ? fmt::format("{}", r.reset) : fmt::format("0x{:08X}", r.reset);
        if (r.reset_from_settings) reset += " (settings)";
        out += fmt::format("| 0x{:02X} | `{}` | {} | {} | {} | {} | {} |\n", r.offset, r.name, to_string(r.access),
                           reset, r.unit, range_text(r), r.description);
    }
    return out;
}

std::vector<std::string> RegisterBank::consistency_problems(const FrameSettings& s, std::uint64_t readout_time_ps)
{
    std::vector<std::string> p;
    if (s.t_max_ps == 0) p.emplace_back("T_MAX_NS = 0 ns (must be > 0)");
    if (s.pulse_width_ps == 0) p.emplace_back("PULSE_WIDTH_NS = 0 ns (must be > 0)");
    if (s.t_adj_ps > 0 && s.pulse_width_ps >= s.t_adj_ps)
        p.push_back(fmt::format("PULSE_WIDTH_NS = {} is not < T_ADJ_NS = {} (required when T_ADJ_NS > 0)",
                                ns_text(s.pulse_width_ps), ns_text(s.t_adj_ps)));
    if (s.t_max_ps + readout_time_ps > s.frame_period_ps)
        p.push_back(fmt::format("T_MAX_NS = {} + readout time {} exceeds FRAME_PERIOD_NS = {}", ns_text(s.t_max_ps),
                                ns_text(readout_time_ps), ns_text(s.frame_period_ps)));
    return p;
}

// ---------------------------------------------------------------------------------------------

RegisterBank::RegisterBank(const FrameSettings& reset_values, std::string name_for_reports)
    : name_(std::move(name_for_reports)), s_(BankState::at_reset(reset_values))
{
    for (const auto& r : REGISTERS) {
        if (r.settings_ps == nullptr) continue;
        const std::uint64_t ps = reset_values.*r.settings_ps;
        if (ps % PS_PER_NS != 0)
            throw std::invalid_argument(fmt::format("{}: reset value of {} = {} ps is not a whole number of ns", name_,
                                                    settings_field_text(r), ps));
        const std::uint64_t ns = ps / PS_PER_NS;
        if (ns < r.min || ns > r.max)
            throw std::invalid_argument(fmt::format("{}: reset value of {} = {} ns is outside {} .. {} ns", name_,
                                                    settings_field_text(r), ns, r.min, r.max));
    }
    const auto problems = consistency_problems(reset_values, 0);
    if (!problems.empty()) {
        std::string msg = fmt::format("{}: inconsistent reset frame settings:", name_);
        for (const auto& q : problems) msg += " " + q + ";";
        msg.pop_back();
        throw std::invalid_argument(msg);
    }
}

std::uint32_t RegisterBank::peek(std::uint32_t offset) const
{
    const RegisterInfo* r = find(offset);
    if (!r) throw std::out_of_range(fmt::format("{}: no register at offset 0x{:X}", name_, offset));
    return r->read(s_);
}

void RegisterBank::refuse(tlm::tlm_generic_payload& gp, tlm::tlm_response_status st, const char* why)
{
    gp.set_response_status(st);
    ++refused_count_;
    // Protocol errors are reported to the initiator through the response status; this trace is
    // only shown at verbosity SC_HIGH or above (a designer chasing a bus problem).
    SC_REPORT_INFO_VERB("sehdr/fpga/bus",
                        fmt::format("{}: {} at 0x{:X} (length {}) refused with {}: {}", name_,
                                    command_text(gp.get_command()), gp.get_address(), gp.get_data_length(),
                                    gp.get_response_string(), why)
                            .c_str(),
                        sc_core::SC_HIGH);
}

sc_core::sc_time RegisterBank::transport(tlm::tlm_generic_payload& gp)
{
    using namespace tlm;
    gp.set_dmi_allowed(false);
    const tlm_command cmd = gp.get_command();

    // 1. command
    if (cmd != TLM_READ_COMMAND && cmd != TLM_WRITE_COMMAND && cmd != TLM_IGNORE_COMMAND) {
        refuse(gp, TLM_COMMAND_ERROR_RESPONSE, "unsupported command");
        return sc_core::SC_ZERO_TIME;
    }
    // 2. address: must be the offset of a register
    const sc_dt::uint64 addr = gp.get_address();
    const RegisterInfo* info = addr < reg::MAP_SIZE ? find(static_cast<std::uint32_t>(addr)) : nullptr;
    if (!info) {
        refuse(gp, TLM_ADDRESS_ERROR_RESPONSE,
               addr < reg::MAP_SIZE ? "address not 4-byte aligned" : "address outside the register map");
        return sc_core::SC_ZERO_TIME;
    }
    // 3. burst: exactly one 32-bit beat, no streaming
    const unsigned int len = gp.get_data_length();
    if (len != 4) {
        refuse(gp, TLM_BURST_ERROR_RESPONSE, "data length is not 4");
        return sc_core::SC_ZERO_TIME;
    }
    if (gp.get_streaming_width() < len) {
        refuse(gp, TLM_BURST_ERROR_RESPONSE, "streaming width below the data length");
        return sc_core::SC_ZERO_TIME;
    }
    // 4. byte enables: absent, or all four bytes enabled
    if (const unsigned char* be = gp.get_byte_enable_ptr()) {
        const unsigned int be_len = gp.get_byte_enable_length();
        bool all = be_len > 0;
        for (unsigned int i = 0; all && i < len; ++i) all = be[i % be_len] == TLM_BYTE_ENABLED;
        if (!all) {
            refuse(gp, TLM_BYTE_ENABLE_ERROR_RESPONSE, "byte enables present and not all 0xFF");
            return sc_core::SC_ZERO_TIME;
        }
    }
    // 5. ignore: a decoded null command
    if (cmd == TLM_IGNORE_COMMAND) {
        gp.set_response_status(TLM_OK_RESPONSE);
        return sc_core::SC_ZERO_TIME;
    }
    unsigned char* data = gp.get_data_ptr();
    if (!data) {
        refuse(gp, TLM_GENERIC_ERROR_RESPONSE, "null data pointer");
        return sc_core::SC_ZERO_TIME;
    }
    const std::uint32_t off = info->offset;

    // 6. read: no read side effects anywhere in the map
    if (cmd == TLM_READ_COMMAND) {
        store_le32(data, info->read(s_));
        gp.set_response_status(TLM_OK_RESPONSE);
        return access_latency();
    }

    // 7. write to a read-only register
    if (info->access == Access::RO) {
        refuse(gp, TLM_COMMAND_ERROR_RESPONSE, "write to a read-only register");
        return access_latency();
    }

    // 8. value range
    const std::uint32_t v = load_le32(data);
    const bool in_range = info->is_bitfield ? (v & ~info->max) == 0 : (v >= info->min && v <= info->max);
    if (!in_range) {
        s_.err_range = true;
        s_.err_info = off;
        refuse(gp, TLM_GENERIC_ERROR_RESPONSE, "value out of range");
        const std::string msg =
            info->is_bitfield
                ? fmt::format("{}: write of 0x{:08X} to {} (0x{:02X}) refused: sets reserved bits 0x{:08X} "
                              "(writable 0x{:08X}); {} keeps 0x{:08X}",
                              name_, v, info->name, off, v & ~info->max, info->max, info->name, info->read(s_))
                : fmt::format("{}: write of {} {} to {} (0x{:02X}) refused: outside {} .. {} {}; {} keeps {}", name_, v,
                              info->unit, info->name, off, info->min, info->max, info->unit, info->name,
                              info->read(s_));
        SC_REPORT_WARNING("sehdr/fpga/range", msg.c_str());
        return access_latency();
    }

    // 9. apply
    info->write(s_, v);
    ++write_count_;
    gp.set_response_status(TLM_OK_RESPONSE);
    return access_latency();
}

unsigned int RegisterBank::transport_dbg(tlm::tlm_generic_payload& gp) const
{
    if (gp.get_command() != tlm::TLM_READ_COMMAND) return 0;
    unsigned char* data = gp.get_data_ptr();
    const sc_dt::uint64 addr = gp.get_address();
    if (!data || addr >= reg::MAP_SIZE) return 0;
    const auto n = static_cast<unsigned int>(std::min<sc_dt::uint64>(gp.get_data_length(), reg::MAP_SIZE - addr));
    for (unsigned int i = 0; i < n; ++i) {
        const auto a = static_cast<std::uint32_t>(addr + i);
        unsigned char word[4];
        store_le32(word, REGISTERS[a / 4].read(s_));
        data[i] = word[a & 3u];
    }
    return n;
}

bool RegisterBank::get_direct_mem_ptr(tlm::tlm_generic_payload& gp, tlm::tlm_dmi& dmi) const
{
    dmi.init();  // DMI_ACCESS_NONE over 0 .. 2^64-1: no DMI anywhere in this target
    gp.set_dmi_allowed(false);
    return false;
}

// ---------------------------------------------------------------------------------------------
// Sequencer side
// ---------------------------------------------------------------------------------------------

FrameSettings RegisterBank::latch_shadow(std::uint64_t readout_time_ps)
{
    const auto problems = consistency_problems(s_.live, readout_time_ps);
    if (problems.empty()) {
        s_.shadow = s_.live;
        ++latch_count_;
        return s_.shadow;
    }
    s_.err_consistency = true;
    std::string msg =
        fmt::format("{}: frame-start latch refused inconsistent settings, the frame uses the previous shadow "
                    "(T_ADJ_NS = {}, T_MAX_NS = {}, PULSE_WIDTH_NS = {}, FRAME_PERIOD_NS = {}):",
                    name_, ns_text(s_.shadow.t_adj_ps), ns_text(s_.shadow.t_max_ps), ns_text(s_.shadow.pulse_width_ps),
                    ns_text(s_.shadow.frame_period_ps));
    for (const auto& q : problems) msg += " " + q + ";";
    msg.pop_back();
    SC_REPORT_WARNING("sehdr/fpga/consistency", msg.c_str());
    return s_.shadow;
}

void RegisterBank::frame_started() { s_.busy = true; }

void RegisterBank::frame_done(std::uint64_t t_adj_used_ps)
{
    s_.busy = false;
    ++s_.frame_count;
    s_.last_t_adj_ns = static_cast<std::uint32_t>(
        std::min<std::uint64_t>(t_adj_used_ps / PS_PER_NS, std::numeric_limits<std::uint32_t>::max()));
    s_.irq_status |= bits::IRQ_FRAME_DONE;
}

bool RegisterBank::irq_pending() const { return s_.irq_en && (s_.irq_status & bits::IRQ_FRAME_DONE) != 0; }

bool RegisterBank::running() const { return s_.run; }

}  // namespace sehdr::fpga
