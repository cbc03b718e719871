// Clean interrupts: SIGINT, SIGTERM and SIGHUP end a run with nothing left behind.
//
// install_interrupt_cleanup() blocks the three signals in the calling thread
// (and so in every thread started later: TBB workers inherit the mask) and
// starts a watcher thread that waits for them with sigwait.  On a signal the
// watcher terminates the registered child processes (plot scripts), removes
// every registered staging path, and ends the process with 128 + signal.
// Because the watcher is an ordinary thread, the clean-up is not restricted to
// async-signal-safe calls.  A process killed with SIGKILL cannot clean up:
// OutputDir removes the staging folders of dead processes on its next run.
//
// A program that stops on its own (a sweep: it stops its points, keeps the
// finished ones and says so) calls defer_interrupts: the first signal then only
// sets its flag, and a second one ends the process as above.
#pragma once

#include <atomic>
#include <filesystem>
#include <sys/types.h>

namespace sehdr::app {

void install_interrupt_cleanup();

// From now on the first SIGINT, SIGTERM or SIGHUP sets `stop` and nothing else;
// the next one cleans up and ends the process.  `stop` must outlive the process.
void defer_interrupts(std::atomic<bool>& stop);
// The signal that set a deferred stop, or 0.
int deferred_interrupt_signal();

// Paths (files or directory trees) to remove if a signal ends the process.
// Returns an id for forget_on_interrupt.
int remove_on_interrupt(const std::filesystem::path& p);
void forget_on_interrupt(int id);

// Children to terminate if a signal ends the process.
void note_child(pid_t pid);
void forget_child(pid_t pid);

// Registers a path for removal on interrupt while alive (forget() ends it early).
class OnInterruptRemove {
public:
    explicit OnInterruptRemove(const std::filesystem::path& p) : id_(remove_on_interrupt(p)) {}
    ~OnInterruptRemove() { forget(); }
    void forget()
    {
        if (id_ != 0) forget_on_interrupt(id_);
        id_ = 0;
    }
    OnInterruptRemove(const OnInterruptRemove&) = delete;
    OnInterruptRemove& operator=(const OnInterruptRemove&) = delete;

private:
    int id_;
};

// While alive, a signal waits: the watcher does not clean up in the middle of a
// commit (renames that must complete together).
class InterruptGuard {
public:
    InterruptGuard();
    ~InterruptGuard();
    InterruptGuard(const InterruptGuard&) = delete;
    InterruptGuard& operator=(const InterruptGuard&) = delete;
};

}  // namespace sehdr::app
