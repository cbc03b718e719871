// The tuner's variants (tuner.policy, tuner.criterion and the flowchart's
// ambiguous points) as enums with one name table each, shared by the
// parameter registry (add_enum), validate_tuner and the factories
// (make_policy, make_criterion): a name is spelled in one place.
#pragma once

#include "config/name_table.hpp"

#include <cstdint>

namespace sehdr::tuner {

using config::NameTable;

enum class PolicyKind : std::uint8_t { fixed, paper, from_previous, dynamic_step, golden };
enum class CriterionKind : std::uint8_t { corr, emd, ks, flat, equalize_hist };
enum class LockedTracking : std::uint8_t { hold, track };
enum class Compare : std::uint8_t { strict, non_strict };
enum class RestartRule : std::uint8_t { both, either };
enum class StaleFrames : std::uint8_t { ignore, evaluate };

inline const NameTable<PolicyKind>& names(PolicyKind /*tag*/)
{
    static const NameTable<PolicyKind> t{{PolicyKind::fixed, "fixed"},
                                         {PolicyKind::paper, "paper"},
                                         {PolicyKind::from_previous, "from_previous"},
                                         {PolicyKind::dynamic_step, "dynamic_step"},
                                         {PolicyKind::golden, "golden"}};
    return t;
}
inline const NameTable<CriterionKind>& names(CriterionKind /*tag*/)
{
    static const NameTable<CriterionKind> t{{CriterionKind::corr, "corr"},
                                            {CriterionKind::emd, "emd"},
                                            {CriterionKind::ks, "ks"},
                                            {CriterionKind::flat, "flat"},
                                            {CriterionKind::equalize_hist, "equalize_hist"}};
    return t;
}
inline const NameTable<LockedTracking>& names(LockedTracking /*tag*/)
{
    static const NameTable<LockedTracking> t{{LockedTracking::hold, "hold"}, {LockedTracking::track, "track"}};
    return t;
}
inline const NameTable<Compare>& names(Compare /*tag*/)
{
    static const NameTable<Compare> t{{Compare::strict, "strict"}, {Compare::non_strict, "non_strict"}};
    return t;
}
inline const NameTable<RestartRule>& names(RestartRule /*tag*/)
{
    static const NameTable<RestartRule> t{{RestartRule::both, "both"}, {RestartRule::either, "either"}};
    return t;
}
inline const NameTable<StaleFrames>& names(StaleFrames /*tag*/)
{
    static const NameTable<StaleFrames> t{{StaleFrames::ignore, "ignore"}, {StaleFrames::evaluate, "evaluate"}};
    return t;
}

using config::from_name;
using config::in_table;
using config::name;
using config::name_list;
using config::name_list_text;

}  // namespace sehdr::tuner
