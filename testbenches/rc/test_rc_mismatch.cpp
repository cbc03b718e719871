// Mismatched C_a and R_on: the CG / rational-exponential solver against a
// dense eigen-decomposition, conservation, the capacitance-weighted steady
// state, and agreement with the DCT solution when the mismatch is zero.
#include "rc/cram14.hpp"
#include "rc/mismatch_redistributor.hpp"
#include "rc/rc_redistributor.hpp"
#include "rc_test_support.hpp"

#include <catch2/catch.hpp>

#include <cmath>

using namespace sehdr::rc;
using namespace sehdr::rc::testing;

namespace {
const double kR = 10e3, kC = 20e-15, kRC = kR * kC;

std::function<double(int, int, int, int)> g_of(const SwitchConductances& g)
{
    return [g](int x, int y, int xn, int yn) {
        if (yn == y) return g.right_s(y, std::min(x, xn));
        return g.down_s(std::min(y, yn), x);
    };
}
}  // namespace

TEST_CASE("the (14 14) rational approximation of exp(-x) has uniform error below 3.5e-12 on 0 to inf")
{
    double worst = 0.0;
    for (int k = 0; k <= 200000; ++k) {
        const double x = 60.0 * k / 200000.0;
        worst = std::max(worst, std::abs(cram14::approx_exp_neg(x) - std::exp(-x)));
    }
    for (int k = 0; k <= 2000; ++k) {
        const double x = std::pow(10.0, -8.0 + 20.0 * k / 2000.0);
        worst = std::max(worst, std::abs(cram14::approx_exp_neg(x) - std::exp(-x)));
    }
    CHECK(worst < cram14::kError);
    CHECK(worst > 1e-13);  // and the bound is not loose by orders of magnitude
}

TEST_CASE("mismatched network: CG + rational exponential equals a dense eigen-decomposition")
{
    for (auto [w, h] : {std::pair{5, 4}, std::pair{6, 4}}) {
        const cv::Mat_<double> c = make_c_a_plane(w, h, kC, 0.03, 7);
        const SwitchConductances g = make_conductances(w, h, kR, 0.10, 8);
        const cv::Mat_<double> v0 = test_field(w, h, 0.2, 1.5, 20);
        const cv::Mat_<double> slew = test_field(w, h, 0.0, 3e8, 21);
        MismatchedRcRedistributor red(c, g, 1e-11);
        for (double t : {0.3 * kRC, 4.0 * kRC, 30.0 * kRC}) {
            cv::Mat_<double> v = v0.clone();
            red.apply(v, slew, 0.9, t);
            const auto& rep = red.last_report();
            const cv::Mat_<double> ref = dense_exact(v0, c, g_of(g), slew, 0.9, t);
            INFO(w << "x" << h << " t/RC = " << t / kRC << " iterations " << rep.iterations << " bound "
                   << rep.total_bound_v());
            CHECK(rep.converged);
            CHECK_FALSE(rep.cheap_path);
            CHECK(max_abs_diff(v, ref) < 1e-10);
            CHECK(max_abs_diff(v, ref) <= rep.total_bound_v() + 1e-13);  // the bound holds
            CHECK(rep.cg_bound_v <= 1e-11);
        }
    }
}

TEST_CASE("mismatched steady state is the capacitance-weighted mean reached on the cheap path")
{
    const int w = 9, h = 7;
    const cv::Mat_<double> c = make_c_a_plane(w, h, kC, 0.05, 3);
    const SwitchConductances g = make_conductances(w, h, kR, 0.05, 4);
    MismatchedRcRedistributor red(c, g);
    cv::Mat_<double> v = test_field(w, h, 0.0, 1.5, 22);
    const double weighted = v.dot(c) / cv::sum(c)[0];
    const double plain = cv::mean(v)[0];
    REQUIRE(std::abs(weighted - plain) > 1e-4);  // the weighting matters here
    red.apply(v, cv::Mat_<double>(), 0.0, 80.0 * red.tau_slow_bound_s());
    CHECK(red.last_pulse_took_cheap_path());
    CHECK(max_abs_diff(v, cv::Mat_<double>(h, w, weighted)) < 1e-12);
}

TEST_CASE("mismatched pulse conserves charge to 1e-12 relative and ramps it at the total photocurrent")
{
    const int w = 12, h = 10;
    const cv::Mat_<double> c = make_c_a_plane(w, h, kC, 0.02, 5);
    const SwitchConductances g = make_conductances(w, h, kR, 0.05, 6);
    MismatchedRcRedistributor red(c, g);
    cv::Mat_<double> v = test_field(w, h, 0.2, 1.5, 23);
    const cv::Mat_<double> slew = test_field(w, h, 0.0, 1e8, 24);
    const double q0 = v.dot(c), i_tot = slew.dot(c), t = 5.0 * kRC, gain = 1.1;
    red.apply(v, slew, gain, t);
    CHECK(std::abs(v.dot(c) - (q0 - gain * i_tot * t)) < 1e-12 * q0);
}

TEST_CASE("with zero mismatch the CG solver reproduces the exact DCT solution")
{
    for (auto [w, h] : {std::pair{16, 12}, std::pair{7, 5}}) {
        const cv::Mat_<double> c(h, w, kC);
        const SwitchConductances g = make_conductances(w, h, kR, 0.0, 1);
        MismatchedRcRedistributor mm(c, g, 1e-12);
        RcRedistributor dct(w, h, kR, kC);
        const cv::Mat_<double> slew = test_field(w, h, 0.0, 1e8, 25);
        cv::Mat_<double> a = test_field(w, h, 0.2, 1.5, 26), b = a.clone();
        mm.apply(a, slew, 1.0, 7.0 * kRC);
        dct.apply(b, slew, 1.0, 7.0 * kRC);
        INFO(w << "x" << h << " iterations " << mm.last_report().iterations);
        CHECK(max_abs_diff(a, b) < 1e-10);
        // The preconditioner is exact here: one iteration per shifted solve.
        CHECK(mm.last_report().max_solve_iterations <= 2);
    }
}

TEST_CASE("mismatch planes are seeded and reproducible and have the requested spread")
{
    const cv::Mat_<double> a = make_c_a_plane(200, 150, kC, 0.02, 42);
    const cv::Mat_<double> b = make_c_a_plane(200, 150, kC, 0.02, 42);
    const cv::Mat_<double> d = make_c_a_plane(200, 150, kC, 0.02, 43);
    CHECK(max_abs_diff(a, b) == 0.0);
    CHECK(max_abs_diff(a, d) > 0.0);
    cv::Scalar mean, sd;
    cv::meanStdDev(a, mean, sd);
    CHECK(mean[0] / kC == Approx(1.0).margin(0.001));
    CHECK(sd[0] / kC == Approx(0.02).epsilon(0.02));
    const SwitchConductances g = make_conductances(200, 150, kR, 0.05, 42);
    cv::Mat_<double> r = 1.0 / g.right_s;
    cv::meanStdDev(r, mean, sd);
    CHECK(mean[0] / kR == Approx(1.0).margin(0.002));
    CHECK(sd[0] / kR == Approx(0.05).epsilon(0.03));
}
