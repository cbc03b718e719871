// The switch-model variants and their one name table (config/name_table.hpp),
// shared by the parameter registry (switches.model) and the factory
// (make_switch_model).
#pragma once

#include "config/name_table.hpp"

#include <cstdint>

namespace sehdr::switches {

enum class Kind : std::uint8_t {
    ideal,  // closing makes every Va one node at the capacitance-weighted mean at once
    rc,     // finite R_on: exact RC diffusion on the node grid (DCT; CG under mismatch)
};

inline const config::NameTable<Kind>& names(Kind /*tag*/)
{
    static const config::NameTable<Kind> t{{Kind::ideal, "ideal"}, {Kind::rc, "rc"}};
    return t;
}

using config::from_name;
using config::name;

}  // namespace sehdr::switches
