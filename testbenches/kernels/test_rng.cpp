// The project's counter-based generator and normal sampler (models/kernels/rng.hpp):
// determinism (pinned values: any change of arithmetic changes every noise, mismatch and
// scene plane, so it must be deliberate), distribution (moments, a Kolmogorov-Smirnov test
// against the normal CDF), and independence of streams, indices, draws and frames.
#include "kernels/rng.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <vector>

using namespace sehdr::rng;

namespace {

constexpr int kN = 200000;

struct Moments {
    double mean = 0, var = 0, skew = 0, kurt = 0;
};

template <class F>
Moments moments(F f, int n = kN)
{
    std::vector<double> v(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) v[static_cast<std::size_t>(i)] = f(static_cast<std::uint64_t>(i));
    Moments m;
    for (double x : v) m.mean += x;
    m.mean /= n;
    for (double x : v) {
        const double d = x - m.mean, d2 = d * d;
        m.var += d2;
        m.skew += d2 * d;
        m.kurt += d2 * d2;
    }
    m.var /= n;
    m.skew = m.skew / n / std::pow(m.var, 1.5);
    m.kurt = m.kurt / n / (m.var * m.var);
    return m;
}

// Sample correlation of f and g over the same indices.
template <class F, class G>
double correlation(F f, G g, int n = kN)
{
    double sf = 0, sg = 0, sff = 0, sgg = 0, sfg = 0;
    for (int i = 0; i < n; ++i) {
        const double a = f(static_cast<std::uint64_t>(i)), b = g(static_cast<std::uint64_t>(i));
        sf += a;
        sg += b;
        sff += a * a;
        sgg += b * b;
        sfg += a * b;
    }
    const double cov = sfg / n - (sf / n) * (sg / n);
    return cov / std::sqrt((sff / n - (sf / n) * (sf / n)) * (sgg / n - (sg / n) * (sg / n)));
}

// Kolmogorov-Smirnov distance of the sample to the standard normal CDF.
template <class F>
double ks_normal(F f, int n = kN)
{
    std::vector<double> v(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) v[static_cast<std::size_t>(i)] = f(static_cast<std::uint64_t>(i));
    std::sort(v.begin(), v.end());
    double d = 0;
    for (int i = 0; i < n; ++i) {
        const double cdf = 0.5 * std::erfc(-v[static_cast<std::size_t>(i)] / std::sqrt(2.0));
        d = std::max({d, std::fabs(cdf - static_cast<double>(i) / n), std::fabs(cdf - static_cast<double>(i + 1) / n)});
    }
    return d;
}

// 5 sigma bounds of the estimators for n independent samples (kurtosis 3 for the normal).
const double kMeanTol = 5.0 / std::sqrt(double(kN));
const double kCorrTol = 5.0 / std::sqrt(double(kN));
// KS critical value at p = 1e-4: 1.95 / sqrt(n).
const double kKsTol = 1.95 / std::sqrt(double(kN));

}  // namespace

TEST_CASE("rng: mix64 is the SplitMix64 finaliser and both key schedules give their pinned values", "[kernels][rng]")
{
    // SplitMix64's first output for state 0 (Steele, Lea, Flood 2014; Vigna's reference code).
    STATIC_REQUIRE(mix64(0) == 0xE220A8397B1DCDAFull);
    // Values of the arithmetic every noise, mismatch and scene plane is built from: a change
    // here changes every seeded output of the project.
    constexpr auto k = CounterRng::keyed(42, Stream::c_a);
    constexpr auto f = CounterRng::per_frame(7, Stream::prnu, 3);
    STATIC_REQUIRE(k.bits(5, 1) == 0xA2A475BDBA2CB566ull);
    STATIC_REQUIRE(f.bits(5, 1) == 0xCD0039BBD6328A8Full);
    CHECK(k.normal(5) == -1.8947292927880997);
    CHECK(f.normal(5, 2) == -1.0667335823578161);
    CHECK(f.poisson(9, 3.5) == 3.0);
    CHECK(f.poisson(9, 1e4) == 10003.0);
}

TEST_CASE("rng: a value is a pure function of its counter, whatever the evaluation order", "[kernels][rng]")
{
    const auto a = CounterRng::per_frame(11, Stream::read, 4);
    std::vector<double> forward, backward(1000);
    for (std::uint64_t i = 0; i < 1000; ++i) forward.push_back(a.normal(i, i % 3));
    for (std::uint64_t i = 1000; i-- > 0;) backward[i] = CounterRng::per_frame(11, Stream::read, 4).normal(i, i % 3);
    CHECK(forward == backward);
    CHECK(CounterRng::keyed(3, Stream::r_on_down).uniform(77, 1) ==
          CounterRng::keyed(3, Stream::r_on_down).uniform(77, 1));
}

TEST_CASE("rng: uniforms lie in [0, 1) and (0, 1] with mean 1/2 and variance 1/12", "[kernels][rng]")
{
    CHECK(to_unit(0) == 0.0);
    CHECK(to_unit(~0ull) < 1.0);
    CHECK(to_unit_open(0) > 0.0);
    // Only the top 53-bit value rounds up to 1 (documented in rng.hpp): never 0, so log() is safe.
    CHECK(to_unit_open(~0ull) == 1.0);
    CHECK(to_unit_open(~0ull - (1ull << 11)) < 1.0);
    for (const auto& g : {CounterRng::keyed(1, Stream::inject_right), CounterRng::per_frame(1, Stream::shot_px, 2)}) {
        const Moments m = moments([&](std::uint64_t i) { return g.uniform(i, 0); });
        CHECK(std::fabs(m.mean - 0.5) < kMeanTol * std::sqrt(1.0 / 12));
        CHECK(m.var == Approx(1.0 / 12).epsilon(0.01));
    }
}

TEST_CASE("rng: normal variates have mean 0, variance 1, no skew, kurtosis 3 and pass a KS test", "[kernels][rng]")
{
    for (const auto& g : {CounterRng::keyed(9, Stream::c_a), CounterRng::per_frame(9, Stream::rst_va, 5)}) {
        const auto z = [&](std::uint64_t i) { return g.normal(i); };
        const Moments m = moments(z);
        CHECK(std::fabs(m.mean) < kMeanTol);
        CHECK(m.var == Approx(1.0).epsilon(5 * std::sqrt(2.0 / kN)));
        CHECK(std::fabs(m.skew) < 5 * std::sqrt(6.0 / kN));
        CHECK(std::fabs(m.kurt - 3.0) < 5 * std::sqrt(24.0 / kN));
        CHECK(ks_normal(z) < kKsTol);
    }
    // box_muller itself: the cosine branch of the transform.
    CHECK(box_muller(std::exp(-0.5), 0.0) == Approx(1.0));
    CHECK(box_muller(std::exp(-2.0), 0.5) == Approx(-2.0));
}

TEST_CASE("rng: streams, neighbouring indices, draws and frames are uncorrelated", "[kernels][rng]")
{
    const auto a = CounterRng::per_frame(5, Stream::prnu), b = CounterRng::per_frame(5, Stream::ratio);
    const auto c = CounterRng::keyed(5, Stream::r_on_right), d = CounterRng::keyed(5, Stream::r_on_down);
    const auto f1 = CounterRng::per_frame(5, Stream::read, 1), f2 = CounterRng::per_frame(5, Stream::read, 2);
    // Same seed, different streams (and the two schedules against each other).
    CHECK(std::fabs(correlation([&](auto i) { return a.normal(i); }, [&](auto i) { return b.normal(i); })) < kCorrTol);
    CHECK(std::fabs(correlation([&](auto i) { return c.normal(i); }, [&](auto i) { return d.normal(i); })) < kCorrTol);
    CHECK(std::fabs(correlation([&](auto i) { return a.normal(i); }, [&](auto i) { return c.normal(i); })) < kCorrTol);
    // Neighbouring pixels (index i and i + 1), successive draws of one index, successive frames.
    CHECK(std::fabs(correlation([&](auto i) { return a.normal(i); }, [&](auto i) { return a.normal(i + 1); })) <
          kCorrTol);
    CHECK(std::fabs(correlation([&](auto i) { return a.normal(i, 0); }, [&](auto i) { return a.normal(i, 1); })) <
          kCorrTol);
    CHECK(std::fabs(correlation([&](auto i) { return f1.normal(i); }, [&](auto i) { return f2.normal(i); })) <
          kCorrTol);
    // Seeds next to each other.
    const auto s1 = CounterRng::keyed(100, Stream::c_a), s2 = CounterRng::keyed(101, Stream::c_a);
    CHECK(std::fabs(correlation([&](auto i) { return s1.normal(i); }, [&](auto i) { return s2.normal(i); })) <
          kCorrTol);
    // The two uniforms feeding one normal: u(2k) and u(2k + 1).
    CHECK(std::fabs(correlation([&](auto i) { return a.uniform(i, 0); }, [&](auto i) { return a.uniform(i, 1); })) <
          kCorrTol);
}

TEST_CASE("rng: Poisson variates are whole numbers with mean and variance mu on both branches", "[kernels][rng]")
{
    const auto g = CounterRng::per_frame(3, Stream::shot_px, 1);
    for (double mu : {0.7, 6.5, 42.0, 1.9e5}) {
        INFO("mu " << mu);
        const Moments m = moments([&](std::uint64_t i) { return g.poisson(i, mu); }, 100000);
        CHECK(std::fabs(m.mean - mu) < 5 * std::sqrt(mu / 100000));
        // Relative spread of the sample variance: sqrt((2 + 1/mu) / n) (Poisson excess kurtosis 1/mu).
        CHECK(m.var == Approx(mu).epsilon(5 * std::sqrt((2.0 + 1.0 / mu) / 100000)));
        CHECK(g.poisson(17, mu) == std::floor(g.poisson(17, mu)));
    }
    CHECK(g.poisson(1, 0.0) == 0.0);
    CHECK(g.poisson(1, -1.0) == 0.0);
    // log_factorial: exact sum below 32, Stirling above; continuous at the switch.
    CHECK(log_factorial(5) == Approx(std::log(120.0)));
    CHECK(log_factorial(32) == Approx(std::lgamma(33.0)).epsilon(1e-15));
    CHECK(log_factorial(1000) == Approx(std::lgamma(1001.0)).epsilon(1e-15));
}
