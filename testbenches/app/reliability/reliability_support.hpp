// Runs the sehdr binary with an argument vector (no shell: the paths under
// test hold quotes and $(...)), and small file-system helpers.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <sys/types.h>

namespace sehdr::testing {

struct Run {
    int exit_code = -1;  // -1 when killed by a signal
    int signal = 0;
    std::string output;  // stdout + stderr
};

// sehdr ARGS... with `extra_env` added to the environment.
Run run_sehdr(const std::vector<std::string>& args, const std::vector<std::string>& extra_env = {});

// Starts sehdr without waiting; output goes to `log`.
pid_t start_sehdr(const std::vector<std::string>& args, const std::filesystem::path& log);
// Waits for `pid`; returns the exit code, or 128 + signal when it died of one.
int wait_sehdr(pid_t pid);

// A fresh scratch directory unique to this process.
std::filesystem::path fresh_dir(const std::string& name);

// Every regular file below `dir`, relative path -> contents.
std::map<std::string, std::string> snapshot(const std::filesystem::path& dir);

// Names in `dir` that look like staging folders (".x.partial-PID", ".x.old-PID").
std::vector<std::string> staging_leftovers(const std::filesystem::path& dir);

std::string read_file(const std::filesystem::path& p);
void write_file(const std::filesystem::path& p, const std::string& s);

// A small, fast run: 16x12 pixels, 2 frames, no plots unless asked.
std::vector<std::string> small_run(const std::filesystem::path& cfg_dir, const std::filesystem::path& out,
                                   bool plots = false);

}  // namespace sehdr::testing
