// RC redistribution cost per pulse against one forward+inverse cv::dct pair
// on the same plane, measured in the same run (docs/design.md §8: ≤ 1.5×).
#include "bench_support.hpp"
#include "rc/mismatch_redistributor.hpp"
#include "rc/rc_redistributor.hpp"
#include "rc/redistribution_testbench.hpp"

#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>

namespace {

const double kR = 10e3, kC = 20e-15;

cv::Mat_<double> plane(int w, int h, double lo, double hi, int seed)
{
    cv::Mat_<double> m(h, w);
    cv::RNG rng(seed);
    rng.fill(m, cv::RNG::UNIFORM, lo, hi);
    return m;
}

void BM_dct_pair(benchmark::State& st)
{
    const int w = static_cast<int>(st.range(0)), h = static_cast<int>(st.range(1));
    cv::Mat_<double> a = plane(w, h, 0.0, 1.5, 1), b(h, w);
    for (auto _ : st) {
        cv::dct(a, b);
        cv::dct(b, a, cv::DCT_INVERSE);
        benchmark::DoNotOptimize(a.data);
    }
    st.SetItemsProcessed(st.iterations() * w * h);
}

// One pulse of one slowest time constant (far from the cheap path), with a
// non-uniform photocurrent slew as during a frame (its transform is cached
// after the first pulse of the frame, as in the simulator).
void BM_rc_pulse(benchmark::State& st)
{
    const int w = static_cast<int>(st.range(0)), h = static_cast<int>(st.range(1));
    sehdr::rc::RcRedistributor red(w, h, kR, kC);
    cv::Mat_<double> va = plane(w, h, 0.0, 1.5, 2);
    const cv::Mat_<double> slew = plane(w, h, 0.0, 1e3, 3);
    const double t = red.tau_slow_s();
    red.apply(va, slew, 1.0, t);  // first pulse of the frame: fills the caches
    int cheap = 0;
    for (auto _ : st) {
        red.apply(va, slew, 1.0, t);
        cheap += red.last_pulse_took_cheap_path();
        benchmark::DoNotOptimize(va.data);
    }
    st.counters["cheap_fraction"] = static_cast<double>(cheap) / st.iterations();
    st.SetItemsProcessed(st.iterations() * w * h);
}

// A complete pulse (60 τ): no transform at all.
void BM_rc_pulse_cheap(benchmark::State& st)
{
    const int w = static_cast<int>(st.range(0)), h = static_cast<int>(st.range(1));
    sehdr::rc::RcRedistributor red(w, h, kR, kC);
    const cv::Mat_<double> va0 = plane(w, h, 0.0, 1.5, 2);
    cv::Mat_<double> va = va0.clone();
    const cv::Mat_<double> slew = plane(w, h, 0.0, 1e3, 3);
    const double t = 60.0 * red.tau_slow_s();
    red.apply(va, slew, 1.0, t);
    int cheap = 0;
    for (auto _ : st) {
        red.apply(va, slew, 1.0, t);
        cheap += red.last_pulse_took_cheap_path();
        benchmark::DoNotOptimize(va.data);
    }
    st.counters["cheap_fraction"] = static_cast<double>(cheap) / st.iterations();
}

// Mismatched network (1 % C_a, 5 % R_on): CG + rational exponential.
void BM_rc_mismatch_pulse(benchmark::State& st)
{
    const int w = static_cast<int>(st.range(0)), h = static_cast<int>(st.range(1));
    sehdr::rc::MismatchedRcRedistributor red(sehdr::rc::make_c_a_plane(w, h, kC, 0.01, 1),
                                             sehdr::rc::make_conductances(w, h, kR, 0.05, 2));
    cv::Mat_<double> va = plane(w, h, 0.0, 1.5, 2);
    const cv::Mat_<double> slew = plane(w, h, 0.0, 1e3, 3);
    const double t = 0.2 * red.tau_slow_bound_s();
    red.apply(va, slew, 1.0, t);
    for (auto _ : st) {
        red.apply(va, slew, 1.0, t);
        benchmark::DoNotOptimize(va.data);
    }
    st.counters["cg_iterations"] = red.last_report().iterations;
    st.counters["bound_v"] = red.last_report().total_bound_v();
}

// The whole redistribution testbench computation (sweep + bisections).
void BM_rc_testbench(benchmark::State& st)
{
    const int w = static_cast<int>(st.range(0)), h = static_cast<int>(st.range(1));
    for (auto _ : st) {
        auto r = sehdr::rc::compute_redistribution({w, h, kR, kC});
        benchmark::DoNotOptimize(r.tau_slow_s);
    }
}

}  // namespace

BENCHMARK(BM_dct_pair)->Args({320, 240})->Args({1920, 1080})->Args({3840, 2160})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_rc_pulse)->Args({320, 240})->Args({1920, 1080})->Args({3840, 2160})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_rc_pulse_cheap)->Args({320, 240})->Args({1920, 1080})->Args({3840, 2160})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_rc_mismatch_pulse)->Args({320, 240})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_rc_testbench)->Args({320, 240})->Args({3840, 2160})->Unit(benchmark::kMillisecond);

SEHDR_BENCH_RATIO("BM_rc_pulse/320/240", "BM_dct_pair/320/240", 1.5,
                  "RC pulse vs one cv::dct forward+inverse pair, QVGA");
SEHDR_BENCH_RATIO("BM_rc_pulse/1920/1080", "BM_dct_pair/1920/1080", 1.5,
                  "RC pulse vs one cv::dct forward+inverse pair, 1080p");
SEHDR_BENCH_RATIO("BM_rc_pulse/3840/2160", "BM_dct_pair/3840/2160", 1.5,
                  "RC pulse vs one cv::dct forward+inverse pair, 4K");
