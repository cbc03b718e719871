#include "tuner/policy.hpp"

#include "config/param_registry.hpp"
#include "tuner/dynamic_step_policy.hpp"
#include "tuner/fixed_policy.hpp"
#include "tuner/from_previous_policy.hpp"
#include "tuner/golden_policy.hpp"
#include "tuner/paper_policy.hpp"

namespace sehdr::tuner {

std::unique_ptr<Policy> make_policy(const TunerConfig& cfg, std::int64_t pixel_count, double t_max_s,
                                    double initial_t_adj_s)
{
    validate_tuner(cfg);
    switch (cfg.policy) {
    case PolicyKind::fixed: return std::make_unique<FixedPolicy>(initial_t_adj_s);
    case PolicyKind::paper: return std::make_unique<PaperPolicy>(cfg, pixel_count, t_max_s);
    case PolicyKind::from_previous: return std::make_unique<FromPreviousPolicy>(cfg, pixel_count, t_max_s);
    case PolicyKind::dynamic_step: return std::make_unique<DynamicStepPolicy>(cfg, pixel_count, t_max_s);
    case PolicyKind::golden: return std::make_unique<GoldenPolicy>(cfg, pixel_count, t_max_s);
    }
    throw config::ConfigError("tuner.policy: unknown policy #" + std::to_string(int(cfg.policy)));
}

std::vector<Decision> replay(const TunerConfig& cfg, std::int64_t pixel_count, double t_max_s, double initial_t_adj_s,
                             const std::vector<Observation>& log)
{
    auto policy = make_policy(cfg, pixel_count, t_max_s, initial_t_adj_s);
    std::vector<Decision> out;
    out.reserve(log.size());
    for (const auto& o : log) out.push_back(policy->observe(o));
    return out;
}

}  // namespace sehdr::tuner
