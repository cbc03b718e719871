#include "rc/step_response.hpp"

#include <algorithm>
#include <cmath>

namespace sehdr::rc {

StepResidual::StepResidual(int width, int height, double r_on_ohm, double c_a_f)
    : rx_(width, 1, r_on_ohm, c_a_f), ry_(height, 1, r_on_ohm, c_a_f)
{
    u0_.create(1, width);
    v0_.create(1, height);
    for (int x = 0; x < width; ++x) u0_(0, x) = x < width / 2 ? 1.0 : 0.0;
    for (int y = 0; y < height; ++y) v0_(0, y) = y < height / 2 ? 1.0 : 0.0;
}

double StepResidual::tau_slow_s() const
{
    // The slower of the two 1-D slowest modes (a 1-wide dimension has none).
    const double tx = rx_.tau_slow_s(), ty = ry_.tau_slow_s();
    if (!std::isfinite(tx)) return ty;
    if (!std::isfinite(ty)) return tx;
    return std::max(tx, ty);
}

double StepResidual::residual(double t_s)
{
    u0_.copyTo(u_);
    v0_.copyTo(v_);
    static const cv::Mat_<double> none;
    rx_.apply(u_, none, 0.0, t_s);
    ry_.apply(v_, none, 0.0, t_s);
    double fmin, fmax, gmin, gmax;
    cv::minMaxLoc(u_, &fmin, &fmax);
    cv::minMaxLoc(v_, &gmin, &gmax);
    // Rounding can leave −1e-17 where the exact value is ≥ 0.
    fmin = std::max(fmin, 0.0);
    gmin = std::max(gmin, 0.0);
    return std::max(fmax * gmax - fmin * gmin, 0.0);
}

double StepResidual::width_for_residual(double target, double lo, double hi)
{
    for (int it = 0; it < 400 && hi - lo > 1e-12 * hi; ++it) {
        // Geometric midpoint once the bracket is away from 0: the residual is
        // close to exponential in t, and the widths span decades.
        const double mid = lo > 0.0 ? std::sqrt(lo * hi) : 0.5 * (lo + hi);
        if (mid <= lo || mid >= hi) break;
        if (residual(mid) <= target)
            hi = mid;
        else
            lo = mid;
    }
    return hi;
}

}  // namespace sehdr::rc
