#include "app/fork_server.hpp"

#include "app/interrupts.hpp"

#include <fmt/format.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <fcntl.h>
#include <filesystem>
#include <initializer_list>
#include <iostream>
#include <malloc.h>
#include <memory>
#include <optional>
#include <poll.h>
#include <spawn.h>
#include <sys/mman.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <tbb/cache_aligned_allocator.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <unistd.h>

extern char** environ;

namespace sehdr::app {

namespace {

// The server's end of the socket, fixed so that the children know what to close.
constexpr int kServerFd = 3;
// Both ends are first moved above the standard streams and the server's fd.
constexpr int kFirstFreeFd = 10;
// Set with LD_BIND_NOW when the sweep's environment had no LD_BIND_NOW of its own.
constexpr const char* kBindNowMarker = "SEHDR_FORK_SERVER_BIND_NOW";

bool write_full(int fd, const void* data, std::size_t n)
{
    const char* p = static_cast<const char*>(data);
    while (n > 0) {
        const ssize_t w = ::send(fd, p, n, MSG_NOSIGNAL);  // a dead peer is an error, not SIGPIPE
        if (w < 0 && errno == EINTR) continue;
        if (w <= 0) return false;
        p += w;
        n -= std::size_t(w);
    }
    return true;
}

// A request: a count, then each field as a length and its bytes.
bool send_fields(int fd, const std::vector<std::string>& fields)
{
    std::string msg;
    const auto put = [&](std::uint32_t v) { msg.append(reinterpret_cast<const char*>(&v), sizeof v); };
    put(std::uint32_t(fields.size()));
    for (const auto& f : fields) {
        put(std::uint32_t(f.size()));
        msg += f;
    }
    return write_full(fd, msg.data(), msg.size());
}

bool read_fields(int fd, std::vector<std::string>& fields)
{
    std::uint32_t n = 0;
    if (!read_full(fd, &n, sizeof n) || n > 100000) return false;
    fields.assign(n, std::string());
    for (auto& f : fields) {
        std::uint32_t len = 0;
        if (!read_full(fd, &len, sizeof len) || len > (1u << 24)) return false;
        f.resize(len);
        if (len > 0 && !read_full(fd, f.data(), len)) return false;
    }
    return true;
}

// Request layout: stdout file, stderr file ("" = inherit; equal = shared),
// stdin "null" or "inherit", working directory ("" = the server's), argv...
constexpr std::size_t kHeaderFields = 4;

int open_out(const std::string& path) { return ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644); }

[[noreturn]] void child_fail(const std::string& what)
{
    const std::string msg = fmt::format("sehdr: error: {}: {}\n", what, std::strerror(errno));
    (void)!::write(2, msg.data(), msg.size());
    _exit(127);
}

// In the forked child: the same start a posix_spawn of `sehdr` would give
// (streams, working directory, default signal handling), then the command line.
[[noreturn]] void run_child(std::vector<std::string>& f, const CliMain& cli_main)
{
    ::close(kServerFd);
    struct sigaction sa {};
    sa.sa_handler = SIG_DFL;
    sigemptyset(&sa.sa_mask);
    for (int sig : {SIGINT, SIGHUP, SIGTERM, SIGPIPE}) sigaction(sig, &sa, nullptr);
    sigset_t none;
    sigemptyset(&none);
    sigprocmask(SIG_SETMASK, &none, nullptr);

    if (f[2] == "null") {
        const int in = ::open("/dev/null", O_RDONLY);
        if (in < 0) child_fail("cannot open /dev/null");
        ::dup2(in, 0);
        ::close(in);
    }
    if (!f[0].empty()) {
        const int out = open_out(f[0]);
        if (out < 0) child_fail("cannot write " + f[0]);
        ::dup2(out, 1);
        ::close(out);
    }
    if (!f[1].empty()) {
        if (f[1] == f[0]) {
            ::dup2(1, 2);
        } else {
            const int err = open_out(f[1]);
            if (err < 0) child_fail("cannot write " + f[1]);
            ::dup2(err, 2);
            ::close(err);
        }
    }
    if (!f[3].empty() && ::chdir(f[3].c_str()) != 0) child_fail("cannot enter " + f[3]);

    std::vector<char*> argv;
    for (std::size_t i = kHeaderFields; i < f.size(); ++i) argv.push_back(f[i].data());
    argv.push_back(nullptr);
    int rc = 1;
    try {
        rc = cli_main(int(argv.size()) - 1, argv.data());
    } catch (const std::exception& e) {
        std::fprintf(stderr, "sehdr: error: %s\n", e.what());
    } catch (...) {
        std::fprintf(stderr, "sehdr: error: unknown exception\n");
    }
    // The command has committed its outputs (or reported its failure) before
    // returning, and nothing of a point's result is left to exit handlers or
    // static destructors: flush the standard streams and end at once, leaving
    // the memory to the kernel instead of tearing down SystemC, TBB and the
    // planes object by object (several ms a point).
    std::cout.flush();
    std::cerr.flush();
    std::fflush(nullptr);
    _exit(rc);
}

// The allocations that shape the heap, through volatile pointers: the
// compiler may delete a malloc whose result is unused and a malloc/free pair
// (GCC did both, which left no pool and no filler, so a child's first planes
// took 4 kB pages below the huge region: ~500 faults a point).
void* volatile heap_grow = nullptr;
void* volatile heap_pool = nullptr;
void* volatile heap_filler = nullptr;

void prepare_children_heap_impl()
{
    constexpr std::size_t reserve = std::size_t(256) << 20;  // address space, not memory
    mallopt(M_MMAP_THRESHOLD, int(reserve / 4));
    mallopt(M_TRIM_THRESHOLD, int(reserve));
    mallopt(M_TOP_PAD, int(reserve));
    constexpr std::size_t grow = std::size_t(1) << 20;
    heap_grow = malloc(grow);  // extends the heap by this and the top pad
    const auto at = reinterpret_cast<std::uintptr_t>(heap_grow);
    free(heap_grow);  // untouched but its first page and the top chunk's header after it
    // The huge pages start at the first 2 MB boundary above that header (a
    // boundary below it, half the time, left its 2 MB on 4 kB pages in every
    // child of the server: ~500 faults a point); below it, a pool for the
    // server's own small allocations and a filler.  The filler, kept and never
    // touched, makes the children's large allocations start at the boundary;
    // the pool, freed behind the filler, keeps the server's requests out of
    // the huge region (one 4 kB page touched there would make its whole 2 MB
    // fault 4 kB at a time in every child: ~400 faults a point).
    constexpr std::uintptr_t huge = std::uintptr_t(2) << 20;
    constexpr std::size_t pool = std::size_t(256) << 10;
    const auto start = (at + grow + 4096 + huge - 1) & ~(huge - 1);
    heap_pool = malloc(pool);
    const auto pool_end = reinterpret_cast<std::uintptr_t>(heap_pool) + pool;
    if (!heap_filler && start > pool_end + 64) heap_filler = malloc(start - pool_end - 32);  // kept for good
    free(heap_pool);
    const auto end = reinterpret_cast<std::uintptr_t>(sbrk(0)) & ~(huge - 1);
    // Only where these allocations really came from the brk heap just extended
    // (not, say, from a sanitizer's allocator elsewhere in the address space).
    if (end > start && end - start <= reserve + 2 * huge)
        // NOLINTNEXTLINE(performance-no-int-to-ptr): an address range computed from sbrk
        madvise(reinterpret_cast<void*>(start), end - start, MADV_HUGEPAGE);
}

// TBB creates its scheduler (market, the main thread's arena and dispatcher,
// the thread-pool server, after a failed search of the library path for
// libirml.so.1) on the first parallel loop of a process: done here, once, with
// parallelism 1, so that no worker thread is started (fork keeps only the
// calling thread); each child inherits it and starts its own workers on
// demand, as a fresh process does.
void warm_up_tbb_scheduler()
{
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    tbb::parallel_for(0, 1, [](int) {});
}

// Threads of this process (/proc/self/status), 0 if unknown.
int thread_count()
{
    std::FILE* f = std::fopen("/proc/self/status", "r");
    if (!f) return 0;
    char line[256];
    int n = 0;
    while (std::fgets(line, sizeof line, f))
        if (std::sscanf(line, "Threads: %d", &n) == 1) break;
    std::fclose(f);
    return n;
}

}  // namespace

// Page faults are most of a short run's cost outside its simulation (a run
// touches ~20 MB of fresh planes, 4 kB a fault).  The children's large
// allocations are steered to one heap region advised for transparent huge
// pages (2 MB a fault), reserved here but left untouched, so that fork copies
// nothing of it: the children's heap grows into it (no mmap per plane, no trim
// back to the kernel).  Where the kernel gives no huge pages it is the usual heap.
void prepare_heap_for_planes() { prepare_children_heap_impl(); }

int serve_forks(const CliMain& cli_main)
{
    // A Ctrl-C on the terminal reaches the whole process group: the children
    // handle it (they clean up their partial outputs); the server lives on to
    // report how they ended, and stops when the sweep closes its socket.
    std::signal(SIGINT, SIG_IGN);
    std::signal(SIGHUP, SIG_IGN);
    // Started with LD_BIND_NOW (ForkLauncher::start): every symbol is bound
    // here, once, not looked up again by each child on its first calls.  The
    // children get the environment the sweep has.
    if (std::getenv(kBindNowMarker)) {
        ::unsetenv("LD_BIND_NOW");
        ::unsetenv(kBindNowMarker);
    }
    prepare_heap_for_planes();
    // TBB loads and initialises its scalable allocator on first use: once here
    // (no thread is started by it), not in every child.
    {
        tbb::cache_aligned_allocator<char> a;
        a.deallocate(a.allocate(64), 64);
    }
    warm_up_tbb_scheduler();
    // A server with a second thread would fork children whose TBB expects a
    // worker that is not there: refuse to serve; the sweep then starts its
    // points as fresh processes (ForkLauncher::run).
    if (thread_count() > 1) {
        std::fprintf(stderr, "sehdr: fork server: a thread was started during the warm-up; not serving\n");
        return 1;
    }
    std::vector<std::string> fields;
    while (read_fields(kServerFd, fields)) {
        if (fields.size() <= kHeaderFields) return 2;
        const pid_t pid = ::fork();
        if (pid == 0) run_child(fields, cli_main);
        const std::int32_t reply = pid > 0 ? std::int32_t(pid) : -std::int32_t(errno);
        if (!write_full(kServerFd, &reply, sizeof reply)) return 1;
        if (pid < 0) continue;
        int status = 0;
        while (::waitpid(pid, &status, 0) < 0)
            if (errno != EINTR) return 1;
        const std::int32_t st = status;
        if (!write_full(kServerFd, &st, sizeof st)) return 1;
    }
    return 0;
}

ForkLauncher::~ForkLauncher() { stop(); }

bool ForkLauncher::start()
{
    int sv[2];
    if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, sv) != 0) return false;
    int mine = ::fcntl(sv[0], F_DUPFD_CLOEXEC, kFirstFreeFd);
    int theirs = ::fcntl(sv[1], F_DUPFD_CLOEXEC, kFirstFreeFd);
    ::close(sv[0]);
    ::close(sv[1]);
    if (mine < 0 || theirs < 0) {
        if (mine >= 0) ::close(mine);
        if (theirs >= 0) ::close(theirs);
        return false;
    }
    // The very program this sweep runs, even if its file was replaced since.
    const std::string self = std::filesystem::exists("/proc/self/exe") ? "/proc/self/exe" : self_executable().string();
    std::vector<std::string> args_s = {self, kForkServerArg};
    std::vector<char*> args;
    args.reserve(args_s.size() + 1);
    for (auto& a : args_s) args.push_back(a.data());
    args.push_back(nullptr);

    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_adddup2(&fa, theirs, kServerFd);
    posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
    const ChildSpawnAttr attr;
    std::vector<char*> env;
    for (char** e = environ; *e; ++e) env.push_back(*e);
    std::string bind_now = "LD_BIND_NOW=1", marker = std::string(kBindNowMarker) + "=1";
    if (!std::getenv("LD_BIND_NOW")) env.insert(env.end(), {bind_now.data(), marker.data()});
    env.push_back(nullptr);
    pid_t pid = -1;
    int rc = 0;
    {
        InterruptGuard hold;  // an interrupt kills the server too
        rc = posix_spawn(&pid, args[0], &fa, attr.get(), args.data(), env.data());
        if (rc == 0) note_child(pid);
    }
    posix_spawn_file_actions_destroy(&fa);
    ::close(theirs);
    if (rc != 0) {
        ::close(mine);
        return false;
    }
    server_ = pid;
    to_server_ = from_server_ = mine;
    return true;
}

void ForkLauncher::stop()
{
    if (server_ <= 0) return;
    ::close(to_server_);  // end of file: the server exits
    to_server_ = from_server_ = -1;
    int status = 0;
    while (::waitpid(server_, &status, 0) < 0 && errno == EINTR) {}
    forget_child(server_);
    server_ = -1;
}

SpawnResult ForkLauncher::run(const std::vector<std::string>& argv, const SpawnOptions& opt)
{
    if (argv.empty() || !opt.extra_env.empty() || failed_) return run_process(argv, opt);
    if (server_ <= 0 && !start()) {
        failed_ = true;
        return run_process(argv, opt);
    }
    std::vector<std::string> fields = {opt.stdout_file ? opt.stdout_file->string() : std::string(),
                                       opt.stderr_file ? opt.stderr_file->string() : std::string(),
                                       opt.stdin_null ? "null" : "inherit",
                                       opt.cwd ? opt.cwd->string() : std::string()};
    fields.insert(fields.end(), argv.begin(), argv.end());

    SpawnResult r;
    const auto t0 = std::chrono::steady_clock::now();
    std::int32_t pid = 0;
    {
        InterruptGuard hold;  // registered before any interrupt is handled, as run_process does
        if (!send_fields(to_server_, fields) || !read_full(from_server_, &pid, sizeof pid)) {
            pid = 0;
        } else if (pid > 0) {
            note_child(pid);
        }
    }
    if (pid == 0) {  // the server died between two points: a fresh one next time, this one as before
        stop();
        return run_process(argv, opt);
    }
    if (pid < 0) {
        r.error = fmt::format("fork: {}", std::strerror(-pid));
        return r;
    }
    r.started = true;

    std::int32_t status = 0;
    bool term_sent = false, have_status = false;
    std::chrono::steady_clock::time_point term_time;
    const bool watch = opt.timeout || opt.cancel;
    for (;;) {
        pollfd p{from_server_, POLLIN, 0};
        const int n = ::poll(&p, 1, watch ? 20 : -1);
        if (n < 0 && errno != EINTR) break;
        if (n > 0) {
            have_status = read_full(from_server_, &status, sizeof status);
            break;
        }
        const auto now = std::chrono::steady_clock::now();
        if (!term_sent && opt.cancel && opt.cancel->load()) {
            ::kill(pid, SIGTERM);
            term_sent = true;
            term_time = now;
            r.cancelled = true;
        } else if (!term_sent && opt.timeout && now - t0 > *opt.timeout) {
            ::kill(pid, SIGTERM);
            term_sent = true;
            term_time = now;
            r.timed_out = true;
        } else if (term_sent && now - term_time > std::chrono::seconds(2)) {
            ::kill(pid, SIGKILL);
        }
    }
    r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!have_status) {
        // The server went away while the child ran: its end is unknown; make sure it ends.
        ::kill(pid, SIGKILL);
        forget_child(pid);
        stop();
        if (opt.cancel && opt.cancel->load()) {
            r.cancelled = true;
            return r;
        }
        r.started = false;
        r.error = "the fork server ended while the point ran";
        return r;
    }
    forget_child(pid);
    if (WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
    if (WIFSIGNALED(status)) r.signal = WTERMSIG(status);
    return r;
}

}  // namespace sehdr::app
