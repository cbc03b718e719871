// Switch off-leakage: the Va grid between GL_EN pulses (docs/models/switch_off_leakage.md).
//
// With open switches of finite resistance R_off the Va nodes stay weakly tied
// to their 4 neighbours:
//     C_i·dV_i/dt = Σ_j G_ij·(V_j − V_i) − C_i·g·a_i,      V_i ≥ VL_a,
// a node at the rail held there while its photocurrent exceeds its leakage
// inflow (the excess charge is lost to the substrate), every buffer watching
// its own node.  Uniform network: G = 1/R_off, C = C_a; mismatched: per-node
// C_a and per-switch G (mismatch_redistributor.hpp's planes).
//
// Method: a certified sub-stepped integrator, exact in each node's own
// photocurrent and rail, second order in the (weak) coupling.  Per sub-step h
// at constant gain:
//   1. predictor: each node follows its own clipped ramp at slew
//      g·a_i − d_i(t0), d_i the leakage inflow (V/s) at the sub-step start;
//      its time average W̄*_i over the sub-step has a closed form;
//   2. corrector: the leakage inflow is re-evaluated on the averages,
//      d̄_i = Σ_j G_ij (W̄*_j − W̄*_i)/C_i, and each node follows the clipped
//      ramp at slew σ_i = g·a_i − d̄_i (rising when the inflow wins).  The
//      buffer decisions, crossing times and the counting window are exact for
//      that ramp (falling: step_segment of kernels/pixel_model.hpp; rising:
//      off → on at the hysteresis rise threshold).
// Σ_i C_i·d̄_i = 0 (antisymmetric fluxes), so Σ C·Va changes only by the
// photocurrent and the charge lost at the rail, which is counted.
//
// Error bound (V, per node, computed every sub-step and reported as its
// maximum): with the model trajectory W and the exact one V, e = W − V obeys
// e' = −A·e + r with A = C⁻¹K (zero row sums, ‖A‖∞ ≤ 2κ, κ = max_i Σ_j G_ij/C_i)
// and r_i(t) = Σ_j G_ij ((W_j(t) − W̄*_j) − (W_i(t) − W̄*_i))/C_i.  Per node
//     e_i(t1) ≤ ê_i + |∫r_i| + 2κ_i·h·Σ_{j∈N[i]} Q_j + third,
// ê_i ≥ (exp(−hA)|e(t0)|)_i the start errors carried over the sub-step:
// exp(−hA) = e^{−κh}·exp(hM) with M = κI − A ≥ 0 (row sums κ), so with the
// first two terms of exp(hM) and the rest (row sums r2 = 1 − e^{−κh}(1 + κh))
// bounded by the largest start error,
//     ê_i = e^{−κh}·(e_i + h·(κ·e_i + Σ_j G_ij (e_j − e_i)/C_i)) + r2·max_j e_j
// (without the factor e^{−κh} for the whole sub-step, not only its end).
// The errors thus spread as the network does, not at the worst node's size.
// ∫r_i = h·Σ_j G_ij ((W̄_j − W̄*_j) − (W̄_i − W̄*_i))/C_i in closed form (second
// order), Q_j = Σ_k G_jk (U_j + U_k)/C_j ≥ ∫|r_j| with U_k = ∫|W_k − W̄*_k| in
// closed form, and a global third-order term in R = max sup|r|.  Near the rail
// the projection breaks the signed formula: a node the model holds at the
// rail contributes max(0, Q_i + … − (VL_a − (v0 − σ_i h))) (it is at the rail
// in both), a node the model keeps above it max(signed term, v1 − VL_a), and
// a node whose exact trajectory might leave the rail the first-order Q_i.
// Buffer on-time: within a sub-step the exact node lies within
// δ_i = ê_i + Q_i + 2κ_i·h·Σ Q_j + third of the model ramp, so the on-time can differ only while
// the ramp is within δ_i of a switching point: at most min(window, 2δ_i/|σ_i|)
// per sub-step, and the whole window while the state is ambiguous (the node
// stayed inside the hysteresis band widened by δ).  These per-node bounds are
// accumulated gain-weighted (Δq_i; |ΔVpx_i| ≤ I_px,i·Δq_i/C_px).
//
// R_off = ∞: no coupling, one sub-step per stretch, every node is the ideal
// clipped ramp evaluated by step_segment: bit for bit the ideal pass.
//
// A sub-step that starts with the whole grid at the rail (every Va bit for bit
// VL_a, falling, buffer off) carries no current and leaves the grid there: the
// rest of the stretch takes a one-pass shortcut with the same results bit for
// bit (OffLeakageOptions::rail_shortcut).  The per-node bound is first made
// uniform at its maximum there (the rail pass carries one value).
//
// Between two advance() calls the caller may have changed Va (a pulse): the
// per-node bound then starts from its maximum, which any mixing of the nodes
// keeps valid, or from its C-weighted mean when every node was set to one
// common value since (an ideal pulse: the C-weighted mean; BoundStart).
#pragma once

#include "kernels/pixel_model.hpp"
#include "rc/mismatch_redistributor.hpp"

#include <opencv2/core.hpp>

#include <cstdint>
#include <limits>
#include <vector>

namespace sehdr::rc {

// Resistance of an open switch at a temperature: leakage ×2 per doubling_k,
// R_off(T) = R_off(T_ref) · 2^(−(T − T_ref)/T_double).  inf stays inf.
double r_off_at(double r_off_ref_ohm, double temperature_k, double reference_k, double doubling_k);

struct OffLeakageNetwork {
    int width = 0, height = 0;
    double r_off_ohm = std::numeric_limits<double>::infinity();  // every open switch (Ω)
    double c_a_f = 20e-15;                                       // every node (F)
    cv::Mat_<double> c_a_plane;                                  // optional per-node C_a (F); empty = uniform
    SwitchConductances g_plane;                                  // optional per-switch G (S); empty = uniform 1/R_off
};

// One stretch with GL_EN low and constant gain.  On-time counts only during
// the first window_s of it (the frame's counting window, see kernels).
struct LeakageStretch {
    double duration_s = 0;
    double gain = 1.0;
    double window_s = std::numeric_limits<double>::infinity();
};

// What the per-pixel pass needs besides the planes it advances.
struct LeakageInputs {
    const cv::Mat_<double>* slew_v_per_s = nullptr;  // a_i at gain 1 (V/s), H×W
    const cv::Mat_<double>* vth_v = nullptr;         // optional per-pixel threshold (V)
    double vth_uniform_v = 0.75;
    double hysteresis_v = 0;
    double va_floor_v = 0;
    bool force_on = false;
};

// Planes advanced in place (H×W).  tint_s and q_error_s are optional.
struct LeakagePlanes {
    cv::Mat_<double>* va_v = nullptr;
    cv::Mat_<std::uint8_t>* on = nullptr;
    cv::Mat_<double>* q_s = nullptr;        // += gain · on-time
    cv::Mat_<double>* tint_s = nullptr;     // += on-time
    cv::Mat_<double>* q_error_s = nullptr;  // += bound of |Δq| (gain-weighted on-time error)
};

struct LeakageReport {
    int substeps = 0;
    double va_bound_v = 0;        // the largest per-node bound of the Va error at the end (V)
    double max_q_error_s = 0;     // largest per-node bound of the gain-weighted on-time error
    double clipped_charge_c = 0;  // charge lost at the rail (C, ≥ 0)
    double photo_charge_c = 0;    // charge removed by the photocurrents (C, ≥ 0)
};

// One sub-step of a watched node (OffLeakageSolver::set_watched): the clipped
// ramp the planes followed, Va(t) = max(v0 − σ·t, VL_a) for σ > 0 and
// v0 − σ·t otherwise, t in [0, h], with the buffer decided on it exactly as
// the planes' (docs/models/switch_off_leakage.md, section 4).
struct WatchedStep {
    int stretch = 0;            // index into advance()'s stretches
    double t_s = 0;             // start, from the start of that stretch (s)
    double h_s = 0;             // length (s)
    double gain = 1;            // illumination gain
    double window_s = 0;        // on-time counts within [0, window_s) of the sub-step (s)
    double v0_v = 0;            // Va at the start (V)
    double sigma_v_per_s = 0;   // slew σ (V/s): g·a − leakage inflow
    double v1_v = 0, q1_s = 0;  // Va (V) and q (s) at the end
    bool on1 = true;            // buffer at the end
};

// How advance() starts from the per-node Va bound of the previous call.
enum class BoundStart {
    max,            // Va may have been mixed in any way (a pulse through R_on): the largest bound, everywhere
    weighted_mean,  // every node was set to one common value, the C-weighted mean of Va (an ideal pulse)
};

struct OffLeakageOptions {
    // Largest sub-step as a fraction of 1/κ (κ = max_i Σ_j G_ij/C_i: the
    // fastest node's leakage rate, 4/(R_off·C_a) for a uniform grid).
    double max_step_rel = 0.05;
    // Once a sub-step starts with the whole grid at the rail (no current in
    // the network), the rest of the stretch takes a one-pass shortcut with
    // the same results bit for bit;
    // false forces the general path (tests compare the two).
    bool rail_shortcut = true;
};

class OffLeakageSolver {
public:
    explicit OffLeakageSolver(OffLeakageNetwork net, OffLeakageOptions opt = {});
    // Not copyable: a copy would share its cv::Mat bound and workspace
    // planes with the original (cv::Mat copies are shallow).  Carry is the
    // deep copy of what outlives a call.
    OffLeakageSolver(const OffLeakageSolver&) = delete;
    OffLeakageSolver& operator=(const OffLeakageSolver&) = delete;
    OffLeakageSolver(OffLeakageSolver&&) = default;
    OffLeakageSolver& operator=(OffLeakageSolver&&) = default;

    // Advances the planes over consecutive stretches (GL_EN low throughout).
    // The Va error bound carries over between calls until reset_bound(), as
    // `start` says.
    LeakageReport advance(const LeakagePlanes& planes, const LeakageInputs& in,
                          const std::vector<LeakageStretch>& stretches, BoundStart start = BoundStart::max);
    void reset_bound()
    {
        e_bound_v_ = 0;
        e_uniform_ = true;
    }
    // Watched nodes ((x, y) on the grid, e.g. probes): every advance() records
    // each one's sub-steps, in order (watched_steps()[k] for nodes[k]).
    void set_watched(std::vector<cv::Point> nodes)
    {
        watched_ = std::move(nodes);
        watched_steps_.assign(watched_.size(), {});
    }
    const std::vector<std::vector<WatchedStep>>& watched_steps() const { return watched_steps_; }
    // What advance() carries between calls (the Va bound, the on-time
    // ambiguity flags), to undo a speculative advance.
    struct Carry {
        double e_bound_v = 0;
        bool e_uniform = true;
        cv::Mat_<double> e_plane;  // when not uniform
        cv::Mat_<std::uint8_t> ambiguous;
    };
    Carry carry() const
    {
        return {e_bound_v_, e_uniform_, e_uniform_ ? cv::Mat_<double>() : e_.clone(), ambiguous_.clone()};
    }
    void restore(const Carry& c)
    {
        e_bound_v_ = c.e_bound_v;
        e_uniform_ = c.e_uniform;
        if (!e_uniform_) e_ = c.e_plane.clone();
        ambiguous_ = c.ambiguous.clone();
    }
    double va_bound_v() const { return e_bound_v_; }  // the largest per-node bound (V)
    // Node (x, y)'s Va error bound (V).
    double va_bound_at(int x, int y) const { return e_uniform_ ? e_bound_v_ : e_(y, x); }

    bool coupled() const { return kappa_ > 0; }
    double kappa_per_s() const { return kappa_; }  // κ (1/s)
    double substep_s() const { return h_max_s_; }  // largest sub-step (s), inf when uncoupled
    double r_off_ohm() const { return net_.r_off_ohm; }
    int width() const { return net_.width; }
    int height() const { return net_.height; }

private:
    struct Sub {
        double h, gain, win;
        int stretch;  // index of its stretch
        double t;     // start, from the stretch start (s)
    };
    void substep(const LeakagePlanes& P, const LeakageInputs& in, const Sub& s, LeakageReport& rep);
    template <class Body>
    void for_blocks(Body body) const;
    // Row y of Σ_j G_ij (v_j − v_i) / C_i (V/s) into o (W values).
    void inflow_row(const cv::Mat_<double>& v, int y, double* o) const;
    // The same from the rows above (nullptr on the first row), at and below (nullptr on the last).
    void inflow_row(const double* up, const double* r, const double* dn, int y, double* o) const;
    // Row of r_i + Σ_{j∈N(i)} r_j (the up and down rows nullptr where absent) into o.
    void neighbour_sum_row(const double* up, const double* r, const double* dn, double* o) const;
    // Every node bit for bit at VL_a, falling (g·a_i > 0), buffer off.
    bool grid_at_rail(const LeakagePlanes& P, const LeakageInputs& in, double gain);
    // The per-node bound made uniform: its maximum, or its C-weighted mean.
    void uniform_bound(bool weighted_mean);
    // The rest of a stretch (subs) with the grid at the rail, in one pass.
    void rail_substeps(const LeakagePlanes& P, const LeakageInputs& in, const std::vector<Sub>& subs,
                       LeakageReport& rep);
    void uncoupled(const LeakagePlanes& P, const LeakageInputs& in, const Sub& s, LeakageReport& rep);
    double g_right(int y, int x) const;  // between (x,y) and (x+1,y)
    double g_down(int y, int x) const;   // between (x,y) and (x,y+1)
    double c_at(int y, int x) const { return net_.c_a_plane.empty() ? net_.c_a_f : net_.c_a_plane(y, x); }

    OffLeakageNetwork net_;
    OffLeakageOptions opt_;
    double g_uniform_ = 0;  // 1/R_off (S)
    double kappa_ = 0;
    double h_max_s_ = std::numeric_limits<double>::infinity();
    double e_bound_v_ = 0;         // the uniform bound, else the largest of e_ (V)
    bool e_uniform_ = true;        // every node's bound is e_bound_v_ (e_ unused)
    cv::Mat_<double> e_, e_next_;  // per-node Va error bound (V), and the next sub-step's
    cv::Mat_<double> kappa_i_;     // Σ_j G_ij / C_i per node (1/s)
    bool uniform_ = true;          // uniform G and C_a: the vectorised stencil
    cv::Mat_<double> v1_, d_, wstar_, wbar_, u_, iu_, q_, sig_, rsup_;
    struct Part {
        double photo = 0, clipped = 0, r_max = 0, local_max = 0, e_max = 0;
    };
    std::vector<Part> part_;             // per row block
    std::vector<double> halo_;           // per row block: W̄* of the rows above and below it, and a scratch row
    std::vector<double> c_row_;          // a row of the uniform C_a (F)
    std::vector<std::uint8_t> fast_;     // per row block: the corrector's common-case flags of a row
    std::vector<double> rail_row_;       // a row of VL_a (grid_at_rail)
    std::vector<std::uint8_t> off_row_;  // a row of buffers off (grid_at_rail)
    std::vector<Sub> rail_subs_;         // rail_substeps' sub-steps
    // Per rail sub-step: δ = e0 + (Q_i + loc2) + third with Q_i = loc2 = 0 (V), the
    // window and the forced on-time (s).
    struct RailStep {
        double delta, win, ton;
    };
    std::vector<RailStep> rail_steps_;
    cv::Mat_<std::uint8_t> ambiguous_;
    std::vector<cv::Point> watched_;
    std::vector<std::vector<WatchedStep>> watched_steps_;
};

}  // namespace sehdr::rc
