// The stimulus variants (scene.units, scene.fit, sequence.after_end,
// sequence.illumination.interpolation, the builtin:NAME scenes) as enums with one name table each,
// read by the parameter registry, validation and the code that acts on them
// (config/name_table.hpp).
#pragma once

#include "config/name_table.hpp"

#include <cstdint>

namespace sehdr::stimuli {

using config::from_name;
using config::in_table;
using config::name;
using config::name_list_text;
using config::NameTable;

enum class SceneUnits : std::uint8_t { photocurrent, relative, illuminance, luminance };
enum class SceneFit : std::uint8_t { exact, resize, crop, contain, cover };
enum class AfterEnd : std::uint8_t { loop, hold };
enum class Interpolation : std::uint8_t { linear, log, step };
// scene.file = builtin:NAME (stimuli/builtin_scenes.hpp)
enum class BuiltinScene : std::uint8_t { room, step_wedge, lognormal, bimodal, gradient };

inline const NameTable<SceneUnits>& names(SceneUnits /*tag*/)
{
    static const NameTable<SceneUnits> t{{SceneUnits::photocurrent, "photocurrent"},
                                         {SceneUnits::relative, "relative"},
                                         {SceneUnits::illuminance, "illuminance"},
                                         {SceneUnits::luminance, "luminance"}};
    return t;
}
inline const NameTable<SceneFit>& names(SceneFit /*tag*/)
{
    static const NameTable<SceneFit> t{{SceneFit::exact, "exact"},
                                       {SceneFit::resize, "resize"},
                                       {SceneFit::crop, "crop"},
                                       {SceneFit::contain, "contain"},
                                       {SceneFit::cover, "cover"}};
    return t;
}
inline const NameTable<AfterEnd>& names(AfterEnd /*tag*/)
{
    static const NameTable<AfterEnd> t{{AfterEnd::loop, "loop"}, {AfterEnd::hold, "hold"}};
    return t;
}
inline const NameTable<Interpolation>& names(Interpolation /*tag*/)
{
    static const NameTable<Interpolation> t{
        {Interpolation::linear, "linear"}, {Interpolation::log, "log"}, {Interpolation::step, "step"}};
    return t;
}
inline const NameTable<BuiltinScene>& names(BuiltinScene /*tag*/)
{
    static const NameTable<BuiltinScene> t{{BuiltinScene::room, "room"},
                                           {BuiltinScene::step_wedge, "step_wedge"},
                                           {BuiltinScene::lognormal, "lognormal"},
                                           {BuiltinScene::bimodal, "bimodal"},
                                           {BuiltinScene::gradient, "gradient"}};
    return t;
}

}  // namespace sehdr::stimuli
