#include "tuner/criterion.hpp"

#include "config/param_registry.hpp"
#include "tuner/cdf_criteria.hpp"
#include "tuner/literal_criteria.hpp"

#include <string>

namespace sehdr::tuner {

std::unique_ptr<Criterion> make_criterion(CriterionKind kind)
{
    switch (kind) {
    case CriterionKind::corr: return std::make_unique<PinnedCdfCorrelation>();
    case CriterionKind::emd: return std::make_unique<EarthMoverQuality>();
    case CriterionKind::ks: return std::make_unique<KolmogorovSmirnovQuality>();
    case CriterionKind::flat: return std::make_unique<LiteralFlatCorrelation>();
    case CriterionKind::equalize_hist: return std::make_unique<LiteralEqualizeHistCorrelation>();
    }
    throw config::ConfigError("tuner.criterion: unknown criterion #" + std::to_string(int(kind)));
}

std::unique_ptr<Criterion> make_criterion(const std::string& name)
{
    CriterionKind k{};
    if (from_name(name, k)) return make_criterion(k);
    throw config::ConfigError("tuner.criterion: unknown criterion '" + name +
                              "' (expected one of: " + name_list_text<CriterionKind>() + ")");
}

}  // namespace sehdr::tuner
