#include "app/sweep_command.hpp"

#include "app/exit_codes.hpp"
#include "app/sweep_gather.hpp"
#include "app/sweep_point.hpp"
#include "app/sweep_spec.hpp"
#include "app/sweep_variants.hpp"
#include "config/name_table.hpp"
#include "config/param_registry.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <systemc>

#include <atomic>
#include <chrono>
#include <ctime>
#include <exception>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <iostream>
#include <optional>
#include <system_error>
#include <utility>
#include <vector>

#ifndef SEHDR_VERSION
#define SEHDR_VERSION "unknown"
#endif

namespace fs = std::filesystem;
using sehdr::config::ConfigError;

namespace sehdr::app {

namespace {

std::string utc_now()
{
    const std::time_t t = std::time(nullptr);
    char buf[32];
    std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
    return buf;
}

// DIR must be new, empty, or a sweep of the same spec (then it resumes).
void claim_dir(const fs::path& dir, const SweepSpec& spec)
{
    std::error_code ec;
    if (fs::exists(dir, ec)) {
        if (!fs::is_directory(dir, ec))
            throw ConfigError(fmt::format("--out {}: exists and is not a directory", dir.string()));
        if (!fs::is_empty(dir, ec)) {
            const fs::path sj = dir / "sweep.json";
            if (!fs::exists(sj))
                throw ConfigError(fmt::format("--out {}: not empty and not a sweep directory (no sweep.json); "
                                              "choose a new directory",
                                              dir.string()));
            std::string identity;
            try {
                std::ifstream in(sj);
                identity = nlohmann::json::parse(in).at("spec_identity").get<std::string>();
            } catch (const std::exception&) {
                throw ConfigError(
                    fmt::format("--out {}: sweep.json is unreadable; choose a new directory", dir.string()));
            }
            if (identity != spec.identity)
                throw ConfigError(fmt::format(
                    "--out {}: holds a sweep of a different spec (identity {}, this spec {}); a rerun into the same "
                    "directory must use the same spec: choose a new --out or remove the old one",
                    dir.string(), identity, spec.identity));
            return;
        }
    }
    fs::create_directories(dir / "points", ec);
    if (ec) throw ConfigError(fmt::format("--out {}: cannot create it: {}", dir.string(), ec.message()));
}

nlohmann::json sweep_json(const SweepSpec& spec, const SweepArgs& a)
{
    nlohmann::json j;
    j["spec_file"] = spec.spec_file.string();
    j["spec"] = spec.echo;
    j["spec_identity"] = spec.identity;
    j["swept_keys"] = spec.swept_keys;
    j["grid_keys"] = spec.grid_keys;
    j["objectives"] = nlohmann::json::array();
    for (const auto& o : spec.objectives)
        j["objectives"].push_back({{"metric", o.metric}, {"goal", o.maximize ? "max" : "min"}});
    j["set"] = spec.set;
    j["points"] = nlohmann::json::array();
    for (const auto& p : spec.points) j["points"].push_back({{"id", p.id}, {"swept", p.swept}});
    j["versions"] = {{"sehdr", SEHDR_VERSION}, {"systemc", sc_core::sc_version()}};
    j["engine"] = a.engine;
    j["jobs"] = a.engine_opts.jobs;
    j["started_utc"] = utc_now();
    j["cwd"] = fs::current_path().string();
    return j;
}

int finish(const fs::path& dir, bool plots, bool quiet)
{
    const auto n = gather_sweep(dir, plots);
    if (!quiet)
        std::cerr << fmt::format("sehdr sweep: {} ok, {} failed{}; results in {}\n", n.ok, n.failed,
                                 n.unfinished ? fmt::format(", {} not finished", n.unfinished) : "",
                                 (dir / "sweep.csv").string());
    return n.failed + n.unfinished > 0 ? 3 : 0;
}

int sweep(const SweepArgs& a)
{
    if (a.spec_file.empty()) throw ConfigError("sweep: give --spec SPEC.yaml and --out DIR (or --gather DIR)");
    const SweepSpec spec = load_sweep_spec(a.spec_file);
    if (spec.points.empty()) throw ConfigError(fmt::format("{}: the spec has no points", a.spec_file));
    SweepEngine engine{};
    if (!config::from_name(a.engine, engine))
        throw ConfigError(fmt::format("--engine {}: expected local, parallel or slurm", a.engine));
    if (a.dry_run) {
        std::cout << "point";
        for (const auto& k : spec.swept_keys) std::cout << "," << k;
        std::cout << "\n";
        for (const auto& p : spec.points) {
            std::cout << p.id;
            for (const auto& kv : p.swept) std::cout << "," << kv.second;
            std::cout << "\n";
        }
        std::cerr << fmt::format("sehdr sweep: {} points (dry run: nothing started)\n", spec.points.size());
        return 0;
    }
    if (a.out_dir.empty()) throw ConfigError("sweep: give --out DIR");
    const fs::path dir = fs::absolute(a.out_dir).lexically_normal();
    claim_dir(dir, spec);
    if (!fs::exists(dir / "sweep.json")) {
        std::ifstream in(spec.spec_file, std::ios::binary);
        std::ofstream(dir / "spec.yaml", std::ios::binary) << in.rdbuf();
        write_file_atomic(dir / "sweep.json", sweep_json(spec, a).dump(2) + "\n");
    }

    fs::create_directories(dir / "cache");  // the points' start-up cache (app/startup_cache.hpp)
    std::vector<std::string> todo;
    int already = 0;
    for (const auto& p : spec.points) {
        const fs::path pd = dir / "points" / p.id;
        const auto st = read_point_status(pd);
        if (st && (st->ok || !a.retry_failed)) {
            ++already;
            continue;
        }
        write_point_dir(pd, spec, p, fs::current_path());
        todo.push_back(p.id);
    }
    if (!a.engine_opts.quiet && already > 0)
        std::cerr << fmt::format("sehdr sweep: resuming: {} of {} points already finished\n", already,
                                 spec.points.size());

    install_stop_handlers();
    if (!todo.empty()) {
        switch (engine) {
        case SweepEngine::local: run_local(dir, todo, a.engine_opts); break;
        case SweepEngine::parallel: run_parallel(dir, todo, a.engine_opts); break;
        case SweepEngine::slurm:
            if (!run_slurm(dir, todo, a.engine_opts)) {
                if (stop_requested().load()) return stopped_exit_code();
                std::cerr << fmt::format("sehdr sweep: submitted; when the job has finished: sehdr sweep --gather {}\n",
                                         dir.string());
                return 0;
            }
            break;
        }
    }
    if (stop_requested().load()) {
        int finished = 0;
        for (const auto& p : spec.points) finished += read_point_status(dir / "points" / p.id).has_value();
        std::cerr << fmt::format("\nsehdr sweep: interrupted: {} of {} points finished and kept; run the same command "
                                 "again to resume\n",
                                 finished, spec.points.size());
        return stopped_exit_code();
    }
    return finish(dir, !a.no_plots, a.engine_opts.quiet);
}

}  // namespace

int run_sweep_command(const SweepArgs& a)
{
    return report_failures([&] {
        if (!a.run_point_dir.empty()) {
            // One point, as every engine runs it.  A stop signal leaves it unfinished.
            install_stop_handlers();
            return run_point(a.run_point_dir, &stop_requested(), a.threads) ? 0 : stopped_exit_code();
        }
        if (!a.gather_dir.empty()) {
            const fs::path dir = fs::absolute(a.gather_dir);
            if (!fs::exists(dir / "sweep.json"))
                throw ConfigError(fmt::format("--gather {}: no sweep.json: not a sweep directory", a.gather_dir));
            return finish(dir, !a.no_plots, a.engine_opts.quiet);
        }
        return sweep(a);
    });
}

}  // namespace sehdr::app
