// Host tuner compute per frame: what the host does between receiving a frame and
// writing the next T_adj (calcHist + saturated count + criterion + policy step).
// Target (docs/design.md §8): <= 30 us per QVGA frame; the paper reports 120 us on
// an i7-2640M with OpenCV 2.4.
#include "tuner/code_histogram.hpp"
#include "tuner/metrics_engine.hpp"
#include "tuner/policy.hpp"

#include <benchmark/benchmark.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace {

// A QVGA frame as global adaptation renders an HDR scene: smooth log-normal
// illumination with a left-to-right gradient, a window 20x brighter than the
// room (saturated), crushed shadows, and pixel-level texture.  Deterministic.
cv::Mat realistic_frame(int bits, int width = 320, int height = 240)
{
    cv::RNG rng(2015);
    cv::Mat field(height, width, CV_32F);
    rng.fill(field, cv::RNG::NORMAL, 0.0, 1.0);
    cv::GaussianBlur(field, field, cv::Size(0, 0), 8.0);
    cv::Scalar mean, sd;
    cv::meanStdDev(field, mean, sd);
    field = (field - mean[0]) * (0.8 / sd[0]);  // log-illumination, sigma 0.8
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) field.at<float>(y, x) += 1.5f * x / width;
    field(cv::Rect(width * 5 / 8, height / 8, width * 9 / 32, height * 7 / 24)) += std::log(20.0);
    cv::Mat texture(height, width, CV_32F);
    rng.fill(texture, cv::RNG::NORMAL, 0.0, 0.05);
    field += texture;
    cv::exp(field, field);
    // Global adaptation maps the mean illumination to mid-range.
    const double top = std::ldexp(1.0, bits) - 1.0;
    field *= 0.5 * (top + 1.0) / cv::mean(field)[0];
    cv::Mat codes;
    field.convertTo(codes, bits <= 8 ? CV_8U : CV_16U);  // rounds and saturates at 2^8 or 2^16
    if (bits > 8) cv::min(codes, top, codes);
    return codes;
}

void BM_tuner_frame(benchmark::State& state, const char* criterion, int bits, int threads)
{
    using namespace sehdr::tuner;
    const cv::Mat frame = realistic_frame(bits);
    TunerConfig cfg;
    from_name(std::string(criterion), cfg.criterion);
    cfg.histogram_threads = threads;
    MetricsEngine engine(bits, cfg.histogram_bins, make_criterion(cfg.criterion), cfg.histogram_threads);
    auto policy = make_policy(cfg, static_cast<std::int64_t>(frame.total()), 100e-3, 0.0);
    FrameMetrics m;
    double t_adj = policy->initial_command_s();
    std::int64_t n = 0;
    for (auto _ : state) {
        engine.measure(frame, m);
        const Decision d = policy->observe({n++, t_adj, m.sat_pixels, m.corr});
        t_adj = d.next_t_adj_s;
        benchmark::DoNotOptimize(t_adj);
    }
    // The frame's own figures, to check it is the intended "global adaptation
    // of an HDR scene" frame (about 9 % saturated, corr about 0.8).
    state.counters["sat_pixels"] = static_cast<double>(m.sat_pixels);
    state.counters["corr"] = m.corr;
}

// One frame of host work with each policy (tuner.policy): metrics + the
// policy's step, the policy commanding the T_adj the next frame is "captured"
// with (never pending).  The same frame every time gives every probe the same
// J, so a search policy walks its probes and locks; it is reset every 64
// frames so that the timed frames mix searching, stopping and holding.
void BM_tuner_policy(benchmark::State& state, const char* policy, int bits)
{
    using namespace sehdr::tuner;
    const cv::Mat frame = realistic_frame(bits);
    TunerConfig cfg;
    from_name(std::string(policy), cfg.policy);
    MetricsEngine engine(bits, cfg.histogram_bins, make_criterion(cfg.criterion), cfg.histogram_threads);
    auto p = make_policy(cfg, static_cast<std::int64_t>(frame.total()), 100e-3, 0.0);
    FrameMetrics m;
    double t_adj = p->initial_command_s();
    std::int64_t n = 0;
    for (auto _ : state) {
        engine.measure(frame, m);
        const Decision d = p->observe({n, t_adj, m.sat_pixels, m.corr});
        t_adj = d.next_t_adj_s;
        if (++n % 64 == 0) {
            p->reset();
            t_adj = p->initial_command_s();
        }
        benchmark::DoNotOptimize(t_adj);
    }
}

// The policy's step alone (observe), on scripted metrics of a hump scene, for
// the breakdown: what the policy adds to the metrics above.
void BM_tuner_policy_step(benchmark::State& state, const char* policy)
{
    using namespace sehdr::tuner;
    TunerConfig cfg;
    from_name(std::string(policy), cfg.policy);
    constexpr std::int64_t pixels = 320 * 240;
    auto p = make_policy(cfg, pixels, 100e-3, 0.0);
    double t_adj = p->initial_command_s();
    std::int64_t n = 0;
    for (auto _ : state) {
        const double t = t_adj * 1e3;  // ms
        const auto sat = static_cast<std::int64_t>(t < 20.0 ? 6000.0 * (1.0 - t / 20.0) : 0.0);
        const double corr = 0.9 - 0.01 * std::abs(std::log((1.0 + t) / 41.0));
        const Decision d = p->observe({n, t_adj, sat, corr});
        t_adj = d.next_t_adj_s;
        if (++n % 64 == 0) {
            p->reset();
            t_adj = p->initial_command_s();
        }
        benchmark::DoNotOptimize(t_adj);
    }
}

// calcHist alone, for the breakdown.
void BM_tuner_calchist(benchmark::State& state)
{
    const int bits = static_cast<int>(state.range(0));
    const cv::Mat frame = realistic_frame(bits);
    const int ch[] = {0}, sz[] = {1 << bits};
    const float range[] = {0.0f, static_cast<float>(1 << bits)};
    const float* ranges[] = {range};
    cv::Mat hist;
    for (auto _ : state) {
        cv::calcHist(&frame, 1, ch, cv::noArray(), hist, 1, sz, ranges, true, false);
        benchmark::DoNotOptimize(hist.data);
    }
}

// The tuner's own count (the same histogram as calcHist), for comparison.
void BM_tuner_code_histogram(benchmark::State& state)
{
    const int bits = static_cast<int>(state.range(0));
    const cv::Mat frame = realistic_frame(bits);
    sehdr::tuner::CodeHistogram counts(bits, 1 << bits);
    std::vector<float> hist(static_cast<std::size_t>(1) << bits);
    for (auto _ : state) {
        counts.clear();
        counts.add(frame);
        counts.write(hist.data());
        benchmark::DoNotOptimize(hist.data());
    }
}

// The criterion alone on the frame's histogram, for the breakdown.
void BM_tuner_criterion(benchmark::State& state, const char* criterion, int bits)
{
    using namespace sehdr::tuner;
    MetricsEngine engine(bits, 0, make_criterion(criterion), 1);
    engine.measure(realistic_frame(bits));
    const cv::Mat hist = engine.histogram().clone();
    const auto crit = make_criterion(criterion);
    for (auto _ : state) benchmark::DoNotOptimize(crit->evaluate(hist));
}

}  // namespace

// With --benchmark_repetitions=N, "min" is the least contended repetition: the
// machines are shared, and the fastest repetition estimates the cost itself.
double min_of(const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); }

// Registered in code so that every criterion and ADC depth gets one line:
// BM_tuner_frame/<criterion>_<bits>bit[_1thread].  Wall time (UseRealTime):
// with tuner.histogram_threads = 0 the histogram uses the second core.
const bool registered = [] {
    for (int bits : {8, 10})
        for (const char* c : {"corr", "emd", "ks", "flat", "equalize_hist"})
            benchmark::RegisterBenchmark(
                ("BM_tuner_frame/" + std::string(c) + "_" + std::to_string(bits) + "bit").c_str(),
                [c, bits](benchmark::State& st) { BM_tuner_frame(st, c, bits, 0); })
                ->Unit(benchmark::kMicrosecond)
                ->UseRealTime()
                ->ComputeStatistics("min", min_of);
    for (int bits : {8, 10})
        for (const char* c : {"corr", "emd", "ks", "flat", "equalize_hist"})
            benchmark::RegisterBenchmark(
                ("BM_tuner_criterion/" + std::string(c) + "_" + std::to_string(bits) + "bit").c_str(),
                [c, bits](benchmark::State& st) { BM_tuner_criterion(st, c, bits); })
                ->Unit(benchmark::kMicrosecond)
                ->ComputeStatistics("min", min_of);
    // Every policy of the registry's list, at 8 bits and (decision grid) 12 bits.
    for (int bits : {8, 12})
        for (const auto& name : sehdr::tuner::tuner_policy_names()) {
            benchmark::RegisterBenchmark(
                ("BM_tuner_policy/" + name + "_" + std::to_string(bits) + "bit").c_str(),
                [n = name, bits](benchmark::State& st) { BM_tuner_policy(st, n.c_str(), bits); })
                ->Unit(benchmark::kMicrosecond)
                ->UseRealTime()
                ->ComputeStatistics("min", min_of);
        }
    for (const auto& name : sehdr::tuner::tuner_policy_names()) {
        benchmark::RegisterBenchmark(("BM_tuner_policy_step/" + name).c_str(),
                                     [n = name](benchmark::State& st) { BM_tuner_policy_step(st, n.c_str()); })
            ->Unit(benchmark::kNanosecond)
            ->ComputeStatistics("min", min_of);
    }
    // One calcHist call (tuner.histogram_threads = 1): the paper's single-threaded way.
    for (int bits : {8, 10})
        benchmark::RegisterBenchmark(("BM_tuner_frame/corr_" + std::to_string(bits) + "bit_1thread").c_str(),
                                     [bits](benchmark::State& st) { BM_tuner_frame(st, "corr", bits, 1); })
            ->Unit(benchmark::kMicrosecond)
            ->UseRealTime()
            ->ComputeStatistics("min", min_of);
    return true;
}();

BENCHMARK(BM_tuner_calchist)
    ->Arg(8)
    ->Arg(10)
    ->Unit(benchmark::kMicrosecond)
    ->UseRealTime()
    ->ComputeStatistics("min", min_of);
BENCHMARK(BM_tuner_code_histogram)
    ->Arg(8)
    ->Arg(10)
    ->Unit(benchmark::kMicrosecond)
    ->UseRealTime()
    ->ComputeStatistics("min", min_of);
