// Helpers of the sweep tests: scratch directories, CSV comparison without the
// wall-clock column, and the throwaway Slurm cluster (started by the script
// the project ships, stopped when the test ends, however it ends).
#pragma once

#include "cli_support.hpp"
#include "csv_reader.hpp"
#include "sc_test_support.hpp"

#include <chrono>
#include <cstdio>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/file.h>
#include <thread>
#include <unistd.h>
#include <vector>

namespace sehdr::testing {

inline std::filesystem::path scratch(const std::string& name)
{
    auto d = std::filesystem::temp_directory_path() / ("sehdr-sweep-test-" + name + "-" + std::to_string(::getpid()));
    std::filesystem::remove_all(d);
    std::filesystem::create_directories(d);
    return remove_on_success(d);
}

inline std::string read_text(const std::filesystem::path& p)
{
    std::ifstream in(p, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

inline std::vector<std::string> csv_header(const std::filesystem::path& p)
{
    std::ifstream in(p);
    std::string line, cell;
    std::getline(in, line);
    std::vector<std::string> cols;
    for (std::stringstream ss(line); std::getline(ss, cell, ',');) cols.push_back(cell);
    return cols;
}

// sweep.csv without wall_s: what every engine must agree on.
inline std::vector<CsvRow> read_csv_no_wall(const std::filesystem::path& p)
{
    auto rows = read_csv(p.string());
    for (auto& r : rows) r.erase("wall_s");
    return rows;
}

inline std::string fmt_id(int i)
{
    char b[16];
    std::snprintf(b, sizeof b, "%04d", i);
    return b;
}

inline CliResult run_cli_env(const std::string& env_prefix, const std::string& args, const std::string& cwd)
{
    const std::string cmd = "cd '" + cwd + "' && " + env_prefix + std::string(SEHDR_BINARY) + " " + args + " 2>&1";
    CliResult r{-1, {}};
    FILE* p = popen(cmd.c_str(), "r");
    if (!p) return r;
    char buf[4096];
    std::size_t n;
    while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.output.append(buf, n);
    const int st = pclose(p);
    r.exit_code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    return r;
}

class SlurmTestCluster {
public:
    explicit SlurmTestCluster(std::filesystem::path state) : state_(std::move(state))
    {
        // One throwaway cluster at a time on this machine (ctest -j runs the
        // Slurm tests side by side otherwise); the lock goes with the process.
        lock_fd_ = ::open("/tmp/sehdr-slurm-test-cluster.lock", O_RDWR | O_CREAT | O_CLOEXEC, 0666);
        if (lock_fd_ >= 0) ::flock(lock_fd_, LOCK_EX);
        const auto r = sh("'" + script() + "' start '" + state_.string() + "'");
        log_ = r.output;
        up_ = r.exit_code == 0;
    }
    ~SlurmTestCluster()
    {
        sh("'" + script() + "' stop '" + state_.string() + "'");
        if (lock_fd_ >= 0) ::close(lock_fd_);
    }
    SlurmTestCluster(const SlurmTestCluster&) = delete;
    SlurmTestCluster& operator=(const SlurmTestCluster&) = delete;

    bool up() const { return up_; }
    const std::string& log() const { return log_; }
    std::filesystem::path conf() const { return state_ / "slurm.conf"; }

    // Waits until no job of the cluster is pending or running.
    bool wait_idle(std::chrono::seconds limit) const
    {
        const auto t0 = std::chrono::steady_clock::now();
        while (std::chrono::steady_clock::now() - t0 < limit) {
            const auto q = sh("SLURM_CONF='" + conf().string() + "' squeue -h -o %i");
            if (q.exit_code == 0 && q.output.find_first_not_of(" \n") == std::string::npos) return true;
            std::this_thread::sleep_for(std::chrono::milliseconds(500));
        }
        return false;
    }

private:
    static std::string script() { return std::string(SEHDR_SOURCE_DIR) + "/scripts/slurm_test_cluster.sh"; }
    static CliResult sh(const std::string& cmd)
    {
        CliResult r{-1, {}};
        FILE* p = popen((cmd + " 2>&1").c_str(), "r");
        if (!p) return r;
        char buf[4096];
        std::size_t n;
        while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.output.append(buf, n);
        const int st = pclose(p);
        r.exit_code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
        return r;
    }
    std::filesystem::path state_;
    std::string log_;
    bool up_ = false;
    int lock_fd_ = -1;
};

}  // namespace sehdr::testing
