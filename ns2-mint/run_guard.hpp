#pragma once
// Ending a run on SIGINT / SIGTERM (Ctrl-C, `./mint stop`) without leaving a
// robot driving. The signal handler only writes the signal number into a
// self-pipe (async-signal-safe); a watcher thread turns the first signal
// into a flag and a readable descriptor for the run's thread, which stops
// the robots, flushes the outputs and exits; a second signal runs
// `last_resort` on the watcher thread (a stop that needs neither the run's
// thread nor the agent, e.g. mint-stop to the nodeds) and exits at once.
#include <atomic>
#include <csignal>
#include <functional>
#include <string>
#include <thread>

namespace mint::ns2 {

class SignalGuard {
 public:
  // Installs the SIGINT and SIGTERM handlers. Signals are process-wide, so
  // only one guard may exist at a time (std::logic_error otherwise).
  explicit SignalGuard(std::function<void(int signo)> last_resort);
  ~SignalGuard();  // restores the previous handlers, ends the watcher
  SignalGuard(const SignalGuard&) = delete;
  SignalGuard& operator=(const SignalGuard&) = delete;

  // The first signal's number; 0 before any.
  int pending() const { return pending_.load(); }
  // Readable from the first signal on (for an event loop, e.g. Tcl's notifier).
  int fd() const { return notify_[0]; }

  // "SIGTERM", "SIGINT", else "signal N".
  static std::string name(int signo);
  // The exit status of a run a signal ended (the shell's convention).
  static int exit_status(int signo) { return 128 + signo; }

 private:
  void watch();

  int pipe_[2] = {-1, -1};    // handler -> watcher: one byte per signal (0: the guard ends)
  int notify_[2] = {-1, -1};  // watcher -> run's thread: readable once a signal came
  std::atomic<int> pending_{0};
  std::function<void(int)> last_resort_;
  struct sigaction old_int_ {};
  struct sigaction old_term_ {};
  std::thread watcher_;
};

}  // namespace mint::ns2
