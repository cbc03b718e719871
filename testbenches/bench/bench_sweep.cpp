// Sweep overhead: start-up of one default QVGA `sehdr run` process and the
// sweep efficiency, (sum of the points' simulation time) / (jobs x wall time),
// for 100 ten-frame QVGA points on the local engine.  Counters, not timed
// tests: the machine is shared and noisy.
#include <benchmark/benchmark.h>
#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sys/resource.h>
#include <thread>

namespace {

namespace fs = std::filesystem;

// CPU seconds (user + system) of every child process waited for so far: a
// figure the other loads of a shared machine do not inflate as they do wall time.
double children_cpu_s()
{
    rusage ru{};
    getrusage(RUSAGE_CHILDREN, &ru);
    return double(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) + 1e-6 * double(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
}

double wall_of(const std::string& cmd)
{
    const auto t0 = std::chrono::steady_clock::now();
    if (std::system(cmd.c_str()) != 0) return -1;
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

nlohmann::json timing(const fs::path& run_out)
{
    std::ifstream in(run_out / "summary.json");
    return nlohmann::json::parse(in).at("timing");
}

// Start-up of a fresh process = loader, static initialisers and CLI (`sehdr
// params`, a process that does nothing else) + configuration + scene +
// elaboration of the default scenario (wall clock), and the same as CPU time
// (the run's own `startup_cpu_s`, which includes its loader).  `cached`: with a
// warm start-up cache, as every point after a sweep's first starts (the GNU
// parallel and Slurm engines' points are such fresh processes).
void startup_default_qvga(benchmark::State& st, bool cached)
{
    const auto out = fs::temp_directory_path() / (cached ? "sehdr-bench-startup-cached" : "sehdr-bench-startup");
    const auto cache = fs::temp_directory_path() / "sehdr-bench-startup-cache";
    std::string run = fmt::format("'{}' run --quiet --frames 10 --out '{}' --set output.plots=false "
                                  "--set output.vcd= --set output.png_every=0",
                                  SEHDR_BINARY, out.string());
    if (cached) {
        fs::remove_all(cache);
        fs::create_directories(cache);
        run += fmt::format(" --start-cache '{}'", cache.string());
        if (wall_of(run + " > /dev/null") < 0) {  // fills the cache
            st.SkipWithError("sehdr failed");
            return;
        }
    }
    const std::string params = fmt::format("'{}' params > /dev/null", SEHDR_BINARY);
    double run_cpu = 0, params_cpu = 0;
    double loader = 0, configure = 0, scene = 0, elaborate = 0, simulate = 0, total = 0, startup_cpu = 0;
    int n = 0;
    for (auto _ : st) {
        fs::remove_all(out);
        const double c0 = children_cpu_s();
        const double w = wall_of(run);
        const double c1 = children_cpu_s();
        const double p = wall_of(params);
        run_cpu += c1 - c0;
        params_cpu += children_cpu_s() - c1;
        if (w < 0 || p < 0) {
            st.SkipWithError("sehdr failed");
            break;
        }
        const auto t = timing(out);
        total += w;
        loader += p;
        configure += t.at("configure_s").get<double>();
        scene += t.at("scene_s").get<double>();
        elaborate += t.at("elaborate_s").get<double>();
        simulate += t.at("simulate_s").get<double>();
        startup_cpu += t.at("startup_cpu_s").get<double>();
        ++n;
    }
    if (n == 0) return;
    st.counters["process_ms"] = 1e3 * total / n;
    st.counters["process_cpu_ms"] = 1e3 * run_cpu / n;
    st.counters["params_cpu_ms"] = 1e3 * params_cpu / n;
    st.counters["params_process_ms"] = 1e3 * loader / n;
    st.counters["configure_ms"] = 1e3 * configure / n;
    st.counters["scene_ms"] = 1e3 * scene / n;
    st.counters["elaborate_ms"] = 1e3 * elaborate / n;
    st.counters["simulate_ms"] = 1e3 * simulate / n;
    st.counters["startup_ms"] = 1e3 * (loader + configure + scene + elaborate) / n;  // target < 30
    st.counters["startup_cpu_ms"] = 1e3 * startup_cpu / n;
    st.counters["rest_ms"] = 1e3 * (total - loader - configure - scene - elaborate - simulate) / n;  // outputs, exit
    fs::remove_all(out);
    fs::remove_all(cache);
}
void BM_startup_default_qvga(benchmark::State& st) { startup_default_qvga(st, false); }
void BM_startup_default_qvga_cached(benchmark::State& st) { startup_default_qvga(st, true); }
BENCHMARK(BM_startup_default_qvga)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(10);
BENCHMARK(BM_startup_default_qvga_cached)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(10);

void BM_sweep_efficiency_100x10(benchmark::State& st)
{
    const int jobs = int(std::max(1u, std::thread::hardware_concurrency()));
    const auto dir = fs::temp_directory_path() / "sehdr-bench-sweep";
    fs::remove_all(dir);
    fs::create_directories(dir);
    // 100 points of the default QVGA scenario, 10 frames each (noise off: the seeds
    // only make the points distinct).
    std::ofstream(dir / "spec.yaml") << "set: {run.frames: 10}\ngrid: {noise.seed: {from: 1, to: 100, step: 1}}\n";
    double eff = 0, per_point = 0, cpu_per_point = 0, cpu_eff = 0, startup_cpu = 0, sim_cpu = 0;
    for (auto _ : st) {
        fs::remove_all(dir / "out");
        const double c0 = children_cpu_s();  // the sweep, its fork servers and every point
        const double w = wall_of(fmt::format("'{}' sweep --quiet --no-plots --jobs {} --spec '{}' --out '{}'",
                                             SEHDR_BINARY, jobs, (dir / "spec.yaml").string(), (dir / "out").string()));
        if (w < 0) {
            st.SkipWithError("sehdr sweep failed");
            break;
        }
        const double cpu = children_cpu_s() - c0;
        double sim = 0, sim_c = 0, start_c = 0;
        for (const auto& e : fs::directory_iterator(dir / "out" / "points")) {
            const auto t = timing(e.path() / "out");
            sim += t.at("simulate_s").get<double>();
            sim_c += t.at("simulate_cpu_s").get<double>();
            start_c += t.at("startup_cpu_s").get<double>();
        }
        eff = sim / (jobs * w);
        per_point = w * jobs / 100.0;
        cpu_per_point = cpu / 100.0;
        cpu_eff = sim_c / cpu;
        startup_cpu = start_c / 100.0;
        sim_cpu = sim_c / 100.0;
    }
    st.counters["efficiency"] = eff;  // target >= 0.8 (wall clock: distorted by other loads)
    st.counters["jobs"] = jobs;
    st.counters["process_s_per_point"] = per_point;
    // CPU figures: all the sweep's CPU (parent, fork servers, points) per point,
    // the share of it that is simulation, and a forked point's CPU before its
    // simulation starts (since the fork).
    st.counters["cpu_ms_per_point"] = 1e3 * cpu_per_point;
    st.counters["cpu_efficiency"] = cpu_eff;
    st.counters["forked_startup_cpu_ms"] = 1e3 * startup_cpu;
    st.counters["simulate_cpu_ms"] = 1e3 * sim_cpu;
    fs::remove_all(dir);
}
BENCHMARK(BM_sweep_efficiency_100x10)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1);

}  // namespace
