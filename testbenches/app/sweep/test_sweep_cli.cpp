// `sehdr sweep` end to end with the real binary and the real engines: local
// workers, GNU parallel and a throwaway single-node Slurm cluster.
#include "sweep_test_support.hpp"

#include <catch2/catch.hpp>

#include <chrono>
#include <csignal>
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

extern char** environ;

using namespace sehdr::testing;
namespace fs = std::filesystem;

namespace {

// Small and quick: 80 x 60 pixels, 4 frames, fixed T_adj (3 x 2 points), one
// point out of range (Vmid above Vrst) that must fail alone.
const char* kSpec = R"(set: {run.frames: 4, array.width: 80, array.height: 60, tuner.policy: fixed}
grid:
  pixel.v_mid: [1.0, 1.2, 5.0]
  sequencer.t_adj: {from: 0, to: 0.004, step: 0.004}
objectives: {corr_last: max, sat_pixels_last: min}
)";

}  // namespace

TEST_CASE("local engine: one row per point in spec order failed point isolated exit 3 results equal a direct run")
{
    const auto d = scratch("local");
    write_text(d / "spec.yaml", kSpec);
    const auto r = run_cli("sweep --spec spec.yaml --out out --jobs 2", d.string());
    INFO(r.output);
    REQUIRE(r.exit_code == 3);
    const auto rows = read_csv((d / "out" / "sweep.csv").string());
    REQUIRE(rows.size() == 6);
    const auto header = csv_header(d / "out" / "sweep.csv");
    REQUIRE(header.size() > 10);
    CHECK(std::vector<std::string>(header.begin(), header.begin() + 9) ==
          std::vector<std::string>{"point", "status", "pixel.v_mid", "sequencer.t_adj", "t_adj_last_s",
                                   "sat_pixels_last", "corr_last", "mean_code_last", "frames_to_lock"});
    CHECK(header[header.size() - 2] == "wall_s");
    CHECK(header.back() == "error");
    for (int i = 0; i < 6; ++i) CHECK(rows[i].at("point") == fmt_id(i));
    for (int i = 0; i < 4; ++i) {
        CHECK(rows[i].at("status") == "ok");
        // fixed policy: the last frame's T_adj is the swept one, and the loop never locks
        CHECK(std::stod(rows[i].at("t_adj_last_s")) == std::stod(rows[i].at("sequencer.t_adj")));
        CHECK(rows[i].at("frames_to_lock") == "-1");
        CHECK(rows[i].at("error").empty());
    }
    for (int i = 4; i < 6; ++i) {
        CHECK(rows[i].at("status") == "failed");
        CHECK_THAT(rows[i].at("error"), Catch::Contains("pixel.v_mid"));
        CHECK(rows[i].at("corr_last").empty());
    }
    // T_adj = 0 is global adaptation: more saturated pixels than with pulses at 4 ms.
    CHECK(std::stoi(rows[0].at("sat_pixels_last")) > std::stoi(rows[1].at("sat_pixels_last")));
    // The point is the same run as `sehdr run` with its overrides: bit-identical frames.csv.
    const auto direct =
        run_cli("run --quiet --out direct --set run.frames=4 --set array.width=80 --set array.height=60 "
                "--set tuner.policy=fixed --set pixel.v_mid=1.2 --set sequencer.t_adj=0.004 "
                "--set output.plots=false --set output.vcd= --set output.png_every=0",
                d.string());
    REQUIRE(direct.exit_code == 0);
    CHECK(read_text(d / "out/points/0003/out/frames.csv") == read_text(d / "direct/frames.csv"));
    // lean outputs: no PNG, no VCD, no plots in a point
    CHECK_FALSE(fs::exists(d / "out/points/0003/out/frame_0000.png"));
    CHECK_FALSE(fs::exists(d / "out/points/0003/out/plots"));
    // sweep.json echoes the spec and versions; the plots and the index page exist
    const auto sj = read_text(d / "out/sweep.json");
    CHECK_THAT(sj, Catch::Contains("\"spec_identity\"") && Catch::Contains("\"systemc\"") &&
                       Catch::Contains("pixel.v_mid"));
    CHECK(fs::exists(d / "out/index.md"));
    CHECK(fs::exists(d / "out/plots/heatmap_pixel_v_mid__sequencer_t_adj.png"));
    CHECK(fs::exists(d / "out/plots/lines_pixel_v_mid.png"));
    CHECK(fs::exists(d / "out/plots/pareto.png"));
    fs::remove_all(d);
}

TEST_CASE("resume: the same spec reruns nothing finished - a different spec into a used DIR is an error")
{
    const auto d = scratch("resume");
    write_text(d / "spec.yaml", kSpec);
    REQUIRE(run_cli("sweep --spec spec.yaml --out out --no-plots", d.string()).exit_code == 3);
    const auto before = read_text(d / "out/points/0001/status.json");
    const auto t_before = fs::last_write_time(d / "out/points/0001/status.json");
    const auto csv_before = read_csv_no_wall(d / "out/sweep.csv");
    const auto again = run_cli("sweep --spec spec.yaml --out out --no-plots", d.string());
    INFO(again.output);
    CHECK(again.exit_code == 3);
    CHECK_THAT(again.output, Catch::Contains("6 of 6 points already finished"));
    CHECK(fs::last_write_time(d / "out/points/0001/status.json") == t_before);
    CHECK(read_text(d / "out/points/0001/status.json") == before);
    CHECK(read_csv_no_wall(d / "out/sweep.csv") == csv_before);

    write_text(d / "other.yaml", std::string(kSpec) + "zip: {noise.seed: [3]}\n");
    const auto other = run_cli("sweep --spec other.yaml --out out --no-plots", d.string());
    INFO(other.output);
    CHECK(other.exit_code == 2);
    CHECK_THAT(other.output, Catch::Contains("different spec"));
    CHECK(read_csv_no_wall(d / "out/sweep.csv") == csv_before);
    fs::remove_all(d);
}

TEST_CASE("bad spec: exit 2 one message naming the key nothing started or written")
{
    const auto d = scratch("badspec");
    write_text(d / "spec.yaml", "set: {run.frames: 2}\ngrid: {pixel.v_midd: [0.9, 1.0]}\n");
    auto r = run_cli("sweep --spec spec.yaml --out out", d.string());
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.output, Catch::Contains("pixel.v_midd") && Catch::Contains("pixel.v_mid"));
    CHECK_FALSE(fs::exists(d / "out"));
    write_text(d / "spec.yaml", "grid: {sequencer.t_adj: [0, 1ms]}\n");
    r = run_cli("sweep --spec spec.yaml --out out", d.string());
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.output, Catch::Contains("1ms"));
    CHECK_FALSE(fs::exists(d / "out"));
    // --dry-run lists the points and starts nothing
    write_text(d / "spec.yaml", kSpec);
    r = run_cli("sweep --spec spec.yaml --out out --dry-run", d.string());
    CHECK(r.exit_code == 0);
    CHECK_THAT(r.output, Catch::Contains("0005,5.0,0.004"));
    CHECK_FALSE(fs::exists(d / "out"));
    fs::remove_all(d);
}

TEST_CASE("time-out: a point that runs too long is a failed row - the others still run")
{
    const auto d = scratch("timeout");
    write_text(d / "spec.yaml", "set: {array.width: 40, array.height: 30, tuner.policy: fixed}\n"
                                "grid: {run.frames: [2, 1000000]}\ntimeout: 8\n");
    const auto r = run_cli("sweep --spec spec.yaml --out out --no-plots", d.string());
    INFO(r.output);
    CHECK(r.exit_code == 3);
    const auto rows = read_csv((d / "out" / "sweep.csv").string());
    REQUIRE(rows.size() == 2);
    CHECK(rows[0].at("status") == "ok");
    CHECK(rows[1].at("status") == "failed");
    CHECK_THAT(rows[1].at("error"), Catch::Contains("timed out"));
    fs::remove_all(d);
}

namespace {

const char* kEightPoints = "set: {run.frames: 3, array.width: 80, array.height: 60, tuner.policy: fixed}\n"
                           "grid: {sequencer.t_adj: {from: 0, to: 0.007, step: 0.001}}\n";

// Starts `sehdr sweep` on d/spec.yaml into d/out (one point at a time, then
// `extra`), its stderr in d/stderr.txt, and returns once point 0001 has finished.
pid_t start_sweep_and_wait_for_two_points(const fs::path& d, const std::vector<std::string>& extra = {})
{
    std::vector<std::string> args = {
        SEHDR_BINARY, "sweep", "--spec",    (d / "spec.yaml").string(), "--out", (d / "out").string(),
        "--jobs",     "1",     "--no-plots"};
    args.insert(args.end(), extra.begin(), extra.end());
    std::vector<char*> argv;
    argv.reserve(args.size() + 1);
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    const std::string err = (d / "stderr.txt").string();
    posix_spawn_file_actions_addopen(&fa, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    pid_t pid = -1;
    const int rc = posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    REQUIRE(rc == 0);
    const auto t0 = std::chrono::steady_clock::now();
    while (!fs::exists(d / "out/points/0001/status.json") &&
           std::chrono::steady_clock::now() - t0 < std::chrono::seconds(120))
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    REQUIRE(fs::exists(d / "out/points/0001/status.json"));
    return pid;
}

// The exit code of the sweep `pid` once it has ended (-1: a signal ended it).
int exit_code_of(pid_t pid)
{
    int st = 0;
    waitpid(pid, &st, 0);
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

// Finished points of the eight; every unfinished one has no outputs left.
int finished_points_without_half_written_ones(const fs::path& d)
{
    int finished = 0;
    for (int i = 0; i < 8; ++i) {
        const bool done = fs::exists(d / "out/points" / fmt_id(i) / "status.json");
        finished += done;
        INFO("point " << fmt_id(i));
        if (!done) CHECK_FALSE(fs::exists(d / "out/points" / fmt_id(i) / "out"));
        if (done) CHECK(fs::exists(d / "out/points" / fmt_id(i) / "out/frames.csv"));
    }
    return finished;
}

}  // namespace

TEST_CASE("Ctrl-C: SIGINT stops the workers keeps finished points and a rerun resumes to the same sweep.csv")
{
    const auto d = scratch("sigint");
    write_text(d / "spec.yaml", kEightPoints);
    const pid_t pid = start_sweep_and_wait_for_two_points(d);
    kill(pid, SIGINT);
    CHECK(exit_code_of(pid) == 130);
    const int finished = finished_points_without_half_written_ones(d);
    CHECK(finished >= 2);
    CHECK(finished < 8);
    // the sweep stopped on its own: it says what it kept
    CHECK_THAT(read_text(d / "stderr.txt"),
               Catch::Contains("interrupted: " + std::to_string(finished) + " of 8 points finished and kept"));
    const auto rerun = run_cli("sweep --spec spec.yaml --out out --no-plots", d.string());
    INFO(rerun.output);
    CHECK(rerun.exit_code == 0);
    CHECK_THAT(rerun.output, Catch::Contains(std::to_string(finished) + " of 8 points already finished"));
    const auto rows = read_csv((d / "out" / "sweep.csv").string());
    REQUIRE(rows.size() == 8);
    for (const auto& row : rows) CHECK(row.at("status") == "ok");
    // the same as an uninterrupted sweep
    REQUIRE(run_cli("sweep --spec spec.yaml --out straight --no-plots", d.string()).exit_code == 0);
    CHECK(read_csv_no_wall(d / "out/sweep.csv") == read_csv_no_wall(d / "straight/sweep.csv"));
    fs::remove_all(d);
}

TEST_CASE("Ctrl-C twice: the second signal ends the sweep at once and leaves no point output without its status")
{
    const auto d = scratch("sigint2");
    write_text(d / "spec.yaml", kEightPoints);
    const pid_t pid = start_sweep_and_wait_for_two_points(d);
    // Two different signals, so that the second is not merged into the first,
    // both pending while the sweep is stopped: it takes SIGINT (the lower
    // number) first and SIGTERM at once after it, however loaded the machine
    // (the exit code says which signal ended it).
    kill(pid, SIGSTOP);
    kill(pid, SIGINT);
    kill(pid, SIGTERM);
    kill(pid, SIGCONT);
    CHECK(exit_code_of(pid) == 143);
    const int finished = finished_points_without_half_written_ones(d);
    CHECK(finished >= 2);
    CHECK(finished < 8);
    // no point process is left running on its own to write more
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    CHECK(finished_points_without_half_written_ones(d) == finished);
    const auto rerun = run_cli("sweep --spec spec.yaml --out out --no-plots", d.string());
    INFO(rerun.output);
    CHECK(rerun.exit_code == 0);
    fs::remove_all(d);
}

namespace {

// The process whose stderr is `file` (a sweep point writes its own stderr.txt),
// or -1.
pid_t process_writing_stderr_to(const fs::path& file)
{
    std::error_code ec;
    for (const auto& e : fs::directory_iterator("/proc", ec)) {
        const std::string name = e.path().filename().string();
        if (name.empty() || name.find_first_not_of("0123456789") != std::string::npos) continue;
        const auto target = fs::read_symlink(e.path() / "fd" / "2", ec);
        if (!ec && target == file) return pid_t(std::stol(name));
    }
    return -1;
}

}  // namespace

TEST_CASE("crash: a point killed by a signal is a failed row naming the signal - the others still run (forked and "
          "fresh processes)")
{
    for (const std::string mode : {"", "--fresh-processes"}) {
        INFO("mode: " << (mode.empty() ? "forked (default)" : mode));
        const auto d = scratch("crash");
        // Point 0001 would run for minutes: it is killed with SIGSEGV once it runs.
        write_text(d / "spec.yaml", "set: {array.width: 40, array.height: 30, tuner.policy: fixed}\n"
                                    "grid: {run.frames: [2, 1000000, 2]}\ntimeout: 120\n");
        std::vector<std::string> args = {
            SEHDR_BINARY, "sweep",      "--spec", (d / "spec.yaml").string(), "--out", (d / "out").string(), "--jobs",
            "1",          "--no-plots", "--quiet"};
        if (!mode.empty()) args.push_back(mode);
        std::vector<char*> argv;
        argv.reserve(args.size() + 1);
        for (auto& a : args) argv.push_back(a.data());
        argv.push_back(nullptr);
        // Under AddressSanitizer the point's own SEGV handler would report the signal and exit
        // with a code instead of dying by it; the point must die by the signal, as an
        // uninstrumented crash does (the option means nothing to a normal build).
        std::vector<std::string> env_text;
        bool asan_set = false;
        for (char** e = environ; *e != nullptr; ++e) {
            std::string v = *e;
            if (v.rfind("ASAN_OPTIONS=", 0) == 0) {
                v += ":handle_segv=0";
                asan_set = true;
            }
            env_text.push_back(v);
        }
        if (!asan_set) env_text.emplace_back("ASAN_OPTIONS=handle_segv=0");
        std::vector<char*> envp;
        envp.reserve(env_text.size() + 1);
        for (auto& v : env_text) envp.push_back(v.data());
        envp.push_back(nullptr);
        pid_t sweep = -1;
        REQUIRE(posix_spawn(&sweep, argv[0], nullptr, nullptr, argv.data(), envp.data()) == 0);
        const fs::path err = d / "out/points/0001/stderr.txt";
        pid_t point = -1;
        const auto t0 = std::chrono::steady_clock::now();
        while (point < 0 && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(60)) {
            std::this_thread::sleep_for(std::chrono::milliseconds(5));
            if (fs::exists(err)) point = process_writing_stderr_to(fs::canonical(err));
        }
        CHECK(point > 0);
        if (point > 0) kill(point, SIGSEGV);
        CHECK(exit_code_of(sweep) == 3);
        const auto rows = read_csv((d / "out" / "sweep.csv").string());
        REQUIRE(rows.size() == 3);
        CHECK(rows[0].at("status") == "ok");
        CHECK(rows[1].at("status") == "failed");
        CHECK_THAT(rows[1].at("error"), Catch::Contains("crashed") && Catch::Contains("SIGSEGV"));
        CHECK(rows[2].at("status") == "ok");
        fs::remove_all(d);
    }
}

TEST_CASE("GNU parallel engine gives the local engine sweep.csv (except wall_s)")
{
    const auto d = scratch("parallel");
    write_text(d / "spec.yaml", kSpec);
    REQUIRE(run_cli("sweep --spec spec.yaml --out local --no-plots", d.string()).exit_code == 3);
    const auto r = run_cli("sweep --spec spec.yaml --out par --engine parallel --jobs 2 --no-plots", d.string());
    INFO(r.output);
    CHECK(r.exit_code == 3);
    CHECK(fs::exists(d / "par/parallel.joblog"));
    CHECK(read_csv_no_wall(d / "par/sweep.csv") == read_csv_no_wall(d / "local/sweep.csv"));
    fs::remove_all(d);
}

TEST_CASE("Slurm engine on a throwaway single-node cluster (sbatch --array concurrency limit --gather) equals local")
{
    if (geteuid() != 0) {
        WARN("SKIPPED: the Slurm engine test starts munged, slurmctld and slurmd and needs root");
        return;
    }
    const auto d = scratch("slurm");
    write_text(d / "spec.yaml", kSpec);
    {
        SlurmTestCluster cluster(d / "cluster");  // stopped when this block ends, however it ends
        if (!cluster.up()) {
            FAIL("the throwaway Slurm cluster did not start:\n" << cluster.log());
        }
        REQUIRE(run_cli("sweep --spec spec.yaml --out local --no-plots", d.string()).exit_code == 3);
        // submit and return, then wait for the array and gather
        const std::string env = "SLURM_CONF='" + cluster.conf().string() + "' ";
        const auto sub =
            run_cli_env(env, "sweep --spec spec.yaml --out sl --engine slurm --jobs 2 --no-plots", d.string());
        INFO(sub.output);
        REQUIRE(sub.exit_code == 0);
        CHECK_THAT(sub.output, Catch::Contains("--gather"));
        CHECK_THAT(read_text(d / "sl/slurm/point.sbatch"), Catch::Contains("--run-point"));
        REQUIRE(cluster.wait_idle(std::chrono::seconds(300)));
        const auto g = run_cli_env(env, "sweep --gather sl --no-plots", d.string());
        INFO(g.output);
        CHECK(g.exit_code == 3);
        CHECK(read_csv_no_wall(d / "sl/sweep.csv") == read_csv_no_wall(d / "local/sweep.csv"));
    }
    fs::remove_all(d);
}

TEST_CASE("Slurm engine: Ctrl-C while waiting for the array (--wait) cancels it and keeps the finished points")
{
    if (geteuid() != 0) {
        WARN("SKIPPED: the Slurm engine test starts munged, slurmctld and slurmd and needs root");
        return;
    }
    const auto d = scratch("slurm-sigint");
    // Points long enough that the array is still running when the signal comes.
    write_text(d / "spec.yaml", "set: {run.frames: 30, array.width: 80, array.height: 60, tuner.policy: fixed}\n"
                                "grid: {sequencer.t_adj: {from: 0, to: 0.007, step: 0.001}}\n");
    {
        SlurmTestCluster cluster(d / "cluster");
        if (!cluster.up()) {
            FAIL("the throwaway Slurm cluster did not start:\n" << cluster.log());
        }
        setenv("SLURM_CONF", cluster.conf().c_str(), 1);  // for the sweep started below
        const pid_t pid = start_sweep_and_wait_for_two_points(d, {"--engine", "slurm", "--wait"});
        kill(pid, SIGINT);
        CHECK(exit_code_of(pid) == 130);
        CHECK_THAT(read_text(d / "stderr.txt"), Catch::Contains("cancelled Slurm job"));
        // An array left running would finish all eight points before the queue empties.
        REQUIRE(cluster.wait_idle(std::chrono::seconds(120)));
        const int finished = finished_points_without_half_written_ones(d);
        CHECK(finished >= 2);
        CHECK(finished < 8);
    }
    const auto rerun = run_cli("sweep --spec spec.yaml --out out --no-plots", d.string());
    INFO(rerun.output);
    CHECK(rerun.exit_code == 0);
    fs::remove_all(d);
}
