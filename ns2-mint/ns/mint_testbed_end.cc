// How a run ends: signals, stopping the robots, flushing the outputs, and
// the one end of the session every way of ending comes to.
#include <poll.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include "ns2-mint/ns/mint_testbed.hpp"

namespace mint::ns2 {

void MintTestbed::arm_signal_check() {
  if (real_time_ || !signals_ || signal_check_.scheduled || tick_scheduled_) return;
  Scheduler& scheduler = Scheduler::instance();
  const Event* next = scheduler.head();
  if (!next) return;  // the simulation is over
  const double delay = std::min(session_ ? session_->cycle_s() : 0.1, next->time_ - scheduler.clock());
  scheduler.schedule(&signal_check_, &signal_check_.event, std::max(0.0, delay));
  signal_check_.scheduled = true;
}

void MintTestbed::on_signal_check() {
  signal_check_.scheduled = false;
  end_if_signalled();
  try {
    check_outputs_now_and_then();
  } catch (const std::exception& e) {
    end_run(e.what(), 1);
  }
  if (!tick_scheduled_) arm_signal_check();  // a running tick looks itself
}

void MintTestbed::end_if_signalled() {
  if (!signals_ || !signals_->pending()) return;
  const int signo = signals_->pending();
  end_run(SignalGuard::name(signo), SignalGuard::exit_status(signo));
}

void MintTestbed::on_signal_ready(ClientData self, int) { static_cast<MintTestbed*>(self)->end_if_signalled(); }

void MintTestbed::end_run(const std::string& why, int status) {
  std::fprintf(stderr, "mint: %s: stopping every robot, then ending the run\n", why.c_str());
  end_reason_ = why;
  Tcl_Exit(status);  // on_exit stops the robots and flushes; Tcl flushes its channels
  std::abort();      // Tcl_Exit does not return
}

void MintTestbed::stop_robots(const std::string& why) {
  if (!session_) return;
  try {
    // Virtual time: a robot no move drives stands, and the virtual robots
    // end with the process. Real time: the robots drive on the wall clock.
    if (!real_time_ && !session_->busy()) return;
    IeeeFloatingPoint ieee;
    session_->operator_stop(why);  // the agent tells every robot's wheels 0 now (through its noded too)
    const double cycle = session_->cycle_s();
    double t = Scheduler::instance().clock();
    // A few cycles more: every move ends ("operator stop") and the poses
    // after the stop are logged, showing the robots standing.
    if (real_time_) {
      const double wall0 = mint::agent::monotonic_now_s(), t0 = t;
      const double deadline = wall0 + std::max(1.5, 10 * cycle);
      int quiet_cycles = 0;
      while (mint::agent::monotonic_now_s() < deadline && quiet_cycles < 3) {
        pollfd ready{watched_fd_, POLLIN, 0};
        poll(&ready, watched_fd_ >= 0 ? 1 : 0, static_cast<int>(std::ceil(cycle * 1000)));
        t = t0 + (mint::agent::monotonic_now_s() - wall0);
        session_->tick(t);
        if (!session_->busy()) ++quiet_cycles;
      }
    } else {
      for (int i = 0; i < 3 || (session_->busy() && i < 20); ++i) {
        t = (std::floor(t / cycle + 1e-9) + 1.0) * cycle;
        session_->tick(t);
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mint: stopping the robots: %s\n", e.what());
  }
}

void MintTestbed::flush_outputs() {
  Tcl_Interp* interp = Tcl::instance().interp();
  // ns's own trace objects first ($ns flush-trace), then Tcl's channels.
  Tcl_Eval(interp, "foreach mint_sim [Simulator info instances] { catch {$mint_sim flush-trace} }");
  if (Tcl_Eval(interp, "file channels") != TCL_OK) return;
  int count = 0;
  const char** names = nullptr;
  if (Tcl_SplitList(interp, Tcl_GetStringResult(interp), &count, &names) != TCL_OK) return;
  const std::vector<std::string> channels(names, names + count);
  Tcl_Free(reinterpret_cast<char*>(names));
  for (const auto& name : channels) {
    if (name == "stdin" || name == "stdout" || name == "stderr") continue;
    int mode = 0;
    Tcl_Channel channel = Tcl_GetChannel(interp, name.c_str(), &mode);
    if (!channel || !(mode & TCL_WRITABLE)) continue;
    // The file behind the channel, for the message.
    ClientData handle = nullptr;
    std::string path = name;
    struct stat st {};
    bool removed = false;
    if (Tcl_GetChannelHandle(channel, TCL_WRITABLE, &handle) == TCL_OK) {
      const int fd = static_cast<int>(reinterpret_cast<intptr_t>(handle));
      char buf[4096];
      const ssize_t n = readlink(("/proc/self/fd/" + std::to_string(fd)).c_str(), buf, sizeof buf - 1);
      if (n > 0) path.assign(buf, static_cast<size_t>(n));
      const std::string deleted = " (deleted)";  // how the kernel names a removed file
      if (path.size() > deleted.size() && path.compare(path.size() - deleted.size(), deleted.size(), deleted) == 0)
        path.resize(path.size() - deleted.size());
      // Writes into a removed file succeed and are lost: say so.
      removed = fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && st.st_nlink == 0;
    }
    if (Tcl_Flush(channel) != TCL_OK)
      throw std::runtime_error("cannot write " + path + ": " + std::strerror(Tcl_GetErrno()));
    if (removed) throw std::runtime_error("cannot write " + path + ": the file was removed while the run wrote it");
  }
  if (session_ && !log_path_.empty()) {
    struct stat st {};
    if (stat(log_path_.c_str(), &st) != 0)
      throw std::runtime_error("cannot write " + log_path_ + ": " + std::strerror(errno) +
                               " (removed while the run wrote it)");
  }
}

void MintTestbed::check_outputs_now_and_then() {
  // Once a wall-clock second: a flush per cycle would defeat the buffering.
  const double now = mint::agent::monotonic_now_s();
  if (now < outputs_checked_wall_s_ + 1.0) return;
  outputs_checked_wall_s_ = now;
  flush_outputs();
}

void MintTestbed::at_process_exit() {
  MintTestbed* testbed = MintTestbed::at_exit;
  if (!testbed || !testbed->session_) return;  // ended through Tcl's exit handlers already
  const char* info = Tcl_GetVar(Tcl::instance().interp(), "errorInfo", TCL_GLOBAL_ONLY);
  std::string first_line = info ? info : "";
  first_line = first_line.substr(0, first_line.find('\n'));
  testbed->end_reason_ = "error" + (first_line.empty() ? std::string() : ": " + first_line);
  testbed->end_session();
}

void MintTestbed::on_exit(ClientData self) { static_cast<MintTestbed*>(self)->end_session(); }

// Every way a run ends comes here once: Tcl's exit (the script's `exit`, an
// uncaught error at the script's top level, a signal, a failure), or the
// process's exit (an uncaught error in an event).
void MintTestbed::end_session() {
  IeeeFloatingPoint ieee;
  if (progress_) progress_->end();
  view_.reset();
  if (session_) {
    // A replay's legs under way end with the experiment (blocked or late)
    // before the stop would end them as "operator stop".
    try {
      session_->end_replay_moves(Scheduler::instance().clock());
    } catch (const std::exception& e) {
      std::fprintf(stderr, "mint: %s\n", e.what());
    }
    stop_robots(end_reason_);  // waits on the reports descriptor in real time
  }
  if (watched_fd_ >= 0) Tcl_DeleteFileHandler(watched_fd_);
  watched_fd_ = -1;
  if (signals_ && real_time_) Tcl_DeleteFileHandler(signals_->fd());
  if (!session_) return;
  bool failed = false;
  try {
    // A replay's fidelity figures, on the terminal and in mint.jsonl, and
    // when and why the simulation ended (the last record of every run).
    const double end_s = Scheduler::instance().clock();
    const std::string fidelity = session_->finish_fidelity(end_s);
    session_->note("end", {{"reason", end_reason_}}, end_s);
    if (!fidelity.empty()) std::fputs(("mint: " + fidelity).c_str(), stdout);
    flush_outputs();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mint: %s\n", e.what());
    failed = true;
  }
  try {
    session_.reset();  // the last lag summary is written here
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mint: %s\n", e.what());
    failed = true;
  }
  signals_.reset();
  MintTestbed::at_exit = nullptr;
  if (failed) {
    // A run whose outputs are incomplete must not look successful, whatever
    // status the script exits with.
    std::fflush(stdout);
    std::fflush(stderr);
    _exit(1);
  }
}

}  // namespace mint::ns2
