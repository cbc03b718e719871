// GL_EN charge injection and clock feedthrough at switch opening.
//
// When a MOS switch turns off, its channel charge (W·L·C_ox·(V_GS − V_t)) and
// the gate-overlap feedthrough (C_ov·ΔV_gate) leave through both terminals;
// with equal node capacitances on both sides the split is even (Wegmann,
// Vittoz, Rahali, IEEE JSSC 22(6), 1987).  Node i therefore receives
// q_e from every switch e touching it, and
//     ΔV_i = Σ_{e ∋ i} q_e / C_a,i,      q_e = q + σ·n_e  (n_e ~ N(0,1), seeded)
// An interior node touches 4 switches, an edge node 3 and a corner node 2:
// the deterministic part is a border pattern in the ratio 4 : 3 : 2.  The
// random part is drawn once per switch and shared by its two nodes (it comes
// from that switch's threshold and oxide mismatch).  The whole charge is left
// on the nodes: the "fast gate edge" limit of Wegmann et al., the worst case;
// a slow edge lets part of the border difference redistribute before the
// switches are fully off.
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>

namespace sehdr::rc {

struct ChargeInjectionParams {
    double q_per_switch_c = -0.1e-15;  // charge per switch into each of its nodes (C)
    double sigma_c = 0.0;              // σ of that charge from switch to switch (C)
    std::uint64_t seed = 11;
};

// Number of switches touching each node (4 interior, 3 edge, 2 corner; fewer
// on 1-wide grids).  CV_32S, H×W.
cv::Mat_<int> switch_count(int width, int height);

// ΔV plane (V) for per-node capacitances c_a_f (F, H×W, all > 0).
cv::Mat_<double> charge_injection_dv(const cv::Mat_<double>& c_a_f, const ChargeInjectionParams& p);
// Same, every node c_a_f.
cv::Mat_<double> charge_injection_dv(int width, int height, double c_a_f, const ChargeInjectionParams& p);

}  // namespace sehdr::rc
