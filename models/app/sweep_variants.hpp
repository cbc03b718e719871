// The sweep's variants (the engine that runs the points, the random sampling
// method of a spec) as enums with one name table each (config/name_table.hpp):
// the command line, the spec reader and sweep.json spell a name in one place.
#pragma once

#include "config/name_table.hpp"

#include <cstdint>

namespace sehdr::app {

enum class SweepEngine : std::uint8_t { local, parallel, slurm };
enum class RandomMethod : std::uint8_t { uniform, lhs };  // lhs: Latin hypercube

inline const config::NameTable<SweepEngine>& names(SweepEngine /*tag*/)
{
    static const config::NameTable<SweepEngine> t{
        {SweepEngine::local, "local"}, {SweepEngine::parallel, "parallel"}, {SweepEngine::slurm, "slurm"}};
    return t;
}
inline const config::NameTable<RandomMethod>& names(RandomMethod /*tag*/)
{
    static const config::NameTable<RandomMethod> t{{RandomMethod::uniform, "uniform"}, {RandomMethod::lhs, "lhs"}};
    return t;
}

}  // namespace sehdr::app
