// The FPGA sequencer's register map: the one definition of every register.
//
// Each row of REGISTERS gives a register's offset, name, access, unit, accepted range, its
// documentation and its behaviour (what a read returns, what a write does, in terms of the
// bank's state). Everything else comes from this table: the TLM decoder and range checks in
// RegisterBank::transport, the reset values (the state BankState::at_reset builds, read back
// through each row), the reset-value checks of the constructor, the named offsets in `reg`,
// MAP_SIZE, and the register table in docs/models/fpga_registers.md (RegisterBank::
// map_markdown(); a test fails when the committed page differs, `sehdr-regmap-doc --write`
// regenerates it). Adding a register is adding one row here (and a named offset in `reg` if
// code outside the bank addresses it).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string_view>

namespace sehdr::fpga {

// What shapes one frame; latched into shadow copies at frame start. Times in ps (the SystemC
// resolution); the registers hold them in ns, so every time must be a whole number of ns.
struct FrameSettings {
    std::uint64_t t_adj_ps = 0;
    std::uint64_t t_max_ps = 0;
    std::uint64_t pulse_width_ps = 0;
    std::uint64_t frame_period_ps = 0;
    bool linear_test_mode = false;  // buffers forced to enable integration (EMVA characterization)

    constexpr bool operator==(const FrameSettings& o) const
    {
        return t_adj_ps == o.t_adj_ps && t_max_ps == o.t_max_ps && pulse_width_ps == o.pulse_width_ps &&
               frame_period_ps == o.frame_period_ps && linear_test_mode == o.linear_test_mode;
    }
    constexpr bool operator!=(const FrameSettings& o) const { return !(*this == o); }
};

// The paper's prototype: T_adj = 0 (tuner start), T_max = 100 ms, 1 us pulses, 110 ms frame
// period (T_max + a 10 ms gap for readout and the host round trip), linear test mode off.
// These are the "reset" column of the documented map.
constexpr FrameSettings prototype_frame_settings()
{
    FrameSettings s;
    s.t_adj_ps = 0;
    s.t_max_ps = 100'000'000'000ull;         // 100 ms
    s.pulse_width_ps = 1'000'000ull;         // 1 us
    s.frame_period_ps = 110'000'000'000ull;  // 110 ms
    s.linear_test_mode = false;
    return s;
}

// Bit fields.
namespace bits {
constexpr std::uint32_t CTRL_RUN = 1u << 0;
constexpr std::uint32_t CTRL_IRQ_EN = 1u << 1;
constexpr std::uint32_t CTRL_LINEAR_TEST_MODE = 1u << 2;
constexpr std::uint32_t CTRL_CLEAR_ERR = 1u << 3;  // write-only, self-clearing, reads 0
constexpr std::uint32_t CTRL_WRITABLE = CTRL_RUN | CTRL_IRQ_EN | CTRL_LINEAR_TEST_MODE | CTRL_CLEAR_ERR;
constexpr std::uint32_t STATUS_BUSY = 1u << 0;
constexpr std::uint32_t STATUS_ERR_RANGE = 1u << 1;
constexpr std::uint32_t STATUS_ERR_CONSISTENCY = 1u << 2;
constexpr std::uint32_t IRQ_FRAME_DONE = 1u << 0;
constexpr std::uint32_t IRQ_WRITABLE = IRQ_FRAME_DONE;
}  // namespace bits

constexpr std::uint32_t ID_VALUE = 0x53454844;       // 'SEHD'
constexpr std::uint32_t VERSION_VALUE = 0x00010000;  // 1.0.0 (major.minor16)
constexpr std::uint32_t ERR_INFO_NONE = 0xFFFFFFFF;  // ERR_INFO when no write was refused

constexpr std::uint64_t PS_PER_NS = 1000;
constexpr std::uint32_t ns_of(std::uint64_t ps) { return static_cast<std::uint32_t>(ps / PS_PER_NS); }

// Everything a register reads or writes. The bank owns one; the rows below act on it.
struct BankState {
    FrameSettings live;    // what the host last wrote
    FrameSettings shadow;  // latched at frame start; shapes the frame in progress
    bool run = true;
    bool irq_en = false;
    bool busy = false;
    bool err_range = false;
    bool err_consistency = false;
    std::uint32_t err_info = ERR_INFO_NONE;
    std::uint32_t irq_status = 0;
    std::uint32_t last_t_adj_ns = 0;
    std::uint64_t frame_count = 0;  // without the 32-bit wrap of FRAME_COUNT

    // The state after reset with the given frame settings (the first shadow is the reset
    // settings). The "reset" column of the map is every register read from this state.
    static constexpr BankState at_reset(const FrameSettings& s)
    {
        BankState b;
        b.live = s;
        b.shadow = s;
        return b;
    }
};

enum class Access {
    RO,    // read-only: a write gets TLM_COMMAND_ERROR_RESPONSE
    RW,    // read/write; range-checked value or bit field
    RW1C,  // read; writing 1 clears the bit
};
constexpr const char* to_string(Access a)
{
    switch (a) {
    case Access::RO: return "RO";
    case Access::RW: return "RW";
    case Access::RW1C: return "RW1C";
    }
    return "?";
}

// One register. Rows are built with the chained setters below, so each row reads as a sentence.
struct RegisterInfo {
    std::uint32_t offset = 0;
    const char* name = "";
    Access access = Access::RO;
    const char* unit = "-";  // "ns", "frames", "bits", "byte offset", "-"
    // RW value registers: accepted range [min, max]. Bit-field registers (CTRL, IRQ_STATUS):
    // min = 0, max = the mask of writable bits (a write with any other bit set is refused).
    std::uint32_t min = 0;
    std::uint32_t max = 0;
    bool is_bitfield = false;
    // The reset value depends on the constructor's FrameSettings (documented as "(settings)").
    bool reset_from_settings = false;
    // Time register mirroring a FrameSettings field (ns on the bus, ps in the settings): the
    // constructor checks its reset value is a whole number of ns inside [min, max].
    std::uint64_t FrameSettings::*settings_ps = nullptr;
    const char* description = "";
    std::uint32_t (*read)(const BankState&) = nullptr;
    void (*write)(BankState&, std::uint32_t) = nullptr;  // applied after the range check; nullptr for RO
    // Reset value with prototype_frame_settings() (the documented column).
    std::uint32_t reset = 0;

    constexpr RegisterInfo with_access(Access a) const
    {
        auto r = *this;
        r.access = a;
        return r;
    }
    constexpr RegisterInfo with_unit(const char* u) const
    {
        auto r = *this;
        r.unit = u;
        return r;
    }
    constexpr RegisterInfo value_range(std::uint32_t lo, std::uint32_t hi) const
    {
        auto r = *this;
        r.min = lo;
        r.max = hi;
        return r;
    }
    constexpr RegisterInfo bitfield(std::uint32_t writable_mask) const
    {
        auto r = *this;
        r.is_bitfield = true;
        r.min = 0;
        r.max = writable_mask;
        return r;
    }
    constexpr RegisterInfo from_settings() const
    {
        auto r = *this;
        r.reset_from_settings = true;
        return r;
    }
    constexpr RegisterInfo reads(std::uint32_t (*f)(const BankState&)) const
    {
        auto r = *this;
        r.read = f;
        r.reset = f(BankState::at_reset(prototype_frame_settings()));
        return r;
    }
    constexpr RegisterInfo writes(void (*f)(BankState&, std::uint32_t)) const
    {
        auto r = *this;
        r.write = f;
        return r;
    }
    constexpr RegisterInfo mirrors(std::uint64_t FrameSettings::*field) const
    {
        auto r = *this;
        r.settings_ps = field;
        return r;
    }
    constexpr RegisterInfo doc(const char* text) const
    {
        auto r = *this;
        r.description = text;
        return r;
    }
};

namespace detail {
constexpr std::uint32_t NS_4S = 4'000'000'000u;
}  // namespace detail

// ---------------------------------------------------------------------------------------------
// The map. Order = offset order (contiguous from 0, checked below).
// ---------------------------------------------------------------------------------------------
inline constexpr std::array REGISTERS{
    RegisterInfo{0x00, "ID"}
        .reads([](const BankState&) { return ID_VALUE; })
        .doc("Identification: ASCII 'SEHD' as a 32-bit value ('S' = 0x53 in bits 31:24; the bytes at "
             "offsets 0..3 are 0x44 0x48 0x45 0x53)."),
    RegisterInfo{0x04, "VERSION"}
        .reads([](const BankState&) { return VERSION_VALUE; })
        .doc("Register-map version: bits 31:16 major, 15:0 minor (1.0)."),
    RegisterInfo{0x08, "CTRL"}
        .with_access(Access::RW)
        .with_unit("bits")
        .bitfield(bits::CTRL_WRITABLE)
        .from_settings()
        .reads([](const BankState& s) {
            return (s.run ? bits::CTRL_RUN : 0u) | (s.irq_en ? bits::CTRL_IRQ_EN : 0u) |
                   (s.live.linear_test_mode ? bits::CTRL_LINEAR_TEST_MODE : 0u);
        })
        .writes([](BankState& s, std::uint32_t v) {
            s.run = (v & bits::CTRL_RUN) != 0;
            s.irq_en = (v & bits::CTRL_IRQ_EN) != 0;
            s.live.linear_test_mode = (v & bits::CTRL_LINEAR_TEST_MODE) != 0;
            if (v & bits::CTRL_CLEAR_ERR) {
                s.err_range = false;
                s.err_consistency = false;
                s.err_info = ERR_INFO_NONE;
            }
        })
        .doc("bit0 RUN (sequencer runs frames); bit1 IRQ_EN (frame-done interrupt line enabled); "
             "bit2 LINEAR_TEST_MODE (buffers forced to integrate, EMVA 1288; latched at frame "
             "start; reset from the settings); bit3 CLEAR_ERR (write 1: clears STATUS.ERR_RANGE, "
             "STATUS.ERR_CONSISTENCY and ERR_INFO; self-clearing, reads 0). Writing 1 to a "
             "reserved bit is a range refusal."),
    RegisterInfo{0x0C, "STATUS"}
        .with_unit("bits")
        .bitfield(0)
        .reads([](const BankState& s) {
            return (s.busy ? bits::STATUS_BUSY : 0u) | (s.err_range ? bits::STATUS_ERR_RANGE : 0u) |
                   (s.err_consistency ? bits::STATUS_ERR_CONSISTENCY : 0u);
        })
        .doc("bit0 BUSY (a frame is being exposed or read out); bit1 ERR_RANGE (sticky: a write was "
             "refused as out of range); bit2 ERR_CONSISTENCY (sticky: a frame-start latch refused "
             "inconsistent settings). Cleared by CTRL.CLEAR_ERR."),
    RegisterInfo{0x10, "T_ADJ_NS"}
        .with_access(Access::RW)
        .with_unit("ns")
        .value_range(0, detail::NS_4S)
        .from_settings()
        .mirrors(&FrameSettings::t_adj_ps)
        .reads([](const BankState& s) { return ns_of(s.live.t_adj_ps); })
        .writes([](BankState& s, std::uint32_t v) { s.live.t_adj_ps = std::uint64_t{v} * PS_PER_NS; })
        .doc("Adaptation period T_adj: GL_EN pulses at k·T_adj, k = 1, 2, ... while < T_max. 0 = GL_EN high all "
             "frame (global adaptation); >= T_MAX_NS = no pulse (local adaptation). Shadowed."),
    RegisterInfo{0x14, "T_MAX_NS"}
        .with_access(Access::RW)
        .with_unit("ns")
        .value_range(1'000, detail::NS_4S)
        .from_settings()
        .mirrors(&FrameSettings::t_max_ps)
        .reads([](const BankState& s) { return ns_of(s.live.t_max_ps); })
        .writes([](BankState& s, std::uint32_t v) { s.live.t_max_ps = std::uint64_t{v} * PS_PER_NS; })
        .doc("Integration end T_max, from RST. Shadowed."),
    RegisterInfo{0x18, "PULSE_WIDTH_NS"}
        .with_access(Access::RW)
        .with_unit("ns")
        .value_range(1, 1'000'000'000u)
        .from_settings()
        .mirrors(&FrameSettings::pulse_width_ps)
        .reads([](const BankState& s) { return ns_of(s.live.pulse_width_ps); })
        .writes([](BankState& s, std::uint32_t v) { s.live.pulse_width_ps = std::uint64_t{v} * PS_PER_NS; })
        .doc("GL_EN pulse width t_pw (must be < T_ADJ_NS when T_ADJ_NS > 0). Shadowed."),
    RegisterInfo{0x1C, "FRAME_PERIOD_NS"}
        .with_access(Access::RW)
        .with_unit("ns")
        .value_range(1'000, detail::NS_4S)
        .from_settings()
        .mirrors(&FrameSettings::frame_period_ps)
        .reads([](const BankState& s) { return ns_of(s.live.frame_period_ps); })
        .writes([](BankState& s, std::uint32_t v) { s.live.frame_period_ps = std::uint64_t{v} * PS_PER_NS; })
        .doc("Frame start to next frame start (must be >= T_MAX_NS + readout time). Shadowed."),
    RegisterInfo{0x20, "FRAME_COUNT"}
        .with_unit("frames")
        .reads([](const BankState& s) { return static_cast<std::uint32_t>(s.frame_count); })
        .doc("Completed frames since reset (incremented at frame done; wraps at 2^32)."),
    RegisterInfo{0x24, "LAST_T_ADJ_NS"}
        .with_unit("ns")
        .reads([](const BankState& s) { return s.last_t_adj_ns; })
        .doc("T_adj the last completed frame was captured with (0 before the first frame)."),
    RegisterInfo{0x28, "IRQ_STATUS"}
        .with_access(Access::RW1C)
        .with_unit("bits")
        .bitfield(bits::IRQ_WRITABLE)
        .reads([](const BankState& s) { return s.irq_status; })
        .writes([](BankState& s, std::uint32_t v) { s.irq_status &= ~v; })
        .doc("bit0 FRAME_DONE: set at frame done, cleared by writing 1. The interrupt line is "
             "FRAME_DONE & CTRL.IRQ_EN. Writing 1 to a reserved bit is a range refusal."),
    RegisterInfo{0x2C, "SHADOW_T_ADJ_NS"}
        .with_unit("ns")
        .from_settings()
        .reads([](const BankState& s) { return ns_of(s.shadow.t_adj_ps); })
        .doc("T_adj latched for the frame in progress (the last accepted latch; the reset value "
             "before the first)."),
    RegisterInfo{0x30, "ERR_INFO"}
        .with_unit("byte offset")
        .reads([](const BankState& s) { return s.err_info; })
        .doc("Offset of the last write refused as out of range; 0xFFFFFFFF = none. Cleared by "
             "CTRL.CLEAR_ERR."),
};

constexpr std::size_t REGISTER_COUNT = REGISTERS.size();

namespace detail {
// Offset of the register called `name`; not a constant expression (compile error) when no row
// has that name.
constexpr std::uint32_t offset_of(std::string_view name)
{
    for (const auto& r : REGISTERS)
        if (name == r.name) return r.offset;
    throw std::logic_error("no such register");
}
// The decoder indexes rows by offset / 4, so the map must be contiguous from 0, and every row
// complete: a reader, and a writer exactly when the register is writable.
constexpr bool map_is_well_formed()
{
    for (std::size_t i = 0; i < REGISTER_COUNT; ++i) {
        const auto& r = REGISTERS[i];
        if (r.offset != 4 * i || r.read == nullptr) return false;
        if ((r.access == Access::RO) != (r.write == nullptr)) return false;
        if (r.settings_ps != nullptr && (r.is_bitfield || !r.reset_from_settings)) return false;
    }
    return true;
}
static_assert(map_is_well_formed(), "REGISTERS: offsets must be 4*index, each row needs a reader and a "
                                    "writer exactly when writable");
}  // namespace detail

// Named offsets (bytes from the bank base; 32-bit registers, little-endian), looked up in the map.
namespace reg {
constexpr std::uint32_t ID = detail::offset_of("ID");
constexpr std::uint32_t VERSION = detail::offset_of("VERSION");
constexpr std::uint32_t CTRL = detail::offset_of("CTRL");
constexpr std::uint32_t STATUS = detail::offset_of("STATUS");
constexpr std::uint32_t T_ADJ_NS = detail::offset_of("T_ADJ_NS");
constexpr std::uint32_t T_MAX_NS = detail::offset_of("T_MAX_NS");
constexpr std::uint32_t PULSE_WIDTH_NS = detail::offset_of("PULSE_WIDTH_NS");
constexpr std::uint32_t FRAME_PERIOD_NS = detail::offset_of("FRAME_PERIOD_NS");
constexpr std::uint32_t FRAME_COUNT = detail::offset_of("FRAME_COUNT");
constexpr std::uint32_t LAST_T_ADJ_NS = detail::offset_of("LAST_T_ADJ_NS");
constexpr std::uint32_t IRQ_STATUS = detail::offset_of("IRQ_STATUS");
constexpr std::uint32_t SHADOW_T_ADJ_NS = detail::offset_of("SHADOW_T_ADJ_NS");
constexpr std::uint32_t ERR_INFO = detail::offset_of("ERR_INFO");
constexpr std::uint32_t MAP_SIZE = static_cast<std::uint32_t>(4 * REGISTER_COUNT);  // first unmapped offset
}  // namespace reg

}  // namespace sehdr::fpga
