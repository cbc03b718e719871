// The modal basis: every DCT mode is an eigenvector of the reflecting grid
// Laplacian and decays at exactly λ_pq/RC, for even (DCT) and odd (mirrored
// DFT) sizes.
#include "rc/modal_basis.hpp"
#include "rc/rc_redistributor.hpp"
#include "rc_test_support.hpp"

#include <catch2/catch.hpp>

#include <cmath>

using namespace sehdr::rc;

namespace {

const double kPi = 3.141592653589793238462643;

cv::Mat_<double> mode_field(int w, int h, int p, int q)
{
    cv::Mat_<double> m(h, w);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) m(y, x) = std::cos(kPi * p * (x + 0.5) / w) * std::cos(kPi * q * (y + 0.5) / h);
    return m;
}

double lambda(int w, int h, int p, int q)
{
    const double sx = std::sin(kPi * p / (2.0 * w)), sy = std::sin(kPi * q / (2.0 * h));
    return 4.0 * sx * sx + 4.0 * sy * sy;
}

}  // namespace

TEST_CASE("every DCT mode decays at exactly exp(-lambda_pq t / RC) on even and odd grids")
{
    const double r = 10e3, c = 20e-15, rc = r * c;
    for (auto [w, h] : {std::pair{6, 4}, std::pair{5, 7}, std::pair{8, 1}, std::pair{3, 3}}) {
        RcRedistributor red(w, h, r, c);
        for (int p = 0; p < w; ++p)
            for (int q = 0; q < h; ++q) {
                const double t = 0.7 * rc;
                cv::Mat_<double> v = mode_field(w, h, p, q);
                const cv::Mat_<double> v0 = v.clone();
                red.apply(v, cv::Mat_<double>(), 0.0, t);
                const double decay = std::exp(-lambda(w, h, p, q) * t / rc);
                INFO(w << "x" << h << " mode (" << p << "," << q << ")");
                CHECK(testing::max_abs_diff(v, v0 * decay) < 1e-13);
            }
    }
}

TEST_CASE("the modal eigenvalues are those of the circuit's node equations (L applied directly)")
{
    // L·φ_pq = λ_pq·φ_pq for the reflecting 4-neighbour grid, computed from
    // the branch currents: the basis is the circuit's, not an assumption.
    for (auto [w, h] : {std::pair{6, 4}, std::pair{5, 7}}) {
        for (int p = 0; p < w; ++p)
            for (int q = 0; q < h; ++q) {
                const cv::Mat_<double> phi = mode_field(w, h, p, q);
                const cv::Mat_<double> lphi = testing::laplacian_current(phi, [](int, int, int, int) { return 1.0; });
                CHECK(testing::max_abs_diff(lphi, phi * lambda(w, h, p, q)) < 1e-13);
            }
    }
}

TEST_CASE("tau_slow_s is RC / (4 sin^2(pi / 2N)) with N the larger dimension")
{
    const double r = 5e3, c = 20e-15, rc = r * c;
    for (auto [w, h] : {std::pair{320, 240}, std::pair{5, 7}, std::pair{1920, 1080}}) {
        const RcRedistributor red(w, h, r, c);
        const int n = std::max(w, h);
        const double s = std::sin(kPi / (2.0 * n));
        CHECK(red.tau_slow_s() == Approx(rc / (4.0 * s * s)).epsilon(1e-13));
    }
    // docs/design.md §4: QVGA τ/RC = 1.04e4 (≈ N²/π² for large N).
    CHECK(RcRedistributor(320, 240, r, c).tau_slow_s() / rc == Approx(1.04e4).epsilon(3e-3));
}
