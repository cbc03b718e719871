// Energy per frame: closed forms, conservation, and two independent methods
// for the dissipation of finite switches.
#include "energy/energy_model.hpp"
#include "kernels/interval_update.hpp"
#include "rc/rc_redistributor.hpp"
#include "test_planes.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <random>

using namespace sehdr;

namespace {

cv::Mat_<double> random_va(int w, int h, unsigned seed)
{
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0.2, 1.5);
    cv::Mat_<double> v(h, w);
    for (auto& x : v) x = u(rng);
    return v;
}

// Independent reference: the grid's node equations C dv/dt = −Σ (v_i − v_j)/R
// − C·g·a_i integrated by RK4 with small steps, the resistor power
// Σ_edges (Δv)²/R integrated by Simpson's rule on the same steps.
double ode_resistor_dissipation(cv::Mat_<double> v, double r, double c, const cv::Mat_<double>& slew, double t,
                                int steps)
{
    const int H = v.rows, W = v.cols;
    auto deriv = [&](const cv::Mat_<double>& s) {
        cv::Mat_<double> d(H, W, 0.0);
        for (int y = 0; y < H; ++y)
            for (int x = 0; x < W; ++x) {
                double i = 0;
                if (x > 0) i += s(y, x - 1) - s(y, x);
                if (x + 1 < W) i += s(y, x + 1) - s(y, x);
                if (y > 0) i += s(y - 1, x) - s(y, x);
                if (y + 1 < H) i += s(y + 1, x) - s(y, x);
                d(y, x) = i / (r * c) - (slew.empty() ? 0.0 : slew(y, x));
            }
        return d;
    };
    auto power = [&](const cv::Mat_<double>& s) {
        double p = 0;
        for (int y = 0; y < H; ++y)
            for (int x = 0; x < W; ++x) {
                if (x + 1 < W) p += (s(y, x + 1) - s(y, x)) * (s(y, x + 1) - s(y, x)) / r;
                if (y + 1 < H) p += (s(y + 1, x) - s(y, x)) * (s(y + 1, x) - s(y, x)) / r;
            }
        return p;
    };
    const double h = t / steps;
    double e = 0;
    double p0 = power(v);
    for (int k = 0; k < steps; ++k) {
        // Midpoint state for Simpson: two half RK4 steps.
        auto rk4 = [&](const cv::Mat_<double>& s, double dt) {
            const cv::Mat_<double> k1 = deriv(s);
            const cv::Mat_<double> k2 = deriv(s + 0.5 * dt * k1);
            const cv::Mat_<double> k3 = deriv(s + 0.5 * dt * k2);
            const cv::Mat_<double> k4 = deriv(s + dt * k3);
            return cv::Mat_<double>(s + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4));
        };
        const cv::Mat_<double> mid = rk4(v, 0.5 * h);
        const cv::Mat_<double> end = rk4(mid, 0.5 * h);
        const double pm = power(mid), p1 = power(end);
        e += h / 6.0 * (p0 + 4 * pm + p1);
        v = end;
        p0 = p1;
    }
    return e;
}

}  // namespace

TEST_CASE("Ideal charge sharing of two nodes loses the hand-computed energy", "[energy]")
{
    // 1.5 V and 0.5 V on 20 fF each: V̄ = 1 V; ½C(0.5² + 0.5²) = 5 fJ.
    cv::Mat_<double> va(1, 2);
    va(0, 0) = 1.5;
    va(0, 1) = 0.5;
    const double c = 20e-15;
    CHECK(energy::sharing_loss_j(va, c) == Approx(5e-15).epsilon(1e-14));
    // Conservation: the stored energy falls by exactly that (charge is kept).
    const double e0 = energy::stored_energy_j(va, c);
    const cv::Mat_<double> after(1, 2, 1.0);
    CHECK(e0 - energy::stored_energy_j(after, c) == Approx(5e-15).epsilon(1e-12));
    // Unequal capacitances: V̄ = (30·1.5 + 10·0.5)/40 = 1.25 V.
    cv::Mat_<double> cp(1, 2);
    cp(0, 0) = 30e-15;
    cp(0, 1) = 10e-15;
    const double expected = 0.5 * (30e-15 * 0.25 * 0.25 + 10e-15 * 0.75 * 0.75);
    CHECK(energy::sharing_loss_j(va, 0, cp) == Approx(expected).epsilon(1e-12));
    CHECK(energy::sharing_loss_from_sums_j(1.5 * 1.5 + 0.25, 2.0, 2.0, c) == Approx(5e-15).epsilon(1e-12));
}

TEST_CASE("The plane pass accumulates the sums the sharing loss needs", "[energy]")
{
    // A pass with store_va: the loss from its sums equals the loss of the
    // stored plane computed directly.
    kernels::ArrayPlanes P;
    P.i_px_a = testing::random_plane(37, 23, 1e-14, 3, 7);
    P.q_s = cv::Mat_<double>(23, 37, 0.0);
    P.va_v = cv::Mat_<double>(23, 37, 0.0);
    P.on = cv::Mat_<std::uint8_t>(23, 37, std::uint8_t(1));
    kernels::PassSpec S;
    S.v_start_v = 1.5;
    S.store_va = true;
    S.window_end_s = 1;
    S.v_mid_v = 0.75;
    S.k_a_uniform = 1 / 20e-15;
    kernels::Segment seg;
    seg.kind = kernels::Segment::Kind::separate;
    seg.t0_s = 0;
    seg.t1_s = 5e-3;
    seg.gain = 1;
    S.segments = {seg};
    const auto r = kernels::run_pass(P, S);
    const double from_sums =
        energy::sharing_loss_from_sums_j(r.weighted_va_sq_sum, r.weighted_va_sum, r.weight_sum, 20e-15);
    REQUIRE(from_sums > 1e-16);
    CHECK(from_sums == Approx(energy::sharing_loss_j(P.va_v, 20e-15)).epsilon(1e-9));
}

TEST_CASE("Finite switches: a settled pulse dissipates the ideal charge-sharing loss", "[energy]")
{
    const int W = 6, H = 5;
    const double r = 10e3, c = 20e-15;
    const cv::Mat_<double> va0 = random_va(W, H, 3);
    rc::RcRedistributor rc(W, H, r, c);
    cv::Mat_<double> va1 = va0.clone();
    const double tau = r * c;
    rc.apply(va1, cv::Mat_<double>(), 1.0, 2000 * tau);
    const double ideal = energy::sharing_loss_j(va0, c);
    CHECK(energy::rc_dissipation_j(va0, va1, c, {}, 1.0, 2000 * tau) == Approx(ideal).epsilon(1e-9));
}

TEST_CASE("Finite switches: a short pulse dissipates what the resistors integrate (two methods)", "[energy]")
{
    const int W = 4, H = 3;
    const double r = 10e3, c = 20e-15, tau = r * c;
    const cv::Mat_<double> va0 = random_va(W, H, 11);
    const double ideal = energy::sharing_loss_j(va0, c);
    double last = 0;
    for (double t : {0.05 * tau, 0.3 * tau, 1.0 * tau, 3.0 * tau}) {
        rc::RcRedistributor rc(W, H, r, c);
        cv::Mat_<double> va1 = va0.clone();
        rc.apply(va1, cv::Mat_<double>(), 1.0, t);
        const double from_solution = energy::rc_dissipation_j(va0, va1, c, {}, 1.0, t);
        const double from_ode = ode_resistor_dissipation(va0, r, c, {}, t, 400);
        INFO("t = " << t / tau << " tau");
        CHECK(from_solution == Approx(from_ode).epsilon(1e-7));
        CHECK(from_solution > last);   // dissipation grows with the pulse ...
        CHECK(from_solution < ideal);  // ... towards the ideal loss
        last = from_solution;
    }
}

TEST_CASE("Finite switches with photocurrent: the energy balance subtracts the sinks' work", "[energy]")
{
    const int W = 4, H = 3;
    const double r = 10e3, c = 20e-15, tau = r * c;
    const cv::Mat_<double> va0 = random_va(W, H, 5);
    // Slews large enough that the sinks take a visible share over the pulse.
    cv::Mat_<double> slew = testing::random_plane(W, H, 1e8, 1, 9);
    const double t = 0.5 * tau;
    rc::RcRedistributor rc(W, H, r, c);
    cv::Mat_<double> va1 = va0.clone();
    rc.apply(va1, slew, 1.0, t);
    const double from_solution = energy::rc_dissipation_j(va0, va1, c, slew, 1.0, t);
    const double from_ode = ode_resistor_dissipation(va0, r, c, slew, t, 400);
    const double without_sinks = energy::stored_energy_j(va0, c) - energy::stored_energy_j(va1, c);
    REQUIRE(without_sinks - from_ode > 0.05 * from_ode);  // the sinks take a real share here
    // The trapezoid rule on ∫V is O(t³ v''): within 2 % here, and far closer
    // than leaving the sinks out.
    CHECK(from_solution == Approx(from_ode).epsilon(0.02));
    CHECK(std::fabs(from_solution - from_ode) < 0.2 * std::fabs(without_sinks - from_ode));
}

TEST_CASE("Frame breakdown from activity counts, by hand", "[energy]")
{
    energy::FrameActivity a;
    a.width = 4;
    a.height = 3;
    a.adc_bits = 8;
    a.pulses = 10;
    a.sharing_loss_j = 1e-12;
    a.buffer_toggles = 100;
    a.reset_charge_c = 2e-13;
    a.v_reset_v = 1.5;
    a.conversions = 12;
    a.readout_bytes = 12;
    a.host_bytes = 12;
    energy::Coefficients k;
    const auto b = energy::frame_energy(a, k);
    CHECK(energy::switch_count(4, 3) == 3 * 3 + 4 * 2);
    CHECK(b.gl_en_gate_j == Approx(10 * 17 * 1.5e-15 * 1.8 * 1.8));
    CHECK(b.buffers_j == Approx(0.5 * 100 * 5e-15 * 1.8 * 1.8));
    CHECK(b.reset_j == Approx(1.5 * 2e-13));
    CHECK(b.adc_j == Approx(12 * 0.5e-12 * 256));
    CHECK(b.readout_j == Approx(96 * 30e-12));
    CHECK(b.host_link_j == Approx(96 * 100e-12));
    CHECK(b.total_j() ==
          Approx(b.gl_en_gate_j + 1e-12 + b.buffers_j + b.reset_j + b.adc_j + b.readout_j + b.host_link_j));
}
