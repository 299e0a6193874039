// The ns-2 side of MiNT: the MintTestbed TclObject behind the mint-* Tcl
// commands (tcl/mint.tcl). It owns the Session (testbed + agent) and the
// lockstep tick: one scheduler event per tracking cycle advances the testbed
// to the simulation clock, places each MobileNode where its robot was seen,
// and runs arrival callbacks. Modelled on mobilenode.cc's command().
#include <poll.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cfenv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstdint>
#include <cstring>
#include <stdexcept>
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
#include "ns2-mint/fit.hpp"
#include "ns2-mint/progress_line.hpp"
#include "ns2-mint/run_guard.hpp"
#include "ns2-mint/session.hpp"
#include "ns2-mint/twin.hpp"
#include "view/camera_image.hpp"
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

class MintTestbed;

// The testbed whose run the process is ending, for the std::atexit hook: an
// uncaught error in an event ends ns through tclcl's Tcl::error, which
// calls exit(1) without Tcl's exit handlers. A C callback can reach nothing
// else; one testbed per simulation (mint-testbed refuses a second).
MintTestbed* testbed_at_exit = nullptr;

class MintTestbed : public TclObject, public Handler {
 public:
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
  if (signals_ && real_time_) Tcl_DeleteFileHandler(signals_->fd());
  if (signal_check_.scheduled) Scheduler::instance().cancel(&signal_check_.event);
  Tcl_DeleteExitHandler(on_exit, this);
  if (testbed_at_exit == this) testbed_at_exit = nullptr;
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
  const double now = Scheduler::instance().clock();
  if (view_) view_->serve(now);  // operator commands, pacing
  {
    IeeeFloatingPoint ieee;
    result = session_->tick(now);
  }
  if (progress_) progress_->update(now, session_->moves_ended(), session_->moves_submitted());
  apply(result);
}

void MintTestbed::handle(Event*) {
  tick_scheduled_ = false;
  end_if_signalled();
  bool keep_ticking = false;
  try {
    collect_reports();
    check_outputs_now_and_then();
    // A view keeps the cycles going while the simulation has events left, so
    // it paces and answers the operator between moves too. (busy() asks a
    // remote mint-agent, which may have died since the tick.)
    keep_ticking = session_->busy() || (view_ && Scheduler::instance().head());
  } catch (const std::exception& e) {
    // An agent that died (a remote mint-agent gone), a write that failed:
    // no Tcl command is running to return the error to.
    end_run(e.what(), 1);
  }
  if (keep_ticking)
    schedule_tick(Scheduler::instance().clock());
  else
    arm_signal_check();
}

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
  end_run(mint::ns2::SignalGuard::name(signo), mint::ns2::SignalGuard::exit_status(signo));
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
  MintTestbed* testbed = testbed_at_exit;
  if (!testbed || !testbed->session_) return;  // ended through Tcl's exit handlers already
  const char* info = Tcl_GetVar(Tcl::instance().interp(), "errorInfo", TCL_GLOBAL_ONLY);
  std::string first_line = info ? info : "";
  first_line = first_line.substr(0, first_line.find('\n'));
  testbed->end_reason_ = "error" + (first_line.empty() ? std::string() : ": " + first_line);
  testbed->end_session();
}

void MintTestbed::watch_reports(int fd) {
  watched_fd_ = fd;
  Tcl_CreateFileHandler(fd, TCL_READABLE, on_reports_ready, this);
}

void MintTestbed::on_reports_ready(ClientData self, int) {
  auto* testbed = static_cast<MintTestbed*>(self);
  if (!testbed->session_) return;  // ended by exit
  testbed->end_if_signalled();
  try {
    testbed->collect_reports();
    testbed->check_outputs_now_and_then();
  } catch (const std::exception& e) {
    // No Tcl command is running to return the error to: end the run, as an
    // error in an event handler does.
    testbed->end_run(e.what(), 1);
  }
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
  testbed_at_exit = nullptr;
  if (failed) {
    // A run whose outputs are incomplete must not look successful, whatever
    // status the script exits with.
    std::fflush(stdout);
    std::fflush(stderr);
    _exit(1);
  }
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
  handlers.keep_camera = [this](bool keep) { session_->keep_camera_rois(keep); };
  handlers.camera_jpeg = [this](const std::string& camera, std::string& jpeg) -> std::string {
    const mint::agent::CameraRois rois = session_->camera_rois(camera);
    if (!rois.unavailable.empty()) return rois.unavailable;
    jpeg = mint::view::camera_jpeg(rois);
    return "";
  };
  view_ = mint::view::LiveView::from_environment(run_dir, !real_time_, session_->cycle_s(), std::move(handlers));
  if (view_) schedule_tick(Scheduler::instance().clock());
}

void MintTestbed::rebuild(mint::agent::TestbedConfig config) {
  if (!session_->untouched())
    throw ArgumentError("the testbed has moved robots already: fit and stage before any move");
  const auto bindings = session_->robots_by_node();
  const auto scripts = session_->arrival_scripts();
  auto agent =
      mint::agent::make_agent(config, real_time_ ? mint::agent::TestbedTime::Wall : mint::agent::TestbedTime::Virtual);
  if (watched_fd_ >= 0) Tcl_DeleteFileHandler(watched_fd_);
  watched_fd_ = -1;
  session_.reset();
  const int ready_fd = agent->reports_ready_fd();
  session_ = std::make_unique<mint::ns2::Session>(std::move(config), std::move(agent),
                                                  std::make_unique<std::ofstream>(log_path_), log_path_);
  if (real_time_ && ready_fd >= 0) watch_reports(ready_fd);
  const double now = Scheduler::instance().clock();
  for (const auto& [node, robot] : bindings) {
    const auto update = session_->attach(node, robot, now);
    nodes_.at(node)->set_tracked_position(update.x_m, update.y_m, update.heading_rad, 0.0, 0.0, session_->cycle_s());
  }
  for (const auto& [node, script] : scripts) session_->on_arrival(node, script);
  for (const auto& [type, fields] : early_notes_) session_->note(type, fields, now);
}

void MintTestbed::note(const std::string& type, const nlohmann::json& fields) {
  if (session_->untouched()) early_notes_.push_back({type, fields});
  session_->note(type, fields, Scheduler::instance().clock());
}

std::string MintTestbed::replay_fit(const mint::Point2& lo, const mint::Point2& hi) {
  mint::agent::TestbedConfig config = session_->testbed();
  config.scale = mint::ns2::fit_scale(config, lo, hi);
  const std::string said = mint::ns2::describe_fit(config.scale, lo, hi, mint::ns2::reachable_rect(config));
  rebuild(config);
  note("fit", {{"field_m", {lo.x, lo.y, hi.x, hi.y}},
               {"sim_m_per_arena_in", config.scale.sim_m_per_arena_in},
               {"origin_sim_m", {config.scale.origin_sim_m.x, config.scale.origin_sim_m.y}},
               {"detail", said}});
  return said;
}

std::string MintTestbed::replay_stage(bool place, const std::vector<std::string>& list) {
  using mint::ns2::parse_number;
  if (list.size() % 3 != 0) throw ArgumentError("staging wants node x y triples");
  std::vector<std::pair<std::string, mint::Point2>> wanted;
  for (size_t i = 0; i < list.size(); i += 3) {
    const int node = static_cast<int>(parse_number(list[i], "node"));
    wanted.push_back({session_->robot_of(node),
                      session_->map().to_arena({parse_number(list[i + 1], "x"), parse_number(list[i + 2], "y")})});
  }
  std::vector<mint::Point2> others;  // robots that keep their places
  for (const auto& r : session_->testbed().robots) {
    bool moved = false;
    for (const auto& w : wanted) moved = moved || w.first == r.id;
    if (!moved) others.push_back({r.start.x, r.start.y});
  }
  const auto placed = mint::ns2::place_robots(session_->testbed(), wanted, others, mint::ns2::staging_separation_in());
  mint::agent::TestbedConfig config = session_->testbed();
  std::string out;
  for (const auto& p : placed) {
    const mint::Point2 sim = session_->map().to_sim(p.placed_in);
    out += p.robot + " " + std::to_string(sim.x) + " " + std::to_string(sim.y) + " " +
           std::to_string(session_->map().length_to_sim(p.moved_in())) + " ";
    for (auto& r : config.robots)
      if (r.id == p.robot) r.start = {p.placed_in.x, p.placed_in.y, r.start.theta};
  }
  if (place) {
    for (const auto& r : config.robots)
      if (r.link != "virtual" || !r.noded.empty() || config.agent != "embedded")
        throw ArgumentError("robot " + r.id + " is not an embedded virtual robot: it cannot be placed, only driven");
    rebuild(config);
  }
  return out;
}

// The commands behind mint-replay (tcl/mint-replay.tcl).
int MintTestbed::replay_command(const std::string& cmd, int argc, const char* const* argv) {
  using mint::ns2::parse_number;
  Tcl& tcl = Tcl::instance();
  const double now = Scheduler::instance().clock();
  const auto number = [&](int i, const char* what) { return parse_number(argv[i], what); };
  const auto result = [&](const std::string& text) {
    Tcl_SetObjResult(tcl.interp(), Tcl_NewStringObj(text.c_str(), -1));
    return TCL_OK;
  };
  if (cmd == "replay-fit" && argc == 6)  // replay-fit XLO YLO XHI YHI: returns the mapping said
    return result(replay_fit({number(2, "field x min"), number(3, "field y min")},
                             {number(4, "field x max"), number(5, "field y max")}));
  if (cmd == "replay-stage" && argc == 4) {  // replay-stage place|plan {node x y ...}: "robot x y moved_m" each
    int count = 0;
    const char** items = nullptr;
    if (Tcl_SplitList(tcl.interp(), argv[3], &count, &items) != TCL_OK) return TCL_ERROR;
    const std::vector<std::string> list(items, items + count);
    Tcl_Free(reinterpret_cast<char*>(items));
    return result(replay_stage(std::string(argv[2]) == "place", list));
  }
  if (cmd == "replay-reachable" && argc == 4) {  // replay-reachable X Y: "x_m y_m moved_m", the nearest reachable point
    const auto& map = session_->map();
    const mint::Point2 want = map.to_arena({number(2, "x"), number(3, "y")});
    const mint::Point2 sim = map.to_sim(mint::ns2::nearest_reachable(session_->testbed(), want));
    return result(std::to_string(sim.x) + " " + std::to_string(sim.y) + " " +
                  std::to_string(std::hypot(sim.x - number(2, "x"), sim.y - number(3, "y"))));
  }
  if (cmd == "replay-speed-limits" && argc == 3) {
    const auto [lo, hi] = session_->speed_limits_m_s(mobile_node(argv[2])->nodeid());
    return result(std::to_string(lo) + " " + std::to_string(hi));
  }
  if (cmd == "replay-initial" && argc == 5) {  // replay-initial NODE X Y
    session_->fidelity().set_initial(mobile_node(argv[2])->nodeid(), now, {number(3, "x"), number(4, "y")});
    return TCL_OK;
  }
  if (cmd == "replay-leg" && argc == 8) {  // replay-leg NODE X Y SPEED SLOW ID: the leg starting now
    const int node = mobile_node(argv[2])->nodeid();
    const mint::Point2 target{number(3, "x"), number(4, "y")};
    const double speed = number(5, "speed");
    session_->fidelity().add_leg(node, now, target, speed, std::string(argv[6]) == "1");
    const mint::Point2 from = session_->fidelity().intended(node, now);
    const long id = static_cast<long>(number(7, "request id"));
    if (id > 0 && speed > 0) session_->fidelity().expect(id, node, now + mint::distance(from, target) / speed);
    return TCL_OK;
  }
  if (cmd == "replay-refused" && argc == 4) {  // replay-refused NODE WHY
    session_->replay_refused(mobile_node(argv[2])->nodeid(), now, argv[3]);
    return TCL_OK;
  }
  if (cmd == "replay-note" && argc == 4) {  // replay-note TYPE JSON-OBJECT
    note(argv[2], nlohmann::json::parse(argv[3]));
    return TCL_OK;
  }
  if (cmd == "replay-outcome" && argc == 3)  // "" while the move is under way
    return result(session_->outcome_of(static_cast<long>(number(2, "request id"))));
  if (cmd == "replay-fidelity" && argc == 2) return result(session_->finish_fidelity(now));
  return fail("mint-replay", "bad internal call \"" + cmd + "\" with " + std::to_string(argc - 2) + " arguments");
}

int MintTestbed::command(int argc, const char* const* argv) {
  const std::string cmd = argc > 1 ? argv[1] : "";
  const double now = Scheduler::instance().clock();
  std::optional<IeeeFloatingPoint> ieee;
  if (cmd != "move") ieee.emplace();  // move applies its results (MobileNode, Tcl) outside
  try {
    if (cmd ==
        "load") {  // load FILE LOG MODE ?SEED? ?twin? (tcl/mint.tcl; SEED: MINT_SEED, a sweep's replica; twin: ./mint check)
      if (argc < 5 || argc > 7) return fail("mint-testbed", "wrong # args: should be \"mint-testbed FILE\"");
      if (session_) return fail("mint-testbed", "a testbed is already loaded");
      const std::string mode = argv[4];
      if (mode != "real-time" && mode != "virtual-time")
        return fail("mint-testbed", "unknown scheduler mode \"" + mode + "\"");
      real_time_ = mode == "real-time";
      auto testbed = mint::agent::load_testbed(argv[2]);
      bool twin = false;
      for (int i = 5; i < argc; ++i) {
        if (std::string(argv[i]) == "twin") {
          twin = true;
          continue;
        }
        char* end = nullptr;
        const unsigned long seed = std::strtoul(argv[i], &end, 10);
        if (!*argv[i] || *end || argv[i][0] == '-' || seed > 0xffffffffUL)
          return fail("mint-testbed", std::string("seed \"") + argv[i] + "\" is not a number 0..4294967295");
        testbed.seed = static_cast<unsigned>(seed);
      }
      std::string twin_fallback;
      if (twin) testbed = mint::ns2::virtual_twin(std::move(testbed), &twin_fallback);
      if (!real_time_ && testbed.has_radios())
        return fail("mint-testbed", testbed.file +
                                        " gives robots real radios (a hybrid experiment), which runs on the wall "
                                        "clock: call \"$ns use-scheduler RealTime\" before mint-testbed");
      auto agent = mint::agent::make_agent(
          testbed, real_time_ ? mint::agent::TestbedTime::Wall : mint::agent::TestbedTime::Virtual);
      log_path_ = argv[3];
      auto log = std::make_unique<std::ofstream>(log_path_);
      if (!*log) return fail("mint-testbed", "cannot write " + log_path_);
      const int ready_fd = agent->reports_ready_fd();
      session_ = std::make_unique<mint::ns2::Session>(std::move(testbed), std::move(agent), std::move(log), log_path_);
      Tcl_CreateExitHandler(on_exit, this);
      static const bool at_exit_registered = std::atexit(at_process_exit) == 0;  // once per process
      if (!at_exit_registered) std::fprintf(stderr, "mint: warning: no exit hook (an uncaught error may leave robots driving)\n");
      testbed_at_exit = this;
      // SIGINT/SIGTERM (./mint stop, Ctrl-C): the run's thread stops the
      // robots; a second signal sends stop to the nodeds without it.
      const std::string file = session_->testbed().file;
      bool nodeds = false;
      for (const auto& r : session_->testbed().robots) nodeds = nodeds || !r.noded.empty();
      signals_ = std::make_unique<mint::ns2::SignalGuard>([file, nodeds](int) {
        if (nodeds) std::fprintf(stderr, "mint: %s\n", mint::view::stop_nodeds(file, 2.0).c_str());
      });
      if (real_time_) {
        Tcl_CreateFileHandler(signals_->fd(), TCL_READABLE, on_signal_ready, this);
      } else {
        // The script schedules its events after this: the first check one
        // cycle in, later ones follow the simulation's events.
        Scheduler::instance().schedule(&signal_check_, &signal_check_.event, session_->cycle_s());
        signal_check_.scheduled = true;
      }
      const char* quiet = std::getenv("MINT_QUIET");
      progress_ = std::make_unique<mint::ns2::ProgressLine>(isatty(STDOUT_FILENO) == 1 &&
                                                            !(quiet && *quiet && std::string(quiet) != "0"));
      if (real_time_ && ready_fd >= 0) watch_reports(ready_fd);
      const auto slash = log_path_.find_last_of('/');
      start_view(slash == std::string::npos ? "." : log_path_.substr(0, slash));
      // ./mint check says which fidelity the twin ran, and why not the model.
      if (twin) note("twin", {{"pose_source", mint::testbed::pose_source_name(session_->testbed().pose_source)}, {"why_not_model", twin_fallback}});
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
        // daemon interface ?server-key client-keys-dir?: off loopback ns
        // authenticates to the radiod with the testbed's client identity.
        std::vector<const char*> parts = {r.radio->daemon.c_str(), r.radio->interface.c_str()};
        if (!r.radio->daemon_public_z85.empty()) {
          parts.push_back(r.radio->daemon_public_z85.c_str());
          parts.push_back(session_->testbed().client_keys_dir.c_str());
        }
        char* list = Tcl_Merge(static_cast<int>(parts.size()), parts.data());
        Tcl_SetObjResult(Tcl::instance().interp(), Tcl_NewStringObj(list, -1));
        Tcl_Free(list);
      }
      return TCL_OK;
    }
    if (cmd.rfind("replay-", 0) == 0) return replay_command(cmd, argc, argv);
    if (cmd == "end-reason" && argc == 3) {  // end-reason TEXT: why the run is ending (tcl/mint.tcl's tkerror)
      end_reason_ = argv[2];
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
