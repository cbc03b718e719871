// The variants of `sehdr compare` as enums with one name table each
// (config/name_table.hpp): the display tone-map operator of the references and
// the merges, and the kind of a technique (compare.csv / compare.json `kind`).
#pragma once

#include "config/name_table.hpp"

#include <cstdint>

namespace sehdr::app {

// OpenCV photo-module tone maps (display gamma 2.2).
enum class ToneMap : std::uint8_t { reinhard, drago, mantiuk };
// sensor: a run of this model; baseline: another capture scheme on the same
// light; reference: computed from the true scene (an upper bound).
enum class TechniqueKind : std::uint8_t { sensor, baseline, reference };

inline const config::NameTable<ToneMap>& names(ToneMap /*tag*/)
{
    static const config::NameTable<ToneMap> t{
        {ToneMap::reinhard, "reinhard"}, {ToneMap::drago, "drago"}, {ToneMap::mantiuk, "mantiuk"}};
    return t;
}
inline const config::NameTable<TechniqueKind>& names(TechniqueKind /*tag*/)
{
    static const config::NameTable<TechniqueKind> t{{TechniqueKind::sensor, "sensor"},
                                                    {TechniqueKind::baseline, "baseline"},
                                                    {TechniqueKind::reference, "reference"}};
    return t;
}

}  // namespace sehdr::app
