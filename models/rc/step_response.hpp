// The standard redistribution step test, solved exactly and cheaply.
//
// Initial field: 1 V on nodes with column < ⌊W/2⌋ and row < ⌊H/2⌋, 0 V
// elsewhere, no photocurrent.  That quadrant is the product u(x)·v(y) of a 1-D
// column step and a 1-D row step, and the 2-D propagator of the grid is the
// Kronecker product of the two 1-D propagators (L = L_x ⊕ L_y), so
//     V(x, y, t) = f(x, t)·g(y, t),  f = exp(−t L_x/RC) u,  g = exp(−t L_y/RC) v.
// Both factors stay in [0, 1] (the propagators are averaging), hence
//     max V − min V = max f·max g − min f·min g,
// an O(W + H) evaluation per pulse width (two 1-D exact transforms) instead
// of a 2-D one: the 4K sweep with its bisections takes milliseconds.  The
// tests check it against the 2-D RcRedistributor on small grids.
//
// Monotonicity: for any initial field without photocurrent the spread
// max − min never grows, because V(t+s) = P_s V(t) with P_s non-negative and
// row-stochastic (every node becomes a weighted average of nodes); on a
// connected grid it strictly decreases until flat.  So "the shortest pulse
// reaching a residual ε" is well defined and bisection on t finds it.  (With
// non-uniform photocurrent this fails: the spread tends to the quasi-static
// pattern, not to 0.)
#pragma once

#include "rc/rc_redistributor.hpp"

#include <opencv2/core.hpp>

namespace sehdr::rc {

class StepResidual {
public:
    StepResidual(int width, int height, double r_on_ohm, double c_a_f);
    // Not copyable: a copy would share its cv::Mat workspaces (shallow copies).
    StepResidual(const StepResidual&) = delete;
    StepResidual& operator=(const StepResidual&) = delete;
    StepResidual(StepResidual&&) = default;
    StepResidual& operator=(StepResidual&&) = default;
    // Spread after a pulse of t_s divided by the initial spread (1 V).
    double residual(double t_s);
    // Slowest-mode time constant of the 2-D grid: RC / (4 sin²(π/2N)), N = max(W,H).
    double tau_slow_s() const;
    // Shortest pulse (s) whose residual is ≤ target, to a relative precision
    // of 1e-12 in t, by bisection between bracketing widths lo_s < hi_s
    // (residual(lo) > target ≥ residual(hi); lo may be 0).
    double width_for_residual(double target, double lo_s, double hi_s);

private:
    RcRedistributor rx_, ry_;  // 1-D chains along x (W nodes) and y (H nodes)
    cv::Mat_<double> u0_, v0_, u_, v_;
};

}  // namespace sehdr::rc
