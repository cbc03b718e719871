// A frame's worth of between-pulse stretches with switch off-leakage against
// the ideal plane pass of the same frame (BM_frame in bench_kernels.cpp: same
// scene statistics, T_adj = 5.6 ms, T_max = 100 ms, 18 stretches), measured in
// the same run.  Target: within 20x (docs/models/switch_off_leakage.md).
#include "bench_support.hpp"
#include "rc/off_leakage.hpp"

#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

using namespace sehdr::rc;

namespace {

void BM_off_leakage_frame(benchmark::State& st)
{
    const int w = int(st.range(0)), h = int(st.range(1));
    const double r_off = std::pow(10.0, double(st.range(2)));
    const double c_a = 20e-15, t_adj = 5.6e-3, t_max = 0.1, pw = 1e-6, vrst = 1.5, vmid = 0.75;
    std::mt19937_64 rng(1);
    cv::Mat_<double> slew(h, w);
    for (auto& v : slew) v = 1e-14 * std::pow(10.0, 5.0 * double(rng() >> 11) * 0x1.0p-53) / c_a;
    cv::Mat_<double> va(h, w), q(h, w), tint, qerr(h, w);
    cv::Mat_<std::uint8_t> on(h, w);
    OffLeakageSolver sol({w, h, r_off, c_a, {}, {}}, OffLeakageOptions{0.05});
    LeakageInputs in{&slew, nullptr, vmid, 0.0, 0.0, false};
    LeakageReport rep;
    int substeps = 0;
    for (auto _ : st) {
        va.setTo(vrst);
        q.setTo(0.0);
        qerr.setTo(0.0);
        on.setTo(1);
        sol.reset_bound();
        substeps = 0;
        double t0 = 0;
        for (int k = 1;; ++k) {
            const double t1 = std::min(k * t_adj, t_max);
            const double start = k == 1 ? 0.0 : t0 + pw;
            // After the first stretch every node was set to the mean (the ideal pulse below).
            rep = sol.advance({&va, &on, &q, nullptr, &qerr}, in, {{t1 - start, 1.0, t_max - start}},
                              k == 1 ? BoundStart::max : BoundStart::weighted_mean);
            substeps += rep.substeps;
            if (t1 >= t_max) break;
            // Ideal pulse: every node takes the mean, buffers re-decide.
            const double mean = cv::mean(va)[0];
            va.setTo(mean);
            on.setTo(mean > vmid ? 1 : 0);
            t0 = t1;
        }
        benchmark::DoNotOptimize(va.data);
    }
    st.counters["substeps"] = substeps;
    st.counters["va_bound_mV"] = rep.va_bound_v * 1e3;
    double qmax = 0;
    cv::minMaxLoc(qerr, nullptr, &qmax);
    st.counters["max_q_bound_us"] = qmax * 1e6;
}

}  // namespace

// Args: width, height, log10(R_off / Ohm).  R_off*C_a = 0.02 s, 0.2 s, 2 s, 20 s.
BENCHMARK(BM_off_leakage_frame)
    ->Args({320, 240, 12})
    ->Args({320, 240, 13})
    ->Args({320, 240, 14})
    ->Args({320, 240, 15})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

SEHDR_BENCH_RATIO("BM_off_leakage_frame/320/240/12/real_time", "BM_frame/320/240/real_time", 20.0,
                  "QVGA frame with R_off = 1e12 Ohm vs the ideal pass");
SEHDR_BENCH_RATIO("BM_off_leakage_frame/320/240/13/real_time", "BM_frame/320/240/real_time", 20.0,
                  "QVGA frame with R_off = 1e13 Ohm vs the ideal pass");
SEHDR_BENCH_RATIO("BM_off_leakage_frame/320/240/14/real_time", "BM_frame/320/240/real_time", 20.0,
                  "QVGA frame with R_off = 1e14 Ohm vs the ideal pass");
