// Whole closed-loop frames per wall-second: the real binary on the embedded
// default scenario (outputs other than frames.csv off), timed end to end.
#include <benchmark/benchmark.h>
#include <fmt/core.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>

namespace {

void BM_closed_loop(benchmark::State& st)
{
    const int w = int(st.range(0)), h = int(st.range(1)), frames = int(st.range(2));
    const auto out = std::filesystem::temp_directory_path() / fmt::format("sehdr-bench-loop-{}x{}", w, h);
    // 1080 rows at 10 us do not fit the 10 ms gap of the prototype timing: faster rows.
    const std::string cmd =
        fmt::format("'{}' run --quiet --out '{}' --frames {} --set array.width={} --set array.height={} "
                    "--set sequencer.t_row={} --set output.plots=false --set output.vcd= --set output.png_every=0",
                    SEHDR_BINARY, out.string(), frames, w, h, h > 500 ? 4e-6 : 10e-6);
    double frames_done = 0;
    for (auto _ : st) {
        std::filesystem::remove_all(out);
        if (std::system(cmd.c_str()) != 0) {
            st.SkipWithError("sehdr run failed");
            break;
        }
        frames_done += frames;
    }
    st.counters["frames_per_s"] = benchmark::Counter(frames_done, benchmark::Counter::kIsRate);
    std::filesystem::remove_all(out);
}

BENCHMARK(BM_closed_loop)
    ->Args({320, 240, 200})
    ->Args({1920, 1080, 20})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(3);

}  // namespace
