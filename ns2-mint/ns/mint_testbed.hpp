#pragma once
// The ns-2 side of MiNT: the MintTestbed TclObject behind the mint-* Tcl
// commands (tcl/mint.tcl). It owns the Session (testbed + agent) and the
// lockstep tick: one scheduler event per tracking cycle advances the testbed
// to the simulation clock, places each MobileNode where its robot was seen,
// and runs arrival callbacks. Modelled on mobilenode.cc's command().
//
// mint_testbed.cc: the commands and the tick; mint_testbed_end.cc: how a
// run ends (signals, stopping the robots, flushing the outputs);
// mint_testbed_replay.cc: the commands behind mint-replay.
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <cfenv>

#include "mobilenode.h"
#include "scheduler.h"
#include "tclcl.h"

#include "ns2-mint/progress_line.hpp"
#include "ns2-mint/run_guard.hpp"
#include "ns2-mint/session.hpp"
#include "view/live_view.hpp"

namespace mint::ns2 {

// ns traps floating-point exceptions (tclAppInit.cc: divide by zero,
// invalid, overflow); OpenCV and our numerics rely on IEEE semantics (inf,
// NaN checks). Every call from ns into our code runs with the traps off and
// ns's environment restored afterwards. Threads started inside (OpenCV's
// workers) inherit the trap-free environment.
class IeeeFloatingPoint {
 public:
  IeeeFloatingPoint() { std::feholdexcept(&saved_); }
  ~IeeeFloatingPoint() {
    std::feclearexcept(FE_ALL_EXCEPT);
    std::fesetenv(&saved_);
  }
  IeeeFloatingPoint(const IeeeFloatingPoint&) = delete;
  IeeeFloatingPoint& operator=(const IeeeFloatingPoint&) = delete;

 private:
  std::fenv_t saved_;
};

class MintTestbed : public TclObject, public Handler {
 public:
  // The testbed whose run the process is ending, for the std::atexit hook:
  // an uncaught error in an event ends ns through tclcl's Tcl::error, which
  // calls exit(1) without Tcl's exit handlers. A C callback can reach
  // nothing else; one testbed per simulation (mint-testbed refuses a second).
  static MintTestbed* at_exit;

  ~MintTestbed() override;
  int command(int argc, const char* const* argv) override;
  void handle(Event*) override;

 private:
  // Virtual time: a light event at least once per cycle while the tick is
  // not running (never later than the simulation's next event, so it
  // neither prolongs the run nor keeps it alive) that looks for a signal
  // and checks the outputs.
  struct SignalCheck : Handler {
    explicit SignalCheck(MintTestbed* owner) : owner(owner) {}
    void handle(Event*) override { owner->on_signal_check(); }
    MintTestbed* owner;
    Event event;
    bool scheduled = false;
  };
  void on_signal_check();
  void arm_signal_check();
  // Ends the run when SIGINT/SIGTERM came: robots stopped, outputs flushed.
  void end_if_signalled();
  static void on_signal_ready(ClientData self, int mask);
  // Every robot told to stop, and cycles run until every move has ended
  // and a pose after the stop is logged (bounded). Never throws.
  void stop_robots(const std::string& why);
  // ns's trace files and every file Tcl writes flushed, and mint.jsonl
  // still there; throws naming the file a write failed on.
  void flush_outputs();
  void check_outputs_now_and_then();
  // The run ends with a message and this status (robots stopped, files flushed).
  [[noreturn]] void end_run(const std::string& why, int status);
  static void at_process_exit();
  void end_session();
  int fail(const std::string& command, const std::string& message);
  // The steps of command(): mint-testbed (load: the session, the hooks that
  // end it, the view), mint-testbed-needs-real-time, the commands on a
  // node and the run's own; nullopt when the command is not theirs.
  int load_command(int argc, const char* const* argv);
  int needs_real_time_command(int argc, const char* const* argv);
  // The end hooks of a loaded session: Tcl's exit, the process's exit, the signals.
  void install_end_hooks();
  std::optional<int> node_command(const std::string& cmd, int argc, const char* const* argv, double now);
  std::optional<int> run_command(const std::string& cmd, int argc, const char* const* argv, double now);
  MobileNode* mobile_node(const char* name);
  void apply(const mint::ns2::TickResult& result);
  // Advances the session to the simulation clock and applies what it reported.
  void collect_reports();
  void schedule_tick(double now);
  void check_scheduler_mode() const;
  // Real time: ns-2's RealTime scheduler waits in Tcl's notifier between
  // events, so the agent's "reports ready" descriptor wakes it the moment a
  // cycle's poses are in (no polling tick).
  void watch_reports(int fd);
  static void on_reports_ready(ClientData self, int mask);
  // `exit` in the script: the session (its real-time thread, the last lag
  // summary) ends before the process does; ns never deletes this object.
  static void on_exit(ClientData self);

  // Starts the browser view when `./mint run --view` asked for one.
  void start_view(const std::string& run_dir);

  // Before the first move: the same testbed with another scale or other
  // start poses (mint-replay -fit, staging). A fresh session and agent over a
  // fresh mint.jsonl, the nodes attached and their callbacks kept.
  void rebuild(mint::agent::TestbedConfig config);
  int replay_command(const std::string& cmd, int argc, const char* const* argv);
  // Fits the field onto the reachable arena (rebuilds); returns the mapping said.
  std::string replay_fit(const mint::Point2& lo, const mint::Point2& hi);
  // Robots for "node x y ..." at (or near) those positions: placed (rebuilds)
  // or only planned; returns "robot x_m y_m moved_m ..." for each.
  std::string replay_stage(bool place, const std::vector<std::string>& list);

  std::unique_ptr<mint::ns2::Session> session_;
  std::unique_ptr<mint::view::LiveView> view_;  // ends before the session
  std::string log_path_;
  std::unique_ptr<mint::ns2::ProgressLine> progress_;
  // Records noted before the first move (the fit, staging): a rebuild's
  // fresh mint.jsonl gets them again.
  std::vector<std::pair<std::string, nlohmann::json>> early_notes_;
  void note(const std::string& type, const nlohmann::json& fields);
  std::map<int, MobileNode*> nodes_;
  Event tick_event_;
  bool tick_scheduled_ = false;
  // Under ns-2's RealTime scheduler the testbed runs on its own thread on
  // the wall clock (agent::RealTimeAgent): its reports are collected when
  // its descriptor says they are ready, not by ticks.
  bool real_time_ = false;
  int watched_fd_ = -1;
  std::unique_ptr<mint::ns2::SignalGuard> signals_;
  SignalCheck signal_check_{this};
  double outputs_checked_wall_s_ = 0;
  std::string end_reason_ = "exit";  // the "end" record's reason
};

// Creates the "mint-replay-parse" command (ns/mint_replay_parse.cc).
void register_replay_parse(Tcl_Interp* interp);

}  // namespace mint::ns2
