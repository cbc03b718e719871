// The project's one random-number generator: counter-based, and its one normal sampler.
//
// Every value is a pure function of its counter (seed, stream, frame, index, draw): no
// generator state is carried from pixel to pixel or frame to frame, so planes are
// bit-identical for any thread count or fill order, a fixed pattern (no frame in its key) is
// the same in every frame, and temporal noise (frame in the key) differs from frame to frame.
// Only integer mixing (the SplitMix64 finaliser, Steele, Lea, Flood 2014: bijective, full
// avalanche) and IEEE arithmetic plus std::log / std::sqrt / std::cos are used;
// std::normal_distribution and std::poisson_distribution are avoided on purpose (their
// algorithms are implementation-defined, so one seed would give other planes with another
// standard library). std::log / std::cos are identical wherever the C library rounds them the
// same way (glibc on x86-64 and aarch64 does).
//
// Users: the noise and mismatch planes (models/noise), the switch-network mismatch and charge
// injection (models/rc), and the procedural scenes (stimuli/noise). Each keeps the key
// schedule it was written with, so every existing plane is reproduced bit for bit:
//   CounterRng::keyed(seed, stream)             rc mismatch, charge injection, scenes
//   CounterRng::per_frame(seed, stream, frame)  noise and mismatch model
// The two schedules never collide in practice (different key derivations of a 64-bit space).
#pragma once

#include <cmath>
#include <cstdint>

namespace sehdr::rng {

// SplitMix64 finaliser.
constexpr std::uint64_t mix64(std::uint64_t z)
{
    z += 0x9E3779B97F4A7C15ull;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

// 53 random bits to [0, 1): exact, no rounding.
constexpr double to_unit(std::uint64_t h) { return static_cast<double>(h >> 11) * (1.0 / 9007199254740992.0); }
// 53 random bits to (0, 1]: never 0 (safe for log()). Meant as the open interval, but the top
// value (2^53 - 1/2) * 2^-53 rounds to 1.0, so one draw in 2^53 is exactly 1 (harmless for every
// use here: log(1) = 0; kept so that existing planes stay bit-identical).
constexpr double to_unit_open(std::uint64_t h)
{
    return (static_cast<double>(h >> 11) + 0.5) * (1.0 / 9007199254740992.0);
}

// The normal sampler: Box-Muller, cosine branch, from two independent uniforms, u1 in (0, 1].
inline double box_muller(double u1, double u2)
{
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586476925 * u2);
}

// Streams: one per effect, so effects may share a seed and still draw independent numbers.
// One list for the whole project, so no two effects can pick the same stream by accident.
enum class Stream : std::uint64_t {
    // noise and mismatch model (per_frame schedule)
    prnu = 0x70726E75,
    ratio = 0x726174696F,
    vth = 0x767468,
    dark_px = 0x6461726B5F7078,
    dark_a = 0x6461726B5F61,
    hot_px = 0x686F745F7078,
    hot_a = 0x686F745F61,
    hot_px_sel = 0x686F745F70785F73,
    hot_a_sel = 0x686F745F615F73,
    rst_va = 0x7273745F7661,
    rst_vpx = 0x7273745F767078,
    pulse_va = 0x70756C73655F7661,  // mixed with the pulse number: one stream per pulse
    va_shot = 0x76615F73686F74,
    shot_px = 0x73686F745F7078,
    read = 0x72656164,
    // switch network (keyed schedule)
    c_a = 0x63615F6D69736D61ull,           // per-node capacitance mismatch
    r_on_right = 0x726F6E5F72696768ull,    // horizontal switches (x,y)-(x+1,y)
    r_on_down = 0x726F6E5F646F776Eull,     // vertical switches (x,y)-(x,y+1)
    inject_right = 0x696E6A5F72696768ull,  // charge injection, horizontal switches
    inject_down = 0x696E6A5F646F776Eull,   // charge injection, vertical switches
};
constexpr std::uint64_t id(Stream s) { return static_cast<std::uint64_t>(s); }

// ln(n!) without std::lgamma (which writes the global signgam: not thread-safe): exact sums
// below 32, Stirling's series above (error < 1e-16 relative).
inline double log_factorial(double n)
{
    if (n < 32) {
        double s = 0;
        for (int i = 2; i <= static_cast<int>(n); ++i) s += std::log(static_cast<double>(i));
        return s;
    }
    const double x = n + 1.0, ix = 1.0 / x, ix2 = ix * ix;
    return (x - 0.5) * std::log(x) - x + 0.91893853320467274178 +
           ix * (1.0 / 12 - ix2 * (1.0 / 360 - ix2 * (1.0 / 1260 - ix2 / 1680)));
}

// One independent random sequence: key fixed, then 64 random bits per (index, draw).
class CounterRng {
public:
    // Key from (seed, stream): the fixed patterns of the switch network and the scenes.
    static constexpr CounterRng keyed(std::uint64_t seed, std::uint64_t stream)
    {
        return CounterRng(mix64(seed ^ mix64(stream)), 1);
    }
    static constexpr CounterRng keyed(std::uint64_t seed, Stream s) { return keyed(seed, id(s)); }
    // Key from (seed, stream, frame), draws scrambled by an odd multiplier: the noise model
    // (fixed patterns use frame 0, temporal noise the frame number).
    static constexpr CounterRng per_frame(std::uint64_t seed, std::uint64_t stream, std::uint64_t frame = 0)
    {
        return CounterRng(mix64(mix64(mix64(seed) ^ stream) ^ mix64(frame + 0x5851F42D4C957F2Dull)),
                          0xD1B54A32D192ED03ull);
    }
    static constexpr CounterRng per_frame(std::uint64_t seed, Stream s, std::uint64_t frame = 0)
    {
        return per_frame(seed, id(s), frame);
    }

    // 64 random bits of (index, draw).
    constexpr std::uint64_t bits(std::uint64_t index, std::uint64_t draw) const
    {
        return mix64(mix64(key_ ^ index) ^ (draw * draw_mul_));
    }
    // Uniform in (0, 1] (see to_unit_open).
    constexpr double uniform(std::uint64_t index, std::uint64_t draw) const { return to_unit_open(bits(index, draw)); }
    // Standard normal of (index, draw): box_muller on draws 2 draw and 2 draw + 1.
    double normal(std::uint64_t index, std::uint64_t draw = 0) const
    {
        return box_muller(uniform(index, 2 * draw), uniform(index, 2 * draw + 1));
    }
    // Poisson variate of mean `mu` (exact): inversion by sequential search for mu < 10,
    // Hörmann's PTRS transformed rejection (1993) above. Attempt k uses draws 2k, 2k+1.
    double poisson(std::uint64_t index, double mu) const;

private:
    constexpr CounterRng(std::uint64_t key, std::uint64_t draw_mul) : key_(key), draw_mul_(draw_mul) {}
    std::uint64_t key_;
    std::uint64_t draw_mul_;
};

inline double CounterRng::poisson(std::uint64_t index, double mu) const
{
    if (!(mu > 0.0)) return 0.0;
    if (mu < 10.0) {
        // Inversion: P(0) = e^-mu, P(k) = P(k-1) mu / k.
        const double u = uniform(index, 0);
        double p = std::exp(-mu), cdf = p;
        double k = 0;
        while (u > cdf && k < 1000) {
            k += 1;
            p *= mu / k;
            cdf += p;
        }
        return k;
    }
    // PTRS (W. Hörmann, "The transformed rejection method for generating Poisson random
    // variables", Insurance: Mathematics and Economics 12, 1993).
    const double slam = std::sqrt(mu), loglam = std::log(mu);
    const double b = 0.931 + 2.53 * slam;
    const double a = -0.059 + 0.02483 * b;
    const double invalpha = 1.1239 + 1.1328 / (b - 3.4);
    const double vr = 0.9277 - 3.6224 / (b - 2.0);
    for (std::uint64_t k = 0;; ++k) {
        const double u = uniform(index, 2 * k) - 0.5;
        const double v = uniform(index, 2 * k + 1);
        const double us = 0.5 - std::fabs(u);
        const double n = std::floor((2.0 * a / us + b) * u + mu + 0.43);
        if (us >= 0.07 && v <= vr) return n;
        if (n < 0 || (us < 0.013 && v > us)) continue;
        if (std::log(v) + std::log(invalpha) - std::log(a / (us * us) + b) <= -mu + n * loglam - log_factorial(n))
            return n;
    }
}

}  // namespace sehdr::rng
