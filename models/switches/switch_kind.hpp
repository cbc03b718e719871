// The switch-model variants and their one name table, shared by the
// parameter registry (switches.model) and the factory (make_switch_model).
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace sehdr::switches {

enum class Kind : std::uint8_t {
    ideal,  // closing makes every Va one node at the capacitance-weighted mean at once
    rc,     // finite R_on: exact RC diffusion on the node grid (DCT; CG under mismatch)
};

inline const std::vector<std::pair<Kind, std::string>>& kind_names()
{
    static const std::vector<std::pair<Kind, std::string>> t{{Kind::ideal, "ideal"}, {Kind::rc, "rc"}};
    return t;
}

inline std::string name(Kind k)
{
    for (const auto& [e, n] : kind_names())
        if (e == k) return n;
    return "?";
}

}  // namespace sehdr::switches
