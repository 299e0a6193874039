// The mint-* commands and the lockstep tick (see mint_testbed.hpp).
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>

#include "mobility-agent/agent_factory.hpp"
#include "ns2-mint/ns/mint_testbed.hpp"
#include "ns2-mint/twin.hpp"
#include "view/camera_image.hpp"
#include "view/stop_nodeds.hpp"

namespace mint::ns2 {

MintTestbed* MintTestbed::at_exit = nullptr;

namespace {

class MintTestbedClass : public TclClass {
 public:
  MintTestbedClass() : TclClass("MintTestbed") {}
  TclObject* create(int, const char* const*) override { return new MintTestbed; }
  // The extension's plain commands are created with its class, once the
  // interpreter exists.
  void bind() override {
    TclClass::bind();
    register_replay_parse(Tcl::instance().interp());
  }
} class_mint_testbed;

}  // namespace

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

void MintTestbed::apply(const TickResult& result) {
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
  if (MintTestbed::at_exit == this) MintTestbed::at_exit = nullptr;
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
  TickResult result;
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

int MintTestbed::command(int argc, const char* const* argv) {
  const std::string cmd = argc > 1 ? argv[1] : "";
  const double now = Scheduler::instance().clock();
  std::optional<IeeeFloatingPoint> ieee;
  if (cmd != "move") ieee.emplace();  // move applies its results (MobileNode, Tcl) outside
  try {
    if (cmd == "load") return load_command(argc, argv);
    if (cmd == "needs-real-time") return needs_real_time_command(argc, argv);
    if (!session_) return fail("mint-" + cmd, "no testbed loaded: call \"mint-testbed FILE\" first");
    if (cmd == "attach" || cmd == "move") check_scheduler_mode();
    if (cmd.rfind("replay-", 0) == 0) return replay_command(cmd, argc, argv);
    if (const auto done = node_command(cmd, argc, argv, now)) return *done;
    if (const auto done = run_command(cmd, argc, argv, now)) return *done;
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

// load FILE LOG MODE ?SEED? ?twin? (tcl/mint.tcl; SEED: MINT_SEED, a
// sweep's replica; twin: ./mint check)
int MintTestbed::load_command(int argc, const char* const* argv) {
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
  if (twin) testbed = virtual_twin(std::move(testbed), &twin_fallback);
  if (!real_time_ && testbed.has_radios())
    return fail("mint-testbed", testbed.file +
                                    " gives robots real radios (a hybrid experiment), which runs on the wall "
                                    "clock: call \"$ns use-scheduler RealTime\" before mint-testbed");
  auto agent =
      mint::agent::make_agent(testbed, real_time_ ? mint::agent::TestbedTime::Wall : mint::agent::TestbedTime::Virtual);
  log_path_ = argv[3];
  auto log = std::make_unique<std::ofstream>(log_path_);
  if (!*log) return fail("mint-testbed", "cannot write " + log_path_);
  const int ready_fd = agent->reports_ready_fd();
  session_ = std::make_unique<Session>(std::move(testbed), std::move(agent), std::move(log), log_path_);
  install_end_hooks();
  const char* quiet = std::getenv("MINT_QUIET");
  progress_ =
      std::make_unique<ProgressLine>(isatty(STDOUT_FILENO) == 1 && !(quiet && *quiet && std::string(quiet) != "0"));
  if (real_time_ && ready_fd >= 0) watch_reports(ready_fd);
  const auto slash = log_path_.find_last_of('/');
  start_view(slash == std::string::npos ? "." : log_path_.substr(0, slash));
  // ./mint check says which fidelity the twin ran, and why not the model.
  if (twin)
    note("twin", {{"pose_source", mint::testbed::pose_source_name(session_->testbed().pose_source)},
                  {"why_not_model", twin_fallback}});
  return TCL_OK;
}

void MintTestbed::install_end_hooks() {
  Tcl_CreateExitHandler(on_exit, this);
  static const bool at_exit_registered = std::atexit(at_process_exit) == 0;  // once per process
  if (!at_exit_registered)
    std::fprintf(stderr, "mint: warning: no exit hook (an uncaught error may leave robots driving)\n");
  MintTestbed::at_exit = this;
  // SIGINT/SIGTERM (./mint stop, Ctrl-C): the run's thread stops the
  // robots; a second signal sends stop to the nodeds without it.
  const std::string file = session_->testbed().file;
  bool nodeds = false;
  for (const auto& r : session_->testbed().robots) nodeds = nodeds || !r.noded.empty();
  signals_ = std::make_unique<SignalGuard>([file, nodeds](int) {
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
}

// needs-real-time FILE (tcl/mint.tcl)
int MintTestbed::needs_real_time_command(int argc, const char* const* argv) {
  if (argc != 3)
    return fail("mint-testbed-needs-real-time", "wrong # args: should be \"mint-testbed-needs-real-time FILE\"");
  {
    const auto tb = mint::agent::load_testbed(argv[2]);
    Tcl::instance().resultf("%d", tb.has_real_cameras() || tb.has_radios() ? 1 : 0);
  }
  return TCL_OK;
}

// The commands on a node: $node mint-attach, mint-move, mint-on-arrival, ...
std::optional<int> MintTestbed::node_command(const std::string& cmd, int argc, const char* const* argv, double now) {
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
  return std::nullopt;
}

// The run's own commands: mint-report, the radio of a robot, the end reason, the cycle.
std::optional<int> MintTestbed::run_command(const std::string& cmd, int argc, const char* const* argv, double now) {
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
  if (cmd == "end-reason" && argc == 3) {  // end-reason TEXT: why the run is ending (tcl/mint.tcl's tkerror)
    end_reason_ = argv[2];
    return TCL_OK;
  }
  if (cmd == "cycle") {
    Tcl::instance().resultf("%.6f", session_->cycle_s());
    return TCL_OK;
  }
  return std::nullopt;
}

}  // namespace mint::ns2
