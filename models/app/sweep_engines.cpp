#include "app/sweep_engines.hpp"

#include "app/fork_server.hpp"
#include "app/interrupts.hpp"
#include "app/subprocess.hpp"
#include "app/sweep_point.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <iostream>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <thread>
#include <unistd.h>

namespace fs = std::filesystem;

namespace sehdr::app {

std::atomic<bool>& stop_requested()
{
    static std::atomic<bool> flag{false};
    return flag;
}

namespace {

extern "C" void on_stop_signal(int) { stop_requested().store(true); }

std::string hms(double s)
{
    const long t = std::lround(std::max(0.0, s));
    return fmt::format("{}:{:02d}:{:02d}", t / 3600, int(t / 60 % 60), int(t % 60));
}

// A single-quoted word for /bin/sh: the batch script is the one place a path
// reaches a shell, and it does so as one literal word.
std::string sh_quote(const std::string& s)
{
    std::string q = "'";
    for (char ch : s) q += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
    return q + "'";
}

void write_id_list(const fs::path& file, const std::vector<std::string>& ids, std::size_t from, std::size_t to)
{
    std::string text;
    for (std::size_t i = from; i < to; ++i) text += ids[i] + "\n";
    write_file_atomic(file, text);
}

}  // namespace

void install_stop_handlers()
{
    // The interrupt watcher takes the signals in a program run from main;
    // the handler serves a caller without it.
    defer_interrupts(stop_requested());
    struct sigaction sa {};
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);
}

int stopped_exit_code()
{
    const int sig = deferred_interrupt_signal();
    return 128 + (sig != 0 ? sig : SIGINT);
}

int threads_per_point(int jobs)
{
    const int cores = int(std::max(1u, std::thread::hardware_concurrency()));
    return std::max(1, cores / std::max(1, jobs));
}

void run_local(const fs::path& dir, const std::vector<std::string>& ids, const EngineOptions& o)
{
    const int cores = int(std::max(1u, std::thread::hardware_concurrency()));
    const int jobs = std::max(1, std::min<int>(o.jobs > 0 ? o.jobs : cores, int(ids.size())));
    const int threads = threads_per_point(jobs);
    std::atomic<std::size_t> next{0};
    std::mutex mu;
    int done = 0, failed = 0;
    const auto t0 = std::chrono::steady_clock::now();
    const bool tty = isatty(2);
    auto last_line = t0;

    const auto progress = [&](bool final_line) {
        // callers hold mu
        const auto now = std::chrono::steady_clock::now();
        if (o.quiet) return;
        if (!final_line && !tty && now - last_line < std::chrono::seconds(10)) return;
        last_line = now;
        const double el = std::chrono::duration<double>(now - t0).count();
        const std::size_t left = ids.size() - std::size_t(done);
        const std::string eta = done > 0 ? hms(el / done * double(left)) : std::string("?");
        std::cerr << fmt::format("{}sehdr sweep: {}/{} points done, {} failed, elapsed {}, ETA {}   {}",
                                 tty ? "\r" : "", done, ids.size(), failed, hms(el), eta,
                                 tty && !final_line ? "" : "\n")
                  << std::flush;
    };

    std::vector<std::thread> workers;
    workers.reserve(std::size_t(jobs));
    for (int w = 0; w < jobs; ++w)
        workers.emplace_back([&] {
            // One fork server per worker: it runs one point at a time (app/fork_server.hpp).
            std::unique_ptr<ForkLauncher> launcher;
            if (!o.fresh_processes) launcher = std::make_unique<ForkLauncher>();
            for (;;) {
                if (stop_requested().load()) return;
                const std::size_t i = next.fetch_add(1);
                if (i >= ids.size()) return;
                const fs::path pd = dir / "points" / ids[i];
                bool finished = false;
                std::string err;
                try {
                    finished = run_point(pd, &stop_requested(), threads, launcher.get());
                } catch (const std::exception& e) {
                    err = e.what();
                }
                std::lock_guard<std::mutex> lock(mu);
                if (!err.empty()) std::cerr << "\nsehdr sweep: point " << ids[i] << ": " << err << "\n";
                if (!finished) continue;
                ++done;
                const auto st = read_point_status(pd);
                if (!st || !st->ok) ++failed;
                progress(false);
            }
        });
    for (auto& t : workers) t.join();
    std::lock_guard<std::mutex> lock(mu);
    progress(true);
}

void run_parallel(const fs::path& dir, const std::vector<std::string>& ids, const EngineOptions& o)
{
    const fs::path list = dir / "parallel.todo";
    write_id_list(list, ids, 0, ids.size());
    // -q: GNU parallel quotes every word of the command for the shell it starts
    // (locally or over ssh), so no path is ever interpreted by a shell.
    std::vector<std::string> argv = {"parallel", "--will-cite", "--halt",
                                     "never",    "--joblog",    (dir / "parallel.joblog").string(),
                                     "-a",       list.string()};
    int threads = 0;  // remote hosts: their own core count decides
    if (o.jobs > 0) {
        argv.insert(argv.end(), {"--jobs", std::to_string(o.jobs)});
        if (o.sshlogins.empty()) threads = threads_per_point(o.jobs);
    } else if (o.sshlogins.empty())
        threads = 1;  // parallel's default: one job per core
    for (const auto& s : o.sshlogins) argv.insert(argv.end(), {"--sshlogin", s});
    argv.insert(argv.end(),
                {"-q", self_executable().string(), "sweep", "--run-point", (dir / "points").string() + "/{}"});
    if (threads > 0) argv.insert(argv.end(), {"--threads", std::to_string(threads)});
    SpawnOptions opt;
    opt.cancel = &stop_requested();
    if (!o.quiet)
        std::cerr << fmt::format("sehdr sweep: {} points handed to GNU parallel{}\n", ids.size(),
                                 o.sshlogins.empty() ? "" : fmt::format(" on {} login(s)", o.sshlogins.size()));
    const auto r = run_process(argv, opt);
    if (!r.started)
        throw std::runtime_error("GNU parallel: " + r.describe() + " (install the Debian package parallel)");
    // parallel's exit code counts the failed jobs: those are run-point failures,
    // which every point records itself; gathering reports them.
    if (!o.quiet && !r.ok() && !r.cancelled)
        std::cerr << "sehdr sweep: GNU parallel ended with " << r.describe() << " (see "
                  << (dir / "parallel.joblog").string() << ")\n";
}

bool run_slurm(const fs::path& dir, const std::vector<std::string>& ids, const EngineOptions& o)
{
    const fs::path sd = dir / "slurm";
    fs::create_directories(sd);
    // One array task per unfinished point.  The script only names paths
    // relative to DIR (sbatch --chdir), besides the program itself.
    const std::string script =
        "#!/bin/sh\n"
        "# sehdr sweep: one Slurm array task per point; $1 lists the point ids, one a line.\n"
        "id=$(sed -n \"$((SLURM_ARRAY_TASK_ID + 1))p\" \"$1\")\n"
        "[ -n \"$id\" ] || { echo \"no point for task $SLURM_ARRAY_TASK_ID in $1\" >&2; exit 1; }\n"
        "exec " +
        sh_quote(self_executable().string()) +
        " sweep --run-point \"points/$id\" --threads \"${SLURM_CPUS_PER_TASK:-1}\"\n";
    const fs::path script_file = sd / "point.sbatch";
    write_file_atomic(script_file, script);
    fs::permissions(script_file, fs::perms::owner_all | fs::perms::group_read | fs::perms::others_read);

    const std::size_t chunk = 1000;  // Slurm's default MaxArraySize is 1001
    const int limit = o.jobs > 0 ? o.jobs : 0;
    std::vector<std::string> job_ids;
    for (std::size_t from = 0, c = 0; from < ids.size(); from += chunk, ++c) {
        const std::size_t to = std::min(ids.size(), from + chunk);
        const std::string list_rel = fmt::format("slurm/todo_{}.txt", c);
        write_id_list(dir / list_rel, ids, from, to);
        std::vector<std::string> argv = {
            "sbatch",
            "--parsable",
            "--job-name",
            "sehdr-sweep",
            "--chdir",
            dir.string(),
            "--output",
            (sd / "%A_%a.out").string(),
            "--cpus-per-task",
            "1",
            fmt::format("--array=0-{}{}", to - from - 1, limit > 0 ? fmt::format("%{}", limit) : "")};
        if (!o.partition.empty()) argv.insert(argv.end(), {"--partition", o.partition});
        if (!o.account.empty()) argv.insert(argv.end(), {"--account", o.account});
        if (!o.time_limit.empty()) argv.insert(argv.end(), {"--time", o.time_limit});
        for (const auto& a : o.sbatch_args) argv.push_back(a);
        if (o.wait) argv.emplace_back("--wait");
        argv.push_back(script_file.string());
        argv.push_back(list_rel);
        SpawnOptions opt;
        opt.stdout_file = sd / fmt::format("sbatch_{}.out", c);
        opt.stderr_file = sd / fmt::format("sbatch_{}.err", c);
        opt.cancel = &stop_requested();
        if (!o.quiet)
            std::cerr << fmt::format("sehdr sweep: submitting {} points as a Slurm array{}\n", to - from,
                                     o.wait ? " and waiting for it" : "");
        const auto r = run_process(argv, opt);
        std::string out, err;
        {
            std::ifstream f(*opt.stdout_file);
            std::getline(f, out);
            std::ifstream g(*opt.stderr_file);
            std::string line;
            while (std::getline(g, line)) err += (err.empty() ? "" : " ") + line;
        }
        if (!r.started) throw std::runtime_error("sbatch: " + r.describe() + " (is Slurm installed and configured?)");
        if (r.cancelled) {
            // Stopped while waiting (--wait): the array would run on; cancel it, keep finished points.
            const std::string jid = out.substr(0, out.find(';'));
            if (!jid.empty()) {
                SpawnOptions q;
                q.stdout_file = q.stderr_file = sd / "scancel.log";
                run_process({"scancel", jid}, q);
                std::cerr << "\nsehdr sweep: cancelled Slurm job " << jid << "\n";
            }
            return false;
        }
        // With --wait, sbatch's exit code is the array's highest task exit code; the
        // points record their own failures, so only a missing job id is fatal.
        if (out.empty()) throw std::runtime_error(fmt::format("sbatch failed ({}): {}", r.describe(), err));
        const std::string jid = out.substr(0, out.find(';'));
        job_ids.push_back(jid);
        if (!o.quiet) std::cerr << "sehdr sweep: Slurm job " << jid << "\n";
    }
    std::string jl;
    for (const auto& j : job_ids) jl += j + "\n";
    write_file_atomic(sd / "job_ids.txt", jl);
    return o.wait;
}

}  // namespace sehdr::app
