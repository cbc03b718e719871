#include "stimuli/noise.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace sehdr::stimuli::noise {

double normal(std::uint64_t seed, std::uint64_t layer, std::int64_t a, std::int64_t b)
{
    const std::uint64_t h = hash(seed, layer, static_cast<std::uint64_t>(a), static_cast<std::uint64_t>(b));
    // One hash per variate: u1 in (0, 1] from it (log(0) never happens), u2 from it re-mixed.
    return rng::box_muller(1.0 - to_unit(h), to_unit(mix64(h)));
}

namespace {
inline double quintic(double t) { return t * t * t * (t * (t * 6.0 - 15.0) + 10.0); }
inline double lattice(std::uint64_t seed, std::uint64_t layer, std::int64_t i, std::int64_t j)
{
    return 2.0 * uniform(seed, layer, i, j) - 1.0;
}

// The corners of the lattice cell a layer evaluated last, per thread.  Pixels
// along a row mostly stay in one cell of the coarser octaves, so most calls
// reuse the corners instead of hashing them again.  The corners are a pure
// function of (seed, layer, cell), so the values are the same either way; a
// slot shared by two layers only costs a recomputation.
struct Cell {
    std::uint64_t seed = 0, layer = 0;
    std::int64_t ix = 0, iy = 0;
    double v00 = 0, v10 = 0, v01 = 0, v11 = 0;
    bool valid = false;
};
constexpr int kCellSlotBits = 9;
thread_local Cell cells[1 << kCellSlotBits];

const Cell& corners(std::uint64_t seed, std::uint64_t layer, std::int64_t ix, std::int64_t iy)
{
    Cell& c = cells[(layer * 0x9E3779B97F4A7C15ull) >> (64 - kCellSlotBits)];
    if (!(c.valid && c.ix == ix && c.iy == iy && c.layer == layer && c.seed == seed)) {
        c.v00 = lattice(seed, layer, ix, iy);
        c.v10 = lattice(seed, layer, ix + 1, iy);
        c.v01 = lattice(seed, layer, ix, iy + 1);
        c.v11 = lattice(seed, layer, ix + 1, iy + 1);
        c.seed = seed, c.layer = layer, c.ix = ix, c.iy = iy, c.valid = true;
    }
    return c;
}
}  // namespace

double value_noise(std::uint64_t seed, std::uint64_t layer, double x, double y)
{
    const double fx = std::floor(x), fy = std::floor(y);
    const auto ix = static_cast<std::int64_t>(fx), iy = static_cast<std::int64_t>(fy);
    const double tx = quintic(x - fx), ty = quintic(y - fy);
    const Cell& c = corners(seed, layer, ix, iy);
    const double v00 = c.v00, v10 = c.v10, v01 = c.v01, v11 = c.v11;
    const double a = v00 + (v10 - v00) * tx;
    const double b = v01 + (v11 - v01) * tx;
    return a + (b - a) * ty;
}

double fbm(std::uint64_t seed, std::uint64_t layer, double x, double y, int octaves)
{
    double sum = 0.0, amp = 1.0, norm = 0.0, f = 1.0;
    for (int o = 0; o < octaves; ++o) {
        // A different layer per octave decorrelates the octaves' lattices.
        sum += amp * value_noise(seed, layer * 64u + static_cast<std::uint64_t>(o), x * f, y * f);
        norm += amp;
        amp *= 0.5;
        f *= 2.0;
    }
    return norm > 0.0 ? sum / norm : 0.0;
}

int octaves_for(double base_per_px, int max_octaves)
{
    int n = 1;
    double f = base_per_px;
    while (n < max_octaves && f * 2.0 <= 0.5) {
        f *= 2.0;
        ++n;
    }
    return n;
}

namespace {
// Reflect index into [0, n) (edge sample repeated: "symmetric" boundary).
inline int reflect(int i, int n)
{
    if (n == 1) return 0;
    const int p = 2 * n;
    i %= p;
    if (i < 0) i += p;
    return i < n ? i : p - 1 - i;
}

std::vector<double> kernel(double sigma)
{
    const int r = std::max(1, static_cast<int>(std::ceil(3.0 * sigma)));
    std::vector<double> k(2 * r + 1);
    double s = 0.0;
    for (int i = -r; i <= r; ++i) s += (k[i + r] = std::exp(-0.5 * (i * i) / (sigma * sigma)));
    for (double& v : k) v /= s;
    return k;
}
}  // namespace

void gaussian_blur(cv::Mat_<double>& plane, double sigma_px)
{
    if (sigma_px <= 0.0 || plane.empty()) return;
    const auto k = kernel(sigma_px);
    const int r = static_cast<int>(k.size() / 2);
    const int W = plane.cols, H = plane.rows;
    // Horizontal pass through a reflect-padded copy of each row; vertical pass
    // row by row (contiguous).  Each output sums its taps in the same fixed
    // order (-r..r), so the result does not depend on the loop structure.
    cv::Mat_<double> tmp(H, W);
    std::vector<double> padded(W + 2 * r);
    for (int y = 0; y < H; ++y) {
        const double* src = plane[y];
        for (int i = -r; i < W + r; ++i) padded[i + r] = src[reflect(i, W)];
        double* dst = tmp[y];
        for (int x = 0; x < W; ++x) {
            double acc = 0.0;
            for (int i = 0; i <= 2 * r; ++i) acc += k[i] * padded[x + i];
            dst[x] = acc;
        }
    }
    for (int y = 0; y < H; ++y) {
        double* dst = plane[y];
        std::fill(dst, dst + W, 0.0);
        for (int i = -r; i <= r; ++i) {
            const double* src = tmp[reflect(y + i, H)];
            const double w = k[i + r];
            for (int x = 0; x < W; ++x) dst[x] += w * src[x];
        }
    }
}

cv::Mat_<double> gaussian_field(int width, int height, std::uint64_t seed, std::uint64_t layer, double corr_px)
{
    cv::Mat_<double> g(height, width);
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) g(y, x) = normal(seed, layer, x, y);
    gaussian_blur(g, corr_px);
    // Standardise with a fixed-order sum (cv::meanStdDev may vectorise differently).
    const double n = static_cast<double>(g.total());
    double s = 0.0;
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) s += g(y, x);
    const double mean = s / n;
    double ss = 0.0;
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) ss += (g(y, x) - mean) * (g(y, x) - mean);
    const double sd = std::sqrt(ss / n);
    const double inv = sd > 0.0 ? 1.0 / sd : 0.0;
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) g(y, x) = (g(y, x) - mean) * inv;
    return g;
}

}  // namespace sehdr::stimuli::noise
