// Exact charge redistribution through finite-resistance GL_EN switches.
//
// During a pulse every Va node is tied to its 4 neighbours by R_on and keeps
// discharging at its own photocurrent slew:
//     C·dV/dt = −(1/R)·L·V − C·g·a          (a_i ≥ 0 in V/s, g the gain)
// with L the reflecting-border grid Laplacian.  In the modal basis (DCT-II,
// modal_basis.hpp) each mode is an independent first-order ODE,
//     dV̂_pq/dt = −g·â_pq − (λ_pq/RC)·V̂_pq,
// solved in closed form over the whole pulse:
//     V̂(t) = E·V̂(0) − g·RC·(1 − E)·â/λ,   E = exp(−λ t/RC)   (pq ≠ 0)
//     V̂_00(t) = V̂_00(0) − g·â_00·t                           (the mean ramps)
// so one pulse is one forward transform, one fused diagonal pass and one
// inverse transform: no time step, no error beyond rounding (~1e-14 V).
//
// Reuse across pulses: the decay factors are separable, E_pq = ex_p·ey_q, and
// are kept as two 1-D tables per pulse duration (recomputed only when the
// duration changes).  The slew term needs the transform of the slew plane; it
// is computed once and kept while the slew plane's content is unchanged (a
// 64-bit hash of the plane is compared on every call: one read pass, ~1 % of a
// transform at 4K).
//
// Cheap path: when exp(−λ_min·t/RC)·‖u‖₂ < 1e-12 V, with u the initial field
// minus its long-pulse limit, every transient is below 1e-12 V at every node
// (‖·‖∞ ≤ ‖·‖₂, and the modes decay at least as fast as the slowest), and the
// result is that limit: the ideal mean ramping at the mean slew, plus the
// quasi-static pattern −g·RC·L⁺a that non-uniform photocurrents hold up
// through finite switches (zero for uniform or absent slews; kept as one
// cached plane otherwise).  No transform is taken.
//
// Rails: the linear solution ignores the Va floor inside the pulse.  With
// set_va_floor() the result is clipped at the floor after the pulse.  This is
// an approximation with a one-sided bound: a node at the floor stops
// discharging, which only adds non-negative current, and the network is an
// averaging (positive, row-stochastic) semigroup, so the true voltage V*
// satisfies  clip(V) ≤ V* ≤ clip(V) + g·t·max a;  last_clip_bound_v()
// reports it, and 0 when min V(0) − g·t·max a stays above the floor (then no
// node can have reached it at any time during the pulse).
#pragma once

#include "rc/modal_basis.hpp"

#include <opencv2/core.hpp>

#include <cstdint>
#include <limits>
#include <vector>

namespace sehdr::rc {

class RcRedistributor {
public:
    // Transients below this (V) are taken as decayed (cheap path).
    static constexpr double kCheapResidualV = 1e-12;

    // width×height Va nodes, every switch r_on_ohm, every node c_a_f.
    // Throws std::invalid_argument for sizes < 1 or non-positive R, C.
    RcRedistributor(int width, int height, double r_on_ohm, double c_a_f);
    // Not copyable: a copy would share its cv::Mat workspaces (shallow copies).
    RcRedistributor(const RcRedistributor&) = delete;
    RcRedistributor& operator=(const RcRedistributor&) = delete;
    RcRedistributor(RcRedistributor&&) = default;
    RcRedistributor& operator=(RcRedistributor&&) = default;

    // Advances va_v (H×W, V) over one pulse of duration_s with every switch
    // closed; node i also discharges at gain·slew_v_per_s(i) (V/s; an empty
    // Mat means no photocurrent).  duration_s ≥ 0 (0 leaves va unchanged).
    void apply(cv::Mat_<double>& va_v, const cv::Mat_<double>& slew_v_per_s, double gain, double duration_s);

    // Pulse length after which every transient of a pulse starting from va_v
    // (with the same slew plane and gain) is below kCheapResidualV at every
    // node: τ_slow·ln(‖u‖₂/1e-12 V), u = va − its long-pulse limit at t = 0
    // (0 when already below).  apply() over at least this duration takes the
    // cheap path.  Same argument checks as apply().
    double settle_time_s(const cv::Mat_<double>& va_v, const cv::Mat_<double>& slew_v_per_s, double gain);
    // Amplitude max_i |g·RC·(L⁺a)_i| (V) of the quasi-static pattern that
    // non-uniform slews hold up across the closed switches (0 without slews).
    double quasi_static_amplitude_v(const cv::Mat_<double>& slew_v_per_s, double gain);

    // Clip at this floor (V) after each pulse; −inf (default) = never clip.
    void set_va_floor(double va_floor_v) { floor_v_ = va_floor_v; }
    // Upper bound (V) of the clipping approximation in the last pulse (0 when
    // no node can have reached the floor).
    double last_clip_bound_v() const { return last_clip_bound_v_; }

    // Slowest-mode time constant RC/λ_min = RC / (4 sin²(π/2N)), N = max(W,H)
    // (+inf for a 1×1 grid, which has no such mode).
    double tau_slow_s() const { return tau_slow_s_; }
    double rc_s() const { return rc_s_; }
    int width() const { return basis_.width(); }
    int height() const { return basis_.height(); }
    bool last_pulse_took_cheap_path() const { return cheap_; }

private:
    void set_duration(double t_s);
    void update_slew(const cv::Mat_<double>& slew);
    void ensure_pattern();
    void check_args(const cv::Mat_<double>& va, const cv::Mat_<double>& slew, double gain) const;
    // ‖u‖₂ (see settle_time_s) and the mean of va, from sums around va(0,0).
    double transient_norm2(const cv::Mat_<double>& va, double gain, bool have_slew, double& mean) const;
    void clip(cv::Mat_<double>& va, double v0_min, double gain, double t_s, double a_max);

    ModalBasis basis_;
    double rc_s_;
    double tau_slow_s_;
    double floor_v_ = -std::numeric_limits<double>::infinity();
    double last_clip_bound_v_ = 0.0;
    bool cheap_ = false;

    // Decay tables for the current duration: exp(−λ t/RC) and expm1(−λ t/RC)
    // per 1-D mode (expm1 keeps 1 − E accurate for slow modes).
    double duration_s_ = std::numeric_limits<double>::quiet_NaN();
    std::vector<double> ex_, ey_, mx_, my_;
    double e_min_ = 1.0;  // exp(−λ_min t/RC)

    // Slew cache: ŝ = â/λ per slot (0 at mode 0), â_00, mean slew, and the
    // spatial pattern RC-free L⁺a (filled when the cheap path first needs it).
    bool slew_valid_ = false;
    bool slew_zero_ = true;
    std::uint64_t slew_hash_ = 0;
    int slew_rows_ = 0, slew_cols_ = 0;
    double slew_mode0_ = 0.0, slew_mean_ = 0.0, slew_max_ = 0.0;
    cv::Mat_<double> slew_over_lambda_;
    bool pattern_valid_ = false;
    cv::Mat_<double> pattern_;

    cv::Mat_<double> spec_;  // work spectrum (odd sizes; even sizes work in place)
};

// 64-bit content hash of a plane (values and shape); used to detect a changed
// slew plane without keeping a copy of it.
std::uint64_t plane_hash(const cv::Mat_<double>& m);

}  // namespace sehdr::rc
