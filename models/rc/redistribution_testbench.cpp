#include "rc/redistribution_testbench.hpp"

#include "rc/step_response.hpp"

#include <fmt/core.h>

#include <cmath>
#include <limits>
#include <stdexcept>

namespace sehdr::rc {

const std::vector<std::pair<double, std::string>>& residual_targets()
{
    static const std::vector<std::pair<double, std::string>> t{{1e-2, "1e-2"}, {1e-3, "1e-3"}, {1e-6, "1e-6"}};
    return t;
}

RedistributionResult compute_redistribution(const StepTest& test)
{
    if (test.width < 2 || test.height < 2 || !(test.r_on_ohm > 0.0) || !(test.c_a_f > 0.0) ||
        !std::isfinite(test.r_on_ohm) || !std::isfinite(test.c_a_f))
        throw std::invalid_argument(fmt::format("step test {}x{}, r_on {} Ohm, c_a {} F: needs at least 2x2 nodes "
                                                "and finite positive r_on and c_a",
                                                test.width, test.height, test.r_on_ohm, test.c_a_f));
    RedistributionResult res;
    StepResidual step(test.width, test.height, test.r_on_ohm, test.c_a_f);
    res.rc_s = test.r_on_ohm * test.c_a_f;
    res.tau_slow_s = step.tau_slow_s();

    // 10 per decade, 1e-6 s .. 1 s inclusive (computed from the integer index
    // so the end points are exact powers of ten).
    constexpr int kPerDecade = 10, kDecades = 6;
    for (int k = 0; k <= kPerDecade * kDecades; ++k) {
        const double t = std::pow(10.0, -6.0 + static_cast<double>(k) / kPerDecade);
        res.pulse_width_s.push_back(t);
        res.residual_rel.push_back(step.residual(t));
        if (k > 0 && res.residual_rel[k] > res.residual_rel[k - 1]) res.residual_monotone = false;
    }

    // Shortest width for a target: bracket from the sweep (extending beyond
    // 1 s by decades if needed), then bisect on the exact solution.
    auto width_for = [&](double target) {
        double lo = 0.0, hi = 0.0;
        for (std::size_t k = 0; k < res.pulse_width_s.size(); ++k) {
            if (res.residual_rel[k] <= target) {
                hi = res.pulse_width_s[k];
                lo = k > 0 ? res.pulse_width_s[k - 1] : 0.0;
                break;
            }
        }
        if (hi == 0.0) {
            lo = res.pulse_width_s.back();
            hi = 10.0 * lo;
            while (step.residual(hi) > target) {
                lo = hi;
                hi *= 10.0;
                if (hi > 1e12) return std::numeric_limits<double>::infinity();
            }
        }
        return step.width_for_residual(target, lo, hi);
    };
    for (const auto& [eps, key] : residual_targets()) res.width_for_residual[key] = width_for(eps);
    for (int bits : {8, 10, 12}) res.width_for_lsb[bits] = width_for(1.0 / ((1 << bits) - 1));
    return res;
}

}  // namespace sehdr::rc
