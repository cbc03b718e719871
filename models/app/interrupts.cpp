#include "app/interrupts.hpp"

#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <map>
#include <mutex>
#include <set>
#include <system_error>
#include <thread>

#include <chrono>
#include <pthread.h>
#include <unistd.h>

namespace fs = std::filesystem;

namespace sehdr::app {

namespace {

// Recursive: a commit holds it while it also registers and forgets paths.
std::recursive_mutex& registry_mutex()
{
    static std::recursive_mutex m;
    return m;
}
std::map<int, fs::path>& paths()
{
    static std::map<int, fs::path> p;
    return p;
}
std::set<pid_t>& children()
{
    static std::set<pid_t> c;
    return c;
}
int next_id = 1;
std::atomic<std::atomic<bool>*> deferred_stop{nullptr};
std::atomic<int> deferred_signal{0};

// Whether `pid` still runs: not gone and not a zombie.  The children include
// grandchildren (a sweep's forked points), so this reads /proc, not waitpid.
bool still_running(pid_t pid)
{
    char path[32];
    std::snprintf(path, sizeof path, "/proc/%d/stat", int(pid));
    std::FILE* f = std::fopen(path, "r");
    if (!f) return false;
    char buf[512];
    const std::size_t n = std::fread(buf, 1, sizeof buf - 1, f);
    std::fclose(f);
    buf[n] = '\0';
    const char* name_end = std::strrchr(buf, ')');  // the state follows the command name
    return name_end && name_end[1] == ' ' && name_end[2] != 'Z' && name_end[2] != 'X';
}

void watch(sigset_t set)
{
    int sig = 0;
    for (;;) {
        while (sigwait(&set, &sig) != 0) {}
        std::atomic<bool>* stop = deferred_stop.load();
        if (stop == nullptr || deferred_signal.load() != 0) break;
        deferred_signal.store(sig);
        stop->store(true);  // the program stops on its own; a second signal ends it here
    }
    std::lock_guard<std::recursive_mutex> lock(registry_mutex());
    for (pid_t c : children()) ::kill(c, SIGKILL);
    // kill returns before the child stops: one in the middle of a rename into a
    // registered path (a sweep point committing its out/) would complete it
    // after the removal below.  Wait until each has stopped (bounded).
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(2);
    for (pid_t c : children())
        while (still_running(c) && std::chrono::steady_clock::now() < deadline)
            std::this_thread::sleep_for(std::chrono::milliseconds(1));
    // Another thread may still be creating a file in a folder being removed
    // (a path it got before the lock): remove until the folder is gone.  It
    // cannot come back: folders are created under the lock (OutputDir::path).
    for (const auto& [id, p] : paths()) {
        std::error_code ec;
        for (int attempt = 0; attempt < 100; ++attempt) {
            fs::remove_all(p, ec);
            if (!fs::exists(p, ec)) break;
        }
    }
    _exit(128 + sig);
}

}  // namespace

void install_interrupt_cleanup()
{
    static std::once_flag once;
    std::call_once(once, [] {
        sigset_t set;
        sigemptyset(&set);
        sigaddset(&set, SIGINT);
        sigaddset(&set, SIGTERM);
        sigaddset(&set, SIGHUP);
        pthread_sigmask(SIG_BLOCK, &set, nullptr);
        std::thread(watch, set).detach();
    });
}

void defer_interrupts(std::atomic<bool>& stop) { deferred_stop.store(&stop); }

int deferred_interrupt_signal() { return deferred_signal.load(); }

int remove_on_interrupt(const fs::path& p)
{
    std::lock_guard<std::recursive_mutex> lock(registry_mutex());
    const int id = next_id++;
    paths()[id] = p;
    return id;
}

void forget_on_interrupt(int id)
{
    std::lock_guard<std::recursive_mutex> lock(registry_mutex());
    paths().erase(id);
}

void note_child(pid_t pid)
{
    std::lock_guard<std::recursive_mutex> lock(registry_mutex());
    children().insert(pid);
}

void forget_child(pid_t pid)
{
    std::lock_guard<std::recursive_mutex> lock(registry_mutex());
    children().erase(pid);
}

InterruptGuard::InterruptGuard() { registry_mutex().lock(); }
InterruptGuard::~InterruptGuard() { registry_mutex().unlock(); }

}  // namespace sehdr::app
