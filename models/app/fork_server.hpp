// Starting sweep points without paying for the dynamic loader every time.
//
// A fresh `sehdr` process spends tens of milliseconds before main: loading and
// relocating its shared libraries and running their static initialisers
// (SystemC's alone zero-fills a 3 MB heap).  For a ten-frame QVGA point that is
// a large share of the point.  The local sweep engine therefore starts, per
// worker, one idle `sehdr` (the fork server) that has done all of that once,
// and asks it for each point: the server forks, and the child runs the
// point's `sehdr run` argument vector through the same command-line entry
// point as a fresh process would, with its streams redirected and its working
// directory set, then exits.  Each point is still one process running one
// `sehdr run` (SystemC elaborates once per process); only the exec is saved.
//
// The server is single-threaded (fork keeps only the calling thread, so it must
// hold no locks and no thread pools): it never runs a simulation itself.
#pragma once

#include "app/subprocess.hpp"

#include <functional>
#include <string>
#include <sys/types.h>
#include <vector>

namespace sehdr::app {

// The command-line entry point the children run: argc/argv as main gets them.
using CliMain = std::function<int(int argc, char** argv)>;

// `sehdr --fork-server`: reads requests on fd 0, answers on fd 1, until end of
// file on fd 0.  Returns the server's exit code.  In a child it never returns.
int serve_forks(const CliMain& cli_main);

// Steers the process's large allocations (the planes) into one heap region
// advised for transparent huge pages: far fewer page faults for a short run.
// Call once, before anything large is allocated.
void prepare_heap_for_planes();

// The hidden argument that turns `sehdr` into a fork server.
inline constexpr const char* kForkServerArg = "--fork-server";

// Client side: one per worker thread (it runs one child at a time).
class ForkLauncher {
public:
    ForkLauncher() = default;
    ~ForkLauncher();
    ForkLauncher(const ForkLauncher&) = delete;
    ForkLauncher& operator=(const ForkLauncher&) = delete;

    // Runs argv (argv[0] is passed through as the child's argv[0]) in a child of
    // the server, with run_process's semantics for the streams, cwd, time-out
    // and cancel.  Falls back to run_process when the server cannot be started
    // or died, or when opt asks for something a fork cannot give (extra_env).
    SpawnResult run(const std::vector<std::string>& argv, const SpawnOptions& opt);

private:
    bool start();
    void stop();
    pid_t server_ = -1;
    int to_server_ = -1, from_server_ = -1;
    bool failed_ = false;  // could not start: every later run falls back
};

}  // namespace sehdr::app
