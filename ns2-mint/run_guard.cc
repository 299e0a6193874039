#include "ns2-mint/run_guard.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <system_error>

namespace mint::ns2 {
namespace {

// The one piece of process-wide state: a signal handler can reach nothing
// else. The write end of the active guard's self-pipe, -1 without a guard.
std::atomic<int> active_write_fd{-1};
static_assert(std::atomic<int>::is_always_lock_free, "the signal handler needs a lock-free atomic");

extern "C" void on_signal(int signo) {
  const int saved_errno = errno;  // the interrupted code may be reading errno
  const int fd = active_write_fd.load();
  const unsigned char byte = static_cast<unsigned char>(signo);
  if (fd >= 0) {
    [[maybe_unused]] const ssize_t n = write(fd, &byte, 1);
  }
  errno = saved_errno;
}

void make_pipe(int fds[2], const char* what) {
  if (pipe2(fds, O_CLOEXEC) != 0) throw std::system_error(errno, std::generic_category(), what);
}

}  // namespace

SignalGuard::SignalGuard(std::function<void(int)> last_resort) : last_resort_(std::move(last_resort)) {
  make_pipe(pipe_, "signal guard: self-pipe");
  make_pipe(notify_, "signal guard: notify pipe");
  int expected = -1;
  if (!active_write_fd.compare_exchange_strong(expected, pipe_[1])) {
    for (int fd : {pipe_[0], pipe_[1], notify_[0], notify_[1]}) close(fd);
    throw std::logic_error("signal guard: another one is active (signals are process-wide)");
  }
  watcher_ = std::thread([this] { watch(); });
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;  // ns and Tcl's notifier retry nothing themselves
  sigaction(SIGINT, &sa, &old_int_);
  sigaction(SIGTERM, &sa, &old_term_);
}

SignalGuard::~SignalGuard() {
  sigaction(SIGINT, &old_int_, nullptr);
  sigaction(SIGTERM, &old_term_, nullptr);
  const unsigned char quit = 0;
  [[maybe_unused]] const ssize_t n = write(pipe_[1], &quit, 1);
  if (watcher_.joinable()) watcher_.join();
  active_write_fd.store(-1);
  for (int fd : {pipe_[0], pipe_[1], notify_[0], notify_[1]}) close(fd);
}

void SignalGuard::watch() {
  for (;;) {
    unsigned char byte = 0;
    const ssize_t n = read(pipe_[0], &byte, 1);
    if (n < 0 && errno == EINTR) continue;
    if (n != 1 || byte == 0) return;
    const int signo = byte;
    int none = 0;
    if (pending_.compare_exchange_strong(none, signo)) {
      // The run's thread stops the robots and flushes; it finds the flag at
      // its next event or cycle, or its notifier wakes on notify_[0].
      [[maybe_unused]] const ssize_t w = write(notify_[1], &byte, 1);
      continue;
    }
    // A second signal: the run's thread may be the thing that hangs.
    std::fprintf(stderr, "mint: %s again: stopping the robots without the run and exiting now\n",
                 name(signo).c_str());
    if (last_resort_) {
      try {
        last_resort_(signo);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "mint: last-resort stop failed: %s\n", e.what());
      }
    }
    std::fflush(stderr);
    _exit(exit_status(signo));
  }
}

std::string SignalGuard::name(int signo) {
  if (signo == SIGTERM) return "SIGTERM";
  if (signo == SIGINT) return "SIGINT";
  return "signal " + std::to_string(signo);
}

}  // namespace mint::ns2
