// Plane-pass cost against the streaming bound of its state planes, per
// resolution, measured in the same run (docs/design.md §8).
#include "bench_support.hpp"
#include "kernels/interval_update.hpp"

#include <benchmark/benchmark.h>
#include <tbb/parallel_for.h>

#include <random>

using namespace sehdr::kernels;

namespace {

struct Fixture {
    ElectricalParams e;
    ArrayPlanes P;
    PassSpec spec;
    Fixture(int w, int h)
    {
        std::mt19937_64 rng(1);
        P.i_px_a.create(h, w);
        for (auto& v : P.i_px_a) v = 1e-14 * std::pow(10.0, 5.0 * double(rng() >> 11) * 0x1.0p-53);
        P.q_s.create(h, w);
        P.on.create(h, w);
        reset_planes(P, e.v_reset_v, e.v_mid_v, 0);
        spec.window_end_s = 0.1;
        spec.va_floor_v = e.va_floor_v;
        spec.v_mid_v = e.v_mid_v;
        spec.k_a_uniform = 1.0 / (e.m * e.c_a_f);
        spec.v_start_v = 1.2;
        spec.jump_at_start = true;
    }
};

// One GL_EN period with ideal switches: the pulse (common) and the gap (separate).
void BM_interval(benchmark::State& st)
{
    Fixture f(int(st.range(0)), int(st.range(1)));
    f.spec.segments = {Segment{Segment::Kind::common, 1e-3, 1.001e-3, 1.0, 1.2, 100.0, true},
                       Segment{Segment::Kind::separate, 1.001e-3, 2e-3, 1.0, 0, 0, false}};
    for (auto _ : st) benchmark::DoNotOptimize(run_pass(f.P, f.spec).weighted_va_sum);
    const double px = double(f.P.i_px_a.total());
    st.counters["ns_per_pixel_interval"] =
        benchmark::Counter(px, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
    st.counters["bytes_per_pixel"] = f.P.bytes_per_pixel();
}

// The streaming bound: read I, read-modify-write q and the buffer state once,
// with the same blocking and threads, and almost no arithmetic.
void BM_stream(benchmark::State& st)
{
    Fixture f(int(st.range(0)), int(st.range(1)));
    const int H = f.P.height(), W = f.P.width();
    for (auto _ : st) {
        tbb::parallel_for(
            tbb::blocked_range<int>(0, (H + kRowsPerBlock - 1) / kRowsPerBlock, 1),
            [&](const tbb::blocked_range<int>& r) {
                for (int b = r.begin(); b != r.end(); ++b)
                    for (int y = b * kRowsPerBlock; y < std::min(H, (b + 1) * kRowsPerBlock); ++y) {
                        const double* ip = f.P.i_px_a[y];
                        double* qp = f.P.q_s[y];
                        std::uint8_t* onp = f.P.on[y];
                        for (int x = 0; x < W; ++x) {
                            qp[x] += ip[x];
                            onp[x] ^= 1;
                        }
                    }
            },
            tbb::simple_partitioner());
        benchmark::ClobberMemory();
    }
    st.counters["ns_per_pixel"] = benchmark::Counter(
        double(f.P.i_px_a.total()), benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

// A whole frame at a tuned T_adj (5.6 ms: the paper's first optimum, 17
// pulses in 100 ms): one pass per GL_EN period plus the readout pass.
void BM_frame(benchmark::State& st)
{
    Fixture f(int(st.range(0)), int(st.range(1)));
    const double t_adj = 5.6e-3, t_max = 0.1, pw = 1e-6;
    for (auto _ : st) {
        reset_planes(f.P, f.e.v_reset_v, f.e.v_mid_v, 0);
        double v = f.e.v_reset_v, t0 = 0;
        bool first = true;
        for (int k = 1;; ++k) {
            const double t1 = std::min(k * t_adj, t_max);
            f.spec.v_start_v = v;
            f.spec.jump_at_start = false;
            f.spec.segments.clear();
            if (!first) f.spec.segments.push_back(Segment{Segment::Kind::common, t0, t0 + pw, 1.0, v, 50.0, true});
            f.spec.segments.push_back(Segment{Segment::Kind::separate, first ? 0.0 : t0 + pw, t1, 1.0, 0, 0, false});
            v = run_pass(f.P, f.spec).mean_va();
            first = false;
            if (t1 >= t_max) break;
            t0 = t1;
        }
        benchmark::DoNotOptimize(v);
    }
}

#define SIZES Args({320, 240})->Args({640, 480})->Args({1920, 1080})->Args({3840, 2160})
BENCHMARK(BM_interval)->SIZES->Unit(benchmark::kMicrosecond)->UseRealTime();
BENCHMARK(BM_stream)->SIZES->Unit(benchmark::kMicrosecond)->UseRealTime();
BENCHMARK(BM_frame)->SIZES->Unit(benchmark::kMillisecond)->UseRealTime();

SEHDR_BENCH_RATIO("BM_interval/320/240/real_time", "BM_stream/320/240/real_time", 3.0,
                  "pixel-interval vs streaming bound, QVGA");
SEHDR_BENCH_RATIO("BM_interval/640/480/real_time", "BM_stream/640/480/real_time", 3.0,
                  "pixel-interval vs streaming bound, VGA");
SEHDR_BENCH_RATIO("BM_interval/1920/1080/real_time", "BM_stream/1920/1080/real_time", 3.0,
                  "pixel-interval vs streaming bound, 1080p");
SEHDR_BENCH_RATIO("BM_interval/3840/2160/real_time", "BM_stream/3840/2160/real_time", 3.0,
                  "pixel-interval vs streaming bound, 4K");

}  // namespace
