#include "app/subprocess.hpp"

#include "app/interrupts.hpp"

#include <fmt/format.h>

#include <cerrno>
#include <csignal>
#include <cstring>
#include <fcntl.h>
#include <memory>
#include <spawn.h>
#include <stdexcept>
#include <sys/wait.h>
#include <system_error>
#include <thread>
#include <unistd.h>

extern char** environ;

namespace sehdr::app {

namespace {

std::string signal_name(int sig)
{
    const char* abbrev = sigabbrev_np(sig);
    return abbrev ? fmt::format("SIG{}", abbrev) : fmt::format("signal {}", sig);
}

class FileActions {
public:
    FileActions() { posix_spawn_file_actions_init(&fa_); }
    ~FileActions() { posix_spawn_file_actions_destroy(&fa_); }
    FileActions(const FileActions&) = delete;
    FileActions& operator=(const FileActions&) = delete;
    posix_spawn_file_actions_t* get() { return &fa_; }

private:
    posix_spawn_file_actions_t fa_;
};

}  // namespace

ChildSpawnAttr::ChildSpawnAttr()
{
    posix_spawnattr_init(&attr_);
    sigset_t all, none;
    sigfillset(&all);
    sigemptyset(&none);
    posix_spawnattr_setsigdefault(&attr_, &all);
    posix_spawnattr_setsigmask(&attr_, &none);
    posix_spawnattr_setflags(&attr_, POSIX_SPAWN_SETSIGDEF | POSIX_SPAWN_SETSIGMASK);
}

ChildSpawnAttr::~ChildSpawnAttr() { posix_spawnattr_destroy(&attr_); }

std::string SpawnResult::describe() const
{
    if (!started) return fmt::format("could not start: {}", error);
    if (cancelled) return "stopped (interrupted)";
    if (timed_out) return fmt::format("timed out after {:.3g} s", wall_s);
    if (signal != 0) return fmt::format("killed by signal {} ({})", signal, signal_name(signal));
    return fmt::format("exit code {}", exit_code);
}

SpawnResult run_process(const std::vector<std::string>& argv, const SpawnOptions& opt)
{
    SpawnResult r;
    if (argv.empty()) {
        r.error = "empty argument vector";
        return r;
    }
    std::vector<char*> args;
    args.reserve(argv.size() + 1);
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);

    std::vector<std::string> env_store;
    for (char** e = environ; *e; ++e) env_store.emplace_back(*e);
    for (const auto& e : opt.extra_env) env_store.push_back(e);
    std::vector<char*> envp;
    envp.reserve(env_store.size() + 1);
    for (auto& e : env_store) envp.push_back(e.data());
    envp.push_back(nullptr);

    FileActions fa;
    if (opt.stdin_null) posix_spawn_file_actions_addopen(fa.get(), 0, "/dev/null", O_RDONLY, 0);
    const int out_flags = O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC;
    if (opt.stdout_file)
        posix_spawn_file_actions_addopen(fa.get(), 1, opt.stdout_file->c_str(), out_flags & ~O_CLOEXEC, 0644);
    if (opt.stderr_file) {
        if (opt.stdout_file && *opt.stderr_file == *opt.stdout_file)
            posix_spawn_file_actions_adddup2(fa.get(), 1, 2);
        else
            posix_spawn_file_actions_addopen(fa.get(), 2, opt.stderr_file->c_str(), out_flags & ~O_CLOEXEC, 0644);
    }
    if (opt.cwd) posix_spawn_file_actions_addchdir_np(fa.get(), opt.cwd->c_str());

    const ChildSpawnAttr attr;
    const auto t0 = std::chrono::steady_clock::now();
    pid_t pid = -1;
    int rc = 0;
    {
        InterruptGuard hold;  // an interrupt terminates the child too: register it before any signal is handled
        rc = argv[0].find('/') == std::string::npos
                 ? posix_spawnp(&pid, args[0], fa.get(), attr.get(), args.data(), envp.data())
                 : posix_spawn(&pid, args[0], fa.get(), attr.get(), args.data(), envp.data());
        if (rc == 0) note_child(pid);
    }
    if (rc != 0) {
        r.error = fmt::format("{}: {}", argv[0], std::strerror(rc));
        return r;
    }
    r.started = true;

    int status = 0;
    bool term_sent = false;
    std::chrono::steady_clock::time_point term_time;
    for (;;) {
        const pid_t w = waitpid(pid, &status, opt.timeout || opt.cancel ? WNOHANG : 0);
        if (w == pid) break;
        if (w < 0) {
            if (errno == EINTR) continue;
            r.error = fmt::format("waitpid: {}", std::strerror(errno));
            r.started = false;
            forget_child(pid);
            return r;
        }
        const auto now = std::chrono::steady_clock::now();
        if (!term_sent && opt.cancel && opt.cancel->load()) {
            kill(pid, SIGTERM);
            term_sent = true;
            term_time = now;
            r.cancelled = true;
        } else if (!term_sent && opt.timeout && now - t0 > *opt.timeout) {
            kill(pid, SIGTERM);
            term_sent = true;
            term_time = now;
            r.timed_out = true;
        } else if (term_sent && now - term_time > std::chrono::seconds(2)) {
            kill(pid, SIGKILL);
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    forget_child(pid);
    r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
    if (WIFSIGNALED(status)) r.signal = WTERMSIG(status);
    return r;
}

std::filesystem::path self_executable()
{
    std::error_code ec;
    auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
    if (ec) throw std::runtime_error("cannot resolve /proc/self/exe: " + ec.message());
    return p;
}

bool read_full(int fd, void* data, std::size_t n)
{
    char* p = static_cast<char*>(data);
    while (n > 0) {
        const ssize_t r = ::read(fd, p, n);
        if (r < 0 && errno == EINTR) continue;
        if (r <= 0) return false;
        p += r;
        n -= std::size_t(r);
    }
    return true;
}

}  // namespace sehdr::app
