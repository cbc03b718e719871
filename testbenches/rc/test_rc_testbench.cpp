// The redistribution-timing testbench: separable step solution against the
// 2-D solver, the bisected widths, and the docs/design.md §4 estimates (the
// command's output contract: testbenches/app/redistribution/test_redistribution_command.cpp).
#include "rc/rc_redistributor.hpp"
#include "rc/redistribution_testbench.hpp"
#include "rc/step_response.hpp"

#include <catch2/catch.hpp>

#include <cmath>

using namespace sehdr::rc;

namespace {
const double kPi = 3.141592653589793238462643;

double step_residual_2d(int w, int h, double r, double c, double t)
{
    cv::Mat_<double> v(h, w, 0.0);
    v(cv::Rect(0, 0, w / 2, h / 2)).setTo(1.0);
    RcRedistributor red(w, h, r, c);
    red.apply(v, cv::Mat_<double>(), 0.0, t);
    double mn, mx;
    cv::minMaxLoc(v, &mn, &mx);
    return mx - mn;
}
}  // namespace

TEST_CASE("separable step residual equals the full 2-D solution on small grids")
{
    const double r = 10e3, c = 20e-15, rc = r * c;
    for (auto [w, h] : {std::pair{6, 4}, std::pair{5, 7}, std::pair{8, 8}, std::pair{2, 3}}) {
        StepResidual step(w, h, r, c);
        for (double k : {0.05, 0.5, 2.0, 10.0, 40.0}) {
            INFO(w << "x" << h << " t/RC = " << k);
            CHECK(step.residual(k * rc) == Approx(step_residual_2d(w, h, r, c, k * rc)).margin(1e-13));
        }
    }
}

TEST_CASE("bisected pulse widths are the shortest reaching each residual to 1e-9 relative")
{
    const int w = 64, h = 48;
    StepTest a{w, h, 10e3, 20e-15};
    const RedistributionResult r = compute_redistribution(a);
    StepResidual step(w, h, a.r_on_ohm, a.c_a_f);
    for (const auto& [key, eps] :
         std::vector<std::pair<std::string, double>>{{"1e-2", 1e-2}, {"1e-3", 1e-3}, {"1e-6", 1e-6}}) {
        const double tw = r.width_for_residual.at(key);
        INFO(key << " -> " << tw);
        CHECK(step.residual(tw) <= eps);
        CHECK(step.residual(tw * (1.0 - 1e-9)) > eps);
    }
    // Tiny grid: widths below the sweep start are bracketed from 0.
    StepTest tiny{2, 2, 100.0, 1e-15};
    const RedistributionResult rt = compute_redistribution(tiny);
    CHECK(rt.width_for_residual.at("1e-2") < 1e-6);
    StepResidual st(2, 2, 100.0, 1e-15);
    CHECK(st.residual(rt.width_for_residual.at("1e-2")) <= 1e-2);
}

TEST_CASE("pulse width for a residual follows the slowest mode: tau ln(4/(pi eps)) square and tau ln(2/(pi eps)) oblong")
{
    const double r = 5e3, c = 20e-15;  // RC = 100 ps, as in docs/design.md §4
    {
        const RedistributionResult sq = compute_redistribution({256, 256, r, c});
        const double est = sq.tau_slow_s * std::log(4.0 / (kPi * 1e-3));
        CHECK(sq.width_for_residual.at("1e-3") == Approx(est).epsilon(0.01));
    }
    {
        // QVGA is oblong: the 240-row direction decays 1.8x faster, so only
        // the 320-column mode is left and the constant is 2/π.  the design document's 7.4 µs
        // (square formula) is therefore ~10 % conservative for QVGA.
        const RedistributionResult q = compute_redistribution({320, 240, r, c});
        const double est = q.tau_slow_s * std::log(2.0 / (kPi * 1e-3));
        CHECK(q.width_for_residual.at("1e-3") == Approx(est).epsilon(0.01));
        CHECK(q.tau_slow_s / (r * c) == Approx(1.04e4).epsilon(3e-3));
    }
}
