// RC redistribution with mismatched node capacitances and switch resistances.
//
//     C_i·dV_i/dt = −Σ_j G_ij (V_i − V_j) − g·C_i·a_i        (C·V' = −K·V − g·C·a)
//
// Unequal C_i or G_ij break the DCT diagonalisation, so the pulse is solved
// as follows (exact up to the reported bounds, no time stepping):
//  1. Charge: the capacitance-weighted mean m = ΣC·V/ΣC ramps exactly at
//     ā_C = ΣC·a/ΣC.
//  2. Quasi-static pattern: U solves K·U = −g·(C·a − C·ā_C) with ΣC·U = 0
//     (singular but consistent; preconditioned CG, preconditioner the uniform
//     network's pseudo-inverse (Ḡ·L)⁺ applied by the DCT).  Cached per slew
//     plane.  Then V_p(t) = m(t) + U solves the ODE exactly.
//  3. Transient W = V − V_p obeys C·W' = −K·W: W(t) = exp(−t·C⁻¹K)·W(0),
//     evaluated with the (14,14) uniform rational approximation of exp(−x)
//     on [0, ∞) (cram14.hpp):  W(t) ≈ α0·W0 + Re Σ_i v_i,  where
//     (t·K − θ_i·C)·v_i = α_i·C·W0 — seven complex-symmetric shifted solves,
//     each by preconditioned COCG (conjugate orthogonal CG) with the uniform
//     network's (t·Ḡ·L − θ_i·C̄)⁻¹, diagonal in the DCT basis.  With a few %
//     mismatch the preconditioned operator is I + O(mismatch) and each solve
//     converges in ~5–15 iterations.
//  4. The result is projected back onto ΣC·W = 0 (charge is conserved to
//     rounding, whatever the solver tolerance).
// Error bounds (∞-norm, V), reported per pulse:
//   rational: δ·‖C^½W0‖₂/√C_min with δ = 3.5e-12 (the approximation's
//             uniform error on the whole spectrum);
//   CG:       Σ_i ‖C^-½ r_i‖₂ / (|Im θ_i|·√C_min)  (|tμ − θ_i| ≥ |Im θ_i|);
//   pattern:  2·|g|·‖r_U‖₂ / (G_min·λ_min(L))       (λ₂(K) ≥ G_min·λ_min(L)).
// Cheap path: when exp(−t·μ₂)·‖C^½W0‖₂/√C_min < 1e-12 V with the lower
// bound μ₂ ≥ G_min·λ_min(L)/C_max (Courant–Fischer), the result is V_p(t):
// for zero slews exactly the capacitance-weighted mean (the ideal model).
// Rails: with set_va_floor() the result is clipped after the pulse, with the
// one-sided bound of RcRedistributor (clip_bound_v, not in total_bound_v).
#pragma once

#include "rc/modal_basis.hpp"

#include <opencv2/core.hpp>

#include <complex>
#include <cstdint>
#include <limits>

namespace sehdr::rc {

// Conductances of the switches (S): right_s is H×(W−1), between (x,y) and
// (x+1,y); down_s is (H−1)×W, between (x,y) and (x,y+1).
struct SwitchConductances {
    cv::Mat_<double> right_s;
    cv::Mat_<double> down_s;
};

// Per-node C_a = c_a·(1 + σ·n_i), n_i standard normal from (seed, node index);
// clamped at 0.1·c_a (a 9σ event for the allowed σ ≤ 0.1; documented).
cv::Mat_<double> make_c_a_plane(int width, int height, double c_a_f, double sigma_rel, std::uint64_t seed);
// Per-switch R = r_on·(1 + σ·n_e) (clamped at 0.1·r_on), returned as G = 1/R.
SwitchConductances make_conductances(int width, int height, double r_on_ohm, double sigma_rel, std::uint64_t seed);

struct MismatchSolveReport {
    bool cheap_path = false;
    bool converged = true;  // every CG solve met its share of the tolerance
    int iterations = 0;     // CG iterations in the last pulse (all solves)
    int max_solve_iterations = 0;
    double cg_bound_v = 0.0;         // from the CG residuals of the 7 shifted solves
    double rational_bound_v = 0.0;   // (14,14) approximation of exp
    double pattern_bound_v = 0.0;    // quasi-static solve (0 without photocurrent)
    double transient_bound_v = 0.0;  // cheap path: neglected transient
    double clip_bound_v = 0.0;       // floor clipping after the pulse (one-sided, V* ≥ result)
    double total_bound_v() const { return cg_bound_v + rational_bound_v + pattern_bound_v + transient_bound_v; }
};

class MismatchedRcRedistributor {
public:
    static constexpr double kCheapResidualV = 1e-12;

    // tolerance_v: target for the CG part of the bound (the rational part is
    // fixed by the approximation).  max_iterations per solve.
    MismatchedRcRedistributor(cv::Mat_<double> c_a_f, const SwitchConductances& g, double tolerance_v = 1e-9,
                              int max_iterations = 300);
    // Not copyable: a copy would share its cv::Mat workspaces (shallow copies).
    MismatchedRcRedistributor(const MismatchedRcRedistributor&) = delete;
    MismatchedRcRedistributor& operator=(const MismatchedRcRedistributor&) = delete;
    MismatchedRcRedistributor(MismatchedRcRedistributor&&) = default;
    MismatchedRcRedistributor& operator=(MismatchedRcRedistributor&&) = default;

    // Same contract as RcRedistributor::apply (slew a_i in V/s, I_i = C_i·a_i).
    void apply(cv::Mat_<double>& va_v, const cv::Mat_<double>& slew_v_per_s, double gain, double duration_s);

    // Pulse length after which the neglected transient of a pulse starting
    // from va_v is below kCheapResidualV (its cheap-path test, with the
    // Courant–Fischer lower bound on the slowest rate): apply() over at least
    // this duration takes the cheap path.  0 when already below.
    double settle_time_s(const cv::Mat_<double>& va_v, const cv::Mat_<double>& slew_v_per_s, double gain);

    void set_va_floor(double va_floor_v) { floor_v_ = va_floor_v; }
    const MismatchSolveReport& last_report() const { return report_; }
    bool last_pulse_took_cheap_path() const { return report_.cheap_path; }
    // No mode is slower than this: C_max / (G_min·λ_min(L)).
    double tau_slow_bound_s() const { return tau_bound_s_; }
    int width() const { return basis_.width(); }
    int height() const { return basis_.height(); }

    // K·v (A·V units): the weighted grid Laplacian; public for the tests.
    void apply_k(const cv::Mat_<double>& v, cv::Mat_<double>& out) const;

private:
    struct CPlane {
        cv::Mat_<double> re, im;
    };
    void solve_pattern(const cv::Mat_<double>& slew);
    bool update_slew(const cv::Mat_<double>& slew, double gain);  // true: non-zero slews
    int solve_shifted(double t_s, std::complex<double> theta, const cv::Mat_<double>& rhs_re,
                      const cv::Mat_<double>& rhs_im, double target_v, double& bound_v);
    void precondition_shifted(double t_s, std::complex<double> theta, const CPlane& r, CPlane& z);
    void apply_shifted(double t_s, std::complex<double> theta, const CPlane& x, CPlane& out);

    ModalBasis basis_;
    cv::Mat_<double> c_, inv_sqrt_c_;
    SwitchConductances g_;
    double tol_v_;
    int max_iter_;
    double c_sum_ = 0, c_mean_ = 0, c_min_ = 0, c_max_ = 0, g_mean_ = 0, g_min_ = 0;
    double tau_bound_s_ = 0;
    double floor_v_ = -std::numeric_limits<double>::infinity();
    MismatchSolveReport report_;

    // Pattern cache (per slew plane content).
    bool slew_valid_ = false, slew_zero_ = true;
    std::uint64_t slew_hash_ = 0;
    double slew_cmean_ = 0.0;       // ā_C (V/s)
    double pattern_res_bound_ = 0;  // ‖δU‖∞ bound per unit gain (V)
    cv::Mat_<double> pattern_;      // U per unit gain (V)

    // Work planes.
    CPlane x_, r_, z_, p_, q_;
    cv::Mat_<double> w0_, acc_, tmp_, spec_a_, spec_b_;
};

}  // namespace sehdr::rc
