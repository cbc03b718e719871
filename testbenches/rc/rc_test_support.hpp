// Independent references for the RC tests: explicit Euler on the node
// equations and a dense eigen-decomposition of the (mismatched) network.
// Deliberately written from the circuit equations, not from the modal code.
#pragma once

#include <opencv2/core.hpp>

#include <cmath>
#include <functional>
#include <limits>

namespace sehdr::rc::testing {

// Σ_j G_ij (V_i − V_j) with uniform or per-switch conductances (S).
inline cv::Mat_<double> laplacian_current(const cv::Mat_<double>& v, const std::function<double(int, int, int, int)>& g)
{
    cv::Mat_<double> out(v.rows, v.cols, 0.0);
    for (int y = 0; y < v.rows; ++y)
        for (int x = 0; x < v.cols; ++x) {
            const int nb[4][2] = {{x - 1, y}, {x + 1, y}, {x, y - 1}, {x, y + 1}};
            for (const auto& p : nb) {
                if (p[0] < 0 || p[0] >= v.cols || p[1] < 0 || p[1] >= v.rows) continue;
                out(y, x) += g(x, y, p[0], p[1]) * (v(y, x) - v(p[1], p[0]));
            }
        }
    return out;
}

// Explicit Euler for C·dV/dt = −Σ G (V_i − V_j) − C·g·a, optional floor where
// a node at the floor stops discharging (the true rail behaviour).
inline cv::Mat_<double> euler(const cv::Mat_<double>& v_start, const cv::Mat_<double>& c,
                              const std::function<double(int, int, int, int)>& g, const cv::Mat_<double>& slew,
                              double gain, double t, double dt, double floor = -std::numeric_limits<double>::infinity())
{
    cv::Mat_<double> v = v_start.clone();  // a Mat_ copy would share the caller's data
    const int steps = static_cast<int>(std::llround(t / dt));
    dt = t / steps;
    for (int s = 0; s < steps; ++s) {
        const cv::Mat_<double> i = laplacian_current(v, g);
        for (int y = 0; y < v.rows; ++y)
            for (int x = 0; x < v.cols; ++x) {
                double dv = -i(y, x) / c(y, x);
                if (!slew.empty() && v(y, x) > floor) dv -= gain * slew(y, x);
                v(y, x) = std::max(v(y, x) + dt * dv, floor);
            }
    }
    return v;
}

// Exact solution by dense symmetric eigen-decomposition: y = C^½V,
// y' = −M y − g·C^½ a with M = C^-½ K C^-½; per eigenmode closed form.
inline cv::Mat_<double> dense_exact(const cv::Mat_<double>& v0, const cv::Mat_<double>& c,
                                    const std::function<double(int, int, int, int)>& g, const cv::Mat_<double>& slew,
                                    double gain, double t)
{
    const int w = v0.cols, h = v0.rows, n = w * h;
    cv::Mat_<double> m(n, n, 0.0);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const int i = y * w + x;
            const int nb[4][2] = {{x - 1, y}, {x + 1, y}, {x, y - 1}, {x, y + 1}};
            for (const auto& p : nb) {
                if (p[0] < 0 || p[0] >= w || p[1] < 0 || p[1] >= h) continue;
                const int j = p[1] * w + p[0];
                const double gij = g(x, y, p[0], p[1]);
                m(i, i) += gij / c(y, x);
                m(i, j) -= gij / std::sqrt(c(y, x) * c(p[1], p[0]));
            }
        }
    cv::Mat_<double> evals, evecs;  // rows of evecs are eigenvectors
    cv::eigen(m, evals, evecs);
    cv::Mat_<double> y0(n, 1), b(n, 1, 0.0);
    for (int i = 0; i < n; ++i) {
        const double ci = c(i / w, i % w);
        y0(i) = std::sqrt(ci) * v0(i / w, i % w);
        if (!slew.empty()) b(i) = gain * std::sqrt(ci) * slew(i / w, i % w);
    }
    const cv::Mat_<double> yh = evecs * y0, bh = evecs * b;
    cv::Mat_<double> zh(n, 1);
    for (int k = 0; k < n; ++k) {
        const double mu = std::max(evals(k), 0.0);
        if (mu * t < 1e-14)
            zh(k) = yh(k) - bh(k) * t;  // the conserved (mean) mode
        else
            zh(k) = yh(k) * std::exp(-mu * t) + bh(k) * std::expm1(-mu * t) / mu;
    }
    const cv::Mat_<double> yt = evecs.t() * zh;
    cv::Mat_<double> out(h, w);
    for (int i = 0; i < n; ++i) out(i / w, i % w) = yt(i) / std::sqrt(c(i / w, i % w));
    return out;
}

inline double max_abs_diff(const cv::Mat_<double>& a, const cv::Mat_<double>& b)
{
    return cv::norm(a, b, cv::NORM_INF);
}

// Deterministic test planes.
inline cv::Mat_<double> test_field(int w, int h, double lo, double hi, int salt)
{
    cv::Mat_<double> m(h, w);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const double s = std::sin(1.7 * x + 0.9 * y * y + 0.37 * salt) * std::cos(0.45 * x * y + 1.3 * salt);
            m(y, x) = lo + (hi - lo) * 0.5 * (1.0 + s);
        }
    return m;
}

}  // namespace sehdr::rc::testing
