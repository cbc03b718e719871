// Running another program without a shell.
//
// User text (paths, keys, values) must never reach /bin/sh: every child is
// started with an argument vector through posix_spawn, its standard streams
// optionally redirected to files, and its end reported precisely (exit code,
// signal or time-out) so that callers can turn a failure into a failed run.
#pragma once

#include <atomic>
#include <chrono>
#include <cstddef>
#include <filesystem>
#include <optional>
#include <spawn.h>
#include <string>
#include <vector>

namespace sehdr::app {

struct SpawnOptions {
    std::optional<std::filesystem::path> stdout_file;      // truncated; default: inherit
    std::optional<std::filesystem::path> stderr_file;      // may equal stdout_file (then shared)
    bool stdin_null = true;                                // children never read the user's terminal
    std::optional<std::filesystem::path> cwd;              // working directory of the child
    std::optional<std::chrono::duration<double>> timeout;  // then SIGTERM, 2 s later SIGKILL
    std::vector<std::string> extra_env;                    // "NAME=VALUE" added to the environment
    const std::atomic<bool>* cancel = nullptr;             // when it turns true: SIGTERM, 2 s later SIGKILL
};

struct SpawnResult {
    bool started = false;  // false: the program could not be started (see error)
    bool timed_out = false;
    bool cancelled = false;  // stopped because SpawnOptions::cancel turned true
    int exit_code = -1;      // valid when exited
    int signal = 0;          // non-zero when the child died of a signal
    double wall_s = 0.0;
    std::string error;  // why it did not start, or a one-line description of the failure

    bool ok() const { return started && !timed_out && signal == 0 && exit_code == 0; }
    std::string describe() const;  // "exit code 3", "killed by signal 9 (SIGKILL)", "timed out after 5 s"
};

// posix_spawn attributes every child of sehdr starts with: default signal
// dispositions and no blocked signals, whatever handlers and mask the parent
// has installed (a sweep catches SIGINT; its workers block signals).
class ChildSpawnAttr {
public:
    ChildSpawnAttr();
    ~ChildSpawnAttr();
    ChildSpawnAttr(const ChildSpawnAttr&) = delete;
    ChildSpawnAttr& operator=(const ChildSpawnAttr&) = delete;
    const posix_spawnattr_t* get() const { return &attr_; }

private:
    posix_spawnattr_t attr_;
};

// Starts argv[0] (searched in PATH when it has no '/') with argv, waits for it.
SpawnResult run_process(const std::vector<std::string>& argv, const SpawnOptions& opt = {});

// Reads exactly n bytes from fd, retrying after signals; false at end of file or on an error.
bool read_full(int fd, void* data, std::size_t n);

// Absolute path of the running executable (/proc/self/exe), for children that are
// this program again (e.g. one `sehdr run` per sweep point).
std::filesystem::path self_executable();

}  // namespace sehdr::app
