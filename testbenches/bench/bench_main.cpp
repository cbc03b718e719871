// sehdr-bench: Google Benchmark plus a ratio report computed from the same run.
#include "bench_support.hpp"

#include <benchmark/benchmark.h>
#include <fmt/core.h>
#include <tbb/global_control.h>

#include <cstdlib>
#include <map>
#include <memory>
#include <string>

namespace sehdr::bench {
std::vector<RatioSpec>& ratio_specs()
{
    static std::vector<RatioSpec> v;
    return v;
}
}  // namespace sehdr::bench

namespace {

// Keeps every run's real time per iteration so ratios can be formed afterwards.
class CollectingReporter : public benchmark::ConsoleReporter {
public:
    std::map<std::string, double> real_ns;
    std::map<std::string, std::map<std::string, double>> counters;
    void ReportRuns(const std::vector<Run>& runs) override
    {
        ConsoleReporter::ReportRuns(runs);
        for (const auto& r : runs) {
            if (r.run_type != Run::RT_Iteration) continue;
            const std::string name = r.benchmark_name();
            real_ns[name] = r.GetAdjustedRealTime() * (r.time_unit == benchmark::kNanosecond    ? 1.0
                                                       : r.time_unit == benchmark::kMicrosecond ? 1e3
                                                       : r.time_unit == benchmark::kMillisecond ? 1e6
                                                                                                : 1e9);
            for (const auto& [k, c] : r.counters) counters[name][k] = c.value;
        }
    }
};

}  // namespace

int main(int argc, char** argv)
{
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
    // SEHDR_BENCH_THREADS=n caps the worker threads of every benchmark in the
    // run, so that ratios can be compared at equal threading (1 thread, 2...).
    std::unique_ptr<tbb::global_control> threads;
    if (const char* t = std::getenv("SEHDR_BENCH_THREADS")) {
        char* end = nullptr;
        const long n = std::strtol(t, &end, 10);
        if (end == t || *end != '\0' || n < 1 || n > 1024) {
            fmt::print(stderr, "sehdr-bench: SEHDR_BENCH_THREADS must be an integer in [1, 1024], got '{}'\n", t);
            return 2;
        }
        threads = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, std::size_t(n));
    }
    fmt::print("worker threads: {}{}\n",
               tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism),
               threads ? " (SEHDR_BENCH_THREADS)" : "");
    CollectingReporter rep;
    benchmark::RunSpecifiedBenchmarks(&rep);
    bool header = false;
    for (const auto& s : sehdr::bench::ratio_specs()) {
        auto n = rep.real_ns.find(s.numerator), d = rep.real_ns.find(s.denominator);
        if (n == rep.real_ns.end() || d == rep.real_ns.end() || d->second <= 0) continue;
        if (!header) {
            fmt::print("\nRatios measured in this run (target: at most the given value)\n");
            fmt::print("{:<44} {:>9} {:>7}  {}\n", "numerator / denominator", "ratio", "target", "what");
            header = true;
        }
        const double r = n->second / d->second;
        fmt::print("{:<44} {:>9.3f} {:>7.2f}  {}{}\n", s.numerator + " / " + s.denominator, r, s.target, s.what,
                   r <= s.target ? "" : "  [ABOVE TARGET]");
    }
    benchmark::Shutdown();
    return 0;
}
