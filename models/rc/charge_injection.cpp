#include "rc/charge_injection.hpp"

#include "kernels/rng.hpp"

#include <stdexcept>

namespace sehdr::rc {

cv::Mat_<int> switch_count(int width, int height)
{
    if (width < 1 || height < 1) throw std::invalid_argument("switch_count: empty grid");
    cv::Mat_<int> n(height, width, 0);
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) n(y, x) = (x > 0) + (x < width - 1) + (y > 0) + (y < height - 1);
    return n;
}

cv::Mat_<double> charge_injection_dv(const cv::Mat_<double>& c, const ChargeInjectionParams& p)
{
    const int w = c.cols, h = c.rows;
    if (w < 1 || h < 1) throw std::invalid_argument("charge_injection_dv: empty C_a plane");
    cv::Mat_<double> q(h, w, 0.0);  // charge collected per node (C)
    const auto right = rng::CounterRng::keyed(p.seed, rng::Stream::inject_right);
    const auto down = rng::CounterRng::keyed(p.seed, rng::Stream::inject_down);
    // Horizontal switch (x,y)-(x+1,y) has index y·(W−1)+x, vertical
    // (x,y)-(x,y+1) has index y·W+x: a fixed numbering, so the pattern does
    // not depend on fill order.
    for (int y = 0; y < h; ++y)
        for (int x = 0; x + 1 < w; ++x) {
            const std::uint64_t idx = static_cast<std::uint64_t>(y) * (w - 1) + x;
            const double qe = p.q_per_switch_c + (p.sigma_c > 0.0 ? p.sigma_c * right.normal(idx) : 0.0);
            q(y, x) += qe;
            q(y, x + 1) += qe;
        }
    for (int y = 0; y + 1 < h; ++y)
        for (int x = 0; x < w; ++x) {
            const std::uint64_t idx = static_cast<std::uint64_t>(y) * w + x;
            const double qe = p.q_per_switch_c + (p.sigma_c > 0.0 ? p.sigma_c * down.normal(idx) : 0.0);
            q(y, x) += qe;
            q(y + 1, x) += qe;
        }
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            if (!(c(y, x) > 0.0)) throw std::invalid_argument("charge_injection_dv: C_a <= 0");
            q(y, x) /= c(y, x);
        }
    return q;
}

cv::Mat_<double> charge_injection_dv(int width, int height, double c_a_f, const ChargeInjectionParams& p)
{
    return charge_injection_dv(cv::Mat_<double>(height, width, c_a_f), p);
}

}  // namespace sehdr::rc
