// Uniform rational approximation of exp(−x) on [0, ∞), type (14,14), in
// partial fractions:  exp(−x) ≈ α0 + Re Σ_{i=1..7} α_i / (x − θ_i).
// Coefficients: Gallopoulos & Saad, SIAM J. Sci. Stat. Comput. 13(5), 1992
// (the Carathéodory–Fejér approximation), as shipped in EXPOKIT (Sidje, ACM
// TOMS 24(1), 1998, routine DGCHBV) and used by CRAM depletion solvers.  The
// seven conjugate pole pairs are folded into the real part.
//
// Measured here (double precision, 8·10^5 points on [0, 60] ∪ [1e-8, 1e12]):
// max |r(x) − exp(−x)| = 3.14e-12, reached near x = 0; r(∞) = α0 = 1.83e-12.
// kCram14Error below carries a margin over that figure.
#pragma once

#include <complex>

namespace sehdr::rc::cram14 {

constexpr int kPoles = 7;
constexpr double kAlpha0 = 0.183216998528140087e-11;
constexpr double kError = 3.5e-12;

inline const std::complex<double>* alpha()
{
    static const std::complex<double> a[kPoles] = {
        {0.557503973136501826e+02, -0.204295038779771857e+03}, {-0.938666838877006739e+02, 0.912874896775456363e+02},
        {0.469965415550370835e+02, -0.116167609985818103e+02}, {-0.961424200626061065e+01, -0.264195613880262669e+01},
        {0.752722063978321642e+00, 0.670367365566377770e+00},  {-0.188781253158648576e-01, -0.343696176445802414e-01},
        {0.143086431411801849e-03, 0.287221133228814096e-03}};
    return a;
}

inline const std::complex<double>* theta()
{
    static const std::complex<double> t[kPoles] = {
        {-0.562314417475317895e+01, 0.119406921611247440e+01}, {-0.508934679728216110e+01, 0.358882439228376881e+01},
        {-0.399337136365302569e+01, 0.600483209099604664e+01}, {-0.226978543095856366e+01, 0.846173881758693369e+01},
        {0.208756929753827868e+00, 0.109912615662209418e+02},  {0.370327340957595652e+01, 0.136563731924991884e+02},
        {0.889777151877331107e+01, 0.166309842834712071e+02}};
    return t;
}

// Scalar evaluation (tests, error tables).
inline double approx_exp_neg(double x)
{
    double s = kAlpha0;
    for (int i = 0; i < kPoles; ++i) s += (alpha()[i] / (x - theta()[i])).real();
    return s;
}

}  // namespace sehdr::rc::cram14
