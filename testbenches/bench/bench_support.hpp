// Shared pieces of sehdr-bench.
//
// Ratios (e.g. "per-pixel-interval cost / streaming bound") must come from one
// run, because machines here are noisy: each bench file declares the pairs it
// wants compared with SEHDR_BENCH_RATIO, and the main prints them after the run.
#pragma once

#include <string>
#include <vector>

namespace sehdr::bench {

struct RatioSpec {
    std::string numerator;    // full benchmark name, e.g. "BM_interval/320/240"
    std::string denominator;  // e.g. "BM_stream/320/240"
    double target;            // the ratio should stay at or below this
    std::string what;         // one line for the report
};

std::vector<RatioSpec>& ratio_specs();

struct RatioRegistrar {
    RatioRegistrar(std::string num, std::string den, double target, std::string what)
    {
        ratio_specs().push_back({std::move(num), std::move(den), target, std::move(what)});
    }
};

}  // namespace sehdr::bench

#define SEHDR_BENCH_CAT2(a, b) a##b
#define SEHDR_BENCH_CAT(a, b) SEHDR_BENCH_CAT2(a, b)
#define SEHDR_BENCH_RATIO(num, den, target, what)                                                                      \
    static ::sehdr::bench::RatioRegistrar SEHDR_BENCH_CAT(sehdr_ratio_, __LINE__)(num, den, target, what)
