// The ns-2 side of MiNT: the MintTestbed TclObject behind the mint-* Tcl
// commands (tcl/mint.tcl). It owns the Session (testbed + agent) and the
// lockstep tick: one scheduler event per tracking cycle advances the testbed
// to the simulation clock, places each MobileNode where its robot was seen,
// and runs arrival callbacks. Modelled on mobilenode.cc's command().
#include <cfenv>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "mobilenode.h"
#include "scheduler.h"
#include "tclcl.h"

#include "mobility-agent/agent_factory.hpp"
#include "ns2-mint/session.hpp"
#include "view/live_view.hpp"
#include "view/stop_nodeds.hpp"

namespace {

using mint::ns2::ArgumentError;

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
  ~MintTestbed() override;
  int command(int argc, const char* const* argv) override;
  void handle(Event*) override;

 private:
  int fail(const std::string& command, const std::string& message);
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

  std::unique_ptr<mint::ns2::Session> session_;
  std::unique_ptr<mint::view::LiveView> view_;  // ends before the session
  std::map<int, MobileNode*> nodes_;
  Event tick_event_;
  bool tick_scheduled_ = false;
  // Under ns-2's RealTime scheduler the testbed runs on its own thread on
  // the wall clock (agent::RealTimeAgent): its reports are collected when
  // its descriptor says they are ready, not by ticks.
  bool real_time_ = false;
  int watched_fd_ = -1;
};

class MintTestbedClass : public TclClass {
 public:
  MintTestbedClass() : TclClass("MintTestbed") {}
  TclObject* create(int, const char* const*) override { return new MintTestbed; }
} class_mint_testbed;

int MintTestbed::fail(const std::string& command, const std::string& message) {
  Tcl& tcl = Tcl::instance();
  const std::string text = command + ": " + message;
  Tcl_SetObjResult(tcl.interp(), Tcl_NewStringObj(text.c_str(), -1));
  return TCL_ERROR;
}

MobileNode* MintTestbed::mobile_node(const char* name) {
  TclObject* object = TclObject::lookup(name);
  if (!object) throw ArgumentError("\"" + std::string(name) + "\" is not an ns object");
  auto* node = dynamic_cast<MobileNode*>(object);
  if (!node)
    throw ArgumentError("node " + std::string(name) +
                        " is not a MobileNode (create it after \"$ns node-config -adhocRouting ...\")");
  return node;
}

void MintTestbed::apply(const mint::ns2::TickResult& result) {
  for (const auto& u : result.updates) {
    auto it = nodes_.find(u.node);
    if (it != nodes_.end())
      it->second->set_tracked_position(u.x_m, u.y_m, u.heading_rad, u.vx_m_s, u.vy_m_s, session_->cycle_s());
  }
  Tcl& tcl = Tcl::instance();
  for (const auto& cb : result.callbacks) {
    std::vector<const char*> argv;
    for (const auto& a : cb.args) argv.push_back(a.c_str());
    char* merged = Tcl_Merge(static_cast<int>(argv.size()), argv.data());
    const std::string script = cb.script + " " + merged;
    Tcl_Free(merged);
    tcl.eval(script.c_str());  // an error here ends the run, as for $ns at
  }
}

// The mode is fixed when the testbed loads: a scheduler changed afterwards
// would leave the testbed on the wrong clock.
void MintTestbed::check_scheduler_mode() const {
  Tcl& tcl = Tcl::instance();
  tcl.evalc("mint-scheduler-mode");
  const bool real_time_now = std::string(tcl.result()) == "real-time";
  if (real_time_now != real_time_)
    throw ArgumentError(std::string("the scheduler is now ") + (real_time_now ? "RealTime" : "not RealTime") +
                        " but was " + (real_time_ ? "RealTime" : "not RealTime") +
                        " when the testbed was loaded: call \"$ns use-scheduler ...\" before mint-testbed");
}

MintTestbed::~MintTestbed() {
  view_.reset();
  if (watched_fd_ >= 0) Tcl_DeleteFileHandler(watched_fd_);
  Tcl_DeleteExitHandler(on_exit, this);
}

void MintTestbed::schedule_tick(double now) {
  if (tick_scheduled_ || watched_fd_ >= 0) return;
  const double cycle = session_->cycle_s();
  // Ticks sit on the cycle grid, strictly after now.
  double next = (std::floor(now / cycle + 1e-9) + 1.0) * cycle;
  Scheduler::instance().schedule(this, &tick_event_, next - now);
  tick_scheduled_ = true;
}

void MintTestbed::collect_reports() {
  mint::ns2::TickResult result;
  if (view_) view_->serve(Scheduler::instance().clock());  // operator commands, pacing
  {
    IeeeFloatingPoint ieee;
    result = session_->tick(Scheduler::instance().clock());
  }
  apply(result);
}

void MintTestbed::handle(Event*) {
  tick_scheduled_ = false;
  collect_reports();
  // A view keeps the cycles going while the simulation has events left, so
  // it paces and answers the operator between moves too.
  if (session_->busy() || (view_ && Scheduler::instance().head())) schedule_tick(Scheduler::instance().clock());
}

void MintTestbed::watch_reports(int fd) {
  watched_fd_ = fd;
  Tcl_CreateFileHandler(fd, TCL_READABLE, on_reports_ready, this);
}

void MintTestbed::on_reports_ready(ClientData self, int) {
  auto* testbed = static_cast<MintTestbed*>(self);
  if (!testbed->session_) return;  // ended by exit
  try {
    testbed->collect_reports();
  } catch (const std::exception& e) {
    // No Tcl command is running to return the error to: end the run, as an
    // error in an event handler does.
    std::fprintf(stderr, "mint: %s\n", e.what());
    Tcl_Exit(1);
  }
}

void MintTestbed::on_exit(ClientData self) {
  auto* testbed = static_cast<MintTestbed*>(self);
  if (testbed->watched_fd_ >= 0) Tcl_DeleteFileHandler(testbed->watched_fd_);
  testbed->watched_fd_ = -1;
  IeeeFloatingPoint ieee;
  testbed->view_.reset();
  testbed->session_.reset();
}

void MintTestbed::start_view(const std::string& run_dir) {
  mint::view::LiveLink::Handlers handlers;
  // Both run on ns's thread, inside collect_reports(): the tick right after
  // reports the moves the stop ended.
  handlers.stop = [this] {
    IeeeFloatingPoint ieee;
    session_->operator_stop("browser view");
  };
  handlers.resume = [this] {
    IeeeFloatingPoint ieee;
    session_->operator_resume("browser view");
  };
  handlers.stop_without_run = [file = session_->testbed().file] { return mint::view::stop_nodeds(file); };
  view_ = mint::view::LiveView::from_environment(run_dir, !real_time_, session_->cycle_s(), std::move(handlers));
  if (view_) schedule_tick(Scheduler::instance().clock());
}

int MintTestbed::command(int argc, const char* const* argv) {
  const std::string cmd = argc > 1 ? argv[1] : "";
  const double now = Scheduler::instance().clock();
  std::optional<IeeeFloatingPoint> ieee;
  if (cmd != "move") ieee.emplace();  // move applies its results (MobileNode, Tcl) outside
  try {
    if (cmd == "load") {  // load FILE LOG MODE ?SEED? (tcl/mint.tcl; SEED: MINT_SEED, a sweep's replica)
      if (argc != 5 && argc != 6) return fail("mint-testbed", "wrong # args: should be \"mint-testbed FILE\"");
      if (session_) return fail("mint-testbed", "a testbed is already loaded");
      const std::string mode = argv[4];
      if (mode != "real-time" && mode != "virtual-time")
        return fail("mint-testbed", "unknown scheduler mode \"" + mode + "\"");
      real_time_ = mode == "real-time";
      auto testbed = mint::agent::load_testbed(argv[2]);
      if (argc == 6) {
        char* end = nullptr;
        const unsigned long seed = std::strtoul(argv[5], &end, 10);
        if (!*argv[5] || *end || argv[5][0] == '-' || seed > 0xffffffffUL)
          return fail("mint-testbed", std::string("seed \"") + argv[5] + "\" is not a number 0..4294967295");
        testbed.seed = static_cast<unsigned>(seed);
      }
      if (!real_time_ && testbed.has_radios())
        return fail("mint-testbed", testbed.file +
                                        " gives robots real radios (a hybrid experiment), which runs on the wall "
                                        "clock: call \"$ns use-scheduler RealTime\" before mint-testbed");
      auto agent = mint::agent::make_agent(
          testbed, real_time_ ? mint::agent::TestbedTime::Wall : mint::agent::TestbedTime::Virtual);
      const std::string log_path = argv[3];
      auto log = std::make_unique<std::ofstream>(log_path);
      if (!*log) return fail("mint-testbed", "cannot write " + log_path);
      const int ready_fd = agent->reports_ready_fd();
      session_ = std::make_unique<mint::ns2::Session>(std::move(testbed), std::move(agent), std::move(log));
      Tcl_CreateExitHandler(on_exit, this);
      if (real_time_ && ready_fd >= 0) watch_reports(ready_fd);
      const auto slash = log_path.find_last_of('/');
      start_view(slash == std::string::npos ? "." : log_path.substr(0, slash));
      return TCL_OK;
    }
    if (cmd == "needs-real-time") {  // needs-real-time FILE (tcl/mint.tcl)
      if (argc != 3)
        return fail("mint-testbed-needs-real-time", "wrong # args: should be \"mint-testbed-needs-real-time FILE\"");
      {
        const auto tb = mint::agent::load_testbed(argv[2]);
        Tcl::instance().resultf("%d", tb.has_real_cameras() || tb.has_radios() ? 1 : 0);
      }
      return TCL_OK;
    }
    if (!session_) return fail("mint-" + cmd, "no testbed loaded: call \"mint-testbed FILE\" first");
    if (cmd == "attach" || cmd == "move") check_scheduler_mode();
    if (cmd == "attach") {
      if (argc != 4) return fail("mint-attach", "wrong # args: should be \"$node mint-attach ROBOT\"");
      MobileNode* node = mobile_node(argv[2]);
      const auto update = session_->attach(node->nodeid(), argv[3], now);
      nodes_[node->nodeid()] = node;
      node->set_tracked_position(update.x_m, update.y_m, update.heading_rad, 0.0, 0.0, session_->cycle_s());
      return TCL_OK;
    }
    if (cmd == "move") {
      if (argc < 3) return fail("mint-move", "wrong # args: should be \"$node mint-move x y ?speed?\"");
      MobileNode* node = mobile_node(argv[2]);
      const std::vector<std::string> args(argv + 3, argv + argc);
      collect_reports();  // catch the world up to now before the new request takes effect
      mint::agent::RequestId id = 0;
      {
        IeeeFloatingPoint ieee;
        id = session_->move(node->nodeid(), args, now);
      }
      schedule_tick(now);
      Tcl::instance().resultf("%ld", id);
      return TCL_OK;
    }
    if (cmd == "check-move") {  // validation only, for mint-replay
      if (argc < 3) return fail("mint-move", "wrong # args: should be \"$node mint-move x y ?speed?\"");
      MobileNode* node = mobile_node(argv[2]);
      session_->check_move(node->nodeid(), std::vector<std::string>(argv + 3, argv + argc));
      return TCL_OK;
    }
    if (cmd == "on-arrival") {
      if (argc != 4) return fail("mint-on-arrival", "wrong # args: should be \"$node mint-on-arrival SCRIPT\"");
      session_->on_arrival(mobile_node(argv[2])->nodeid(), argv[3]);
      return TCL_OK;
    }
    if (cmd == "position") {
      if (argc != 3) return fail("mint-position", "wrong # args: should be \"$node mint-position\"");
      const std::string pos = session_->position(mobile_node(argv[2])->nodeid());
      Tcl_SetObjResult(Tcl::instance().interp(), Tcl_NewStringObj(pos.c_str(), -1));
      return TCL_OK;
    }
    if (cmd == "robot") {
      if (argc != 3) return fail("mint-robot", "wrong # args: should be \"$node mint-robot\"");
      const std::string& robot = session_->robot_of(mobile_node(argv[2])->nodeid());
      Tcl_SetObjResult(Tcl::instance().interp(), Tcl_NewStringObj(robot.c_str(), -1));
      return TCL_OK;
    }
    if (cmd == "report") {
      if (argc != 4) return fail("mint-report", "wrong # args: should be \"mint-report NAME VALUE\"");
      session_->report(argv[2], argv[3], now);
      return TCL_OK;
    }
    if (cmd == "radio") {  // radio ROBOT: "daemon interface ?key?" or "" (tcl/mint-radio.tcl)
      if (argc != 3) return fail("mint-attach", "wrong # args: should be \"radio ROBOT\"");
      for (const auto& r : session_->testbed().robots) {
        if (r.id != argv[2] || !r.radio) continue;
        std::vector<const char*> parts = {r.radio->daemon.c_str(), r.radio->interface.c_str()};
        if (!r.radio->daemon_public_z85.empty()) parts.push_back(r.radio->daemon_public_z85.c_str());
        char* list = Tcl_Merge(static_cast<int>(parts.size()), parts.data());
        Tcl_SetObjResult(Tcl::instance().interp(), Tcl_NewStringObj(list, -1));
        Tcl_Free(list);
      }
      return TCL_OK;
    }
    if (cmd == "cycle") {
      Tcl::instance().resultf("%.6f", session_->cycle_s());
      return TCL_OK;
    }
  } catch (const mint::agent::TestbedError& e) {
    return fail("mint-testbed", e.what());
  } catch (const std::exception& e) {
    const std::string tcl_command = cmd == "load"              ? "mint-testbed"
                                    : cmd == "needs-real-time" ? "mint-testbed-needs-real-time"
                                    : cmd == "check-move"      ? "mint-move"
                                                               : "mint-" + cmd;
    return fail(tcl_command, e.what());
  }
  return TclObject::command(argc, argv);
}

}  // namespace
