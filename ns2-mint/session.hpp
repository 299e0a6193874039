#pragma once
// What one `mint-testbed FILE` call sets up, independent of ns-2's classes so
// it can be unit-tested: the testbed, its mobility agent, which node rides
// which robot, pending arrival callbacks, and the mint.jsonl log. The ns-2
// layer (ns/mint_testbed.cc) turns its results into MobileNode updates and
// Tcl callbacks.
#include <map>
#include <nlohmann/json.hpp>
#include <utility>
#include <memory>
#include <ostream>
#include <set>
#include <string>
#include <vector>

#include "mobility-agent/agent.hpp"
#include "testbed/testbed_config.hpp"
#include "ns2-mint/coordinates.hpp"
#include "ns2-mint/fidelity.hpp"
#include "ns2-mint/lag_meter.hpp"
#include "ns2-mint/mint_log.hpp"
#include "ns2-mint/move_arguments.hpp"

namespace mint::ns2 {

// Where to put a node, in simulation coordinates.
struct NodeUpdate {
  int node = 0;
  double x_m = 0, y_m = 0;
  double heading_rad = 0;
  double vx_m_s = 0, vy_m_s = 0;  // measured velocity, for extrapolation until the next tick
};

// An arrival callback to run: the node's script with these arguments appended
// (request id, result "arrived" or the failure reason, x and y in metres).
struct ArrivalCallback {
  int node = 0;
  std::string script;
  std::vector<std::string> args;
};

struct TickResult {
  std::vector<NodeUpdate> updates;
  std::vector<ArrivalCallback> callbacks;
};

class Session {
 public:
  // log may be null (no mint.jsonl). A write to it that fails (disk full)
  // throws std::runtime_error naming log_name.
  Session(agent::TestbedConfig testbed, std::unique_ptr<agent::MobilityAgent> agent, std::unique_ptr<std::ostream> log,
          std::string log_name = "mint.jsonl");
  ~Session();  // a last lag summary (real time); a failed write is said on stderr

  const agent::TestbedConfig& testbed() const { return testbed_; }
  const CoordinateMap& map() const { return map_; }
  double cycle_s() const { return testbed_.cycle_s; }

  // Binds a node to a robot; returns where the node is now (the robot's pose).
  NodeUpdate attach(int node, const std::string& robot, double now_s);
  agent::RequestId move(int node, const std::vector<std::string>& args, double now_s);
  // The checks of move() without moving (throws ArgumentError).
  MoveTarget check_move(int node, const std::vector<std::string>& args) const;
  void on_arrival(int node, const std::string& script);
  // "x y heading_deg" of the node's robot, in simulation metres / degrees.
  std::string position(int node) const;
  // mint-report NAME VALUE: a figure of the experiment's own, as a "report"
  // record in mint.jsonl (a number when VALUE is one). Throws ArgumentError
  // for an empty or non-identifier name.
  void report(const std::string& name, const std::string& value, double now_s);
  const std::string& robot_of(int node) const;

  // One lockstep tick: advance the testbed to now_s and collect its reports.
  // Real time: poses carry their capture time; each one's lag to this call
  // is logged ("lag_ms") and a cumulative "lag" summary line is written
  // every kLagSummaryEveryS of simulated time.
  TickResult tick(double now_s);
  const LagMeter& lag() const { return lag_; }
  static constexpr double kLagSummaryEveryS = 5.0;
  bool busy() const { return agent_->busy(); }
  // No move was submitted yet: the testbed may still be rebuilt (fit, staging).
  bool untouched() const { return next_request_ == 1; }
  long moves_submitted() const { return next_request_ - 1; }
  long moves_ended() const { return static_cast<long>(ended_.size()); }
  const std::map<int, std::string>& arrival_scripts() const { return arrival_script_; }
  const std::map<int, std::string>& robots_by_node() const { return robot_by_node_; }
  // The slowest and fastest speeds the node's robot drives, in m/s.
  std::pair<double, double> speed_limits_m_s(int node) const;

  // A replayed scenario (mint-replay): the intended trajectories, which
  // requests carry its legs, and legs the testbed refused; see fidelity.hpp.
  Fidelity& fidelity() { return fidelity_; }
  void replay_refused(int node, double t_s, const std::string& why);
  // A record of the given type with these fields (replay notes: the fit,
  // staging, which nodes ride robots).
  void note(const std::string& type, const nlohmann::json& fields, double t_s);
  // The fidelity figures up to now_s: one "fidelity" record per replayed node
  // in mint.jsonl (once) and the table for the terminal ("" without a replay).
  std::string finish_fidelity(double now_s);
  // The end of the experiment ends every replayed leg still under way, as a
  // successor would: "blocked" if other robots were keeping the robot from
  // its target then, else "superseded" (late), with "ended_by" saying the
  // experiment's end came first. At exit, before the robots are stopped
  // (the stop's own outcomes for these moves are then not logged again).
  void end_replay_moves(double end_s);
  // How a request ended ("" while it is under way or unknown).
  std::string outcome_of(agent::RequestId id) const;

  // The operator's stop (the browser view's button; `source` says who):
  // the agent halts every robot within a cycle, ending each move with
  // reason "operator stop", and refuses moves until operator_resume(). A
  // move asked for meanwhile is no Tcl error: it ends at once the same way,
  // its outcome and callback coming with the next tick.
  void operator_stop(const std::string& source) { agent_->operator_stop(source); }
  void operator_resume(const std::string& source) { agent_->operator_resume(source); }
  // The browser view's camera panel (see MobilityAgent::camera_rois).
  void keep_camera_rois(bool keep) { agent_->keep_camera_rois(keep); }
  agent::CameraRois camera_rois(const std::string& camera) const { return agent_->camera_rois(camera); }

 private:
  void log_lag_summary(double now_s);
  // The steps of tick(): what the agent reported, logged and turned into
  // node updates and arrival callbacks.
  void take_events(const agent::StepReport& report);
  void take_poses(const agent::StepReport& report, double now_s, TickResult& result);
  void take_outcomes(const agent::StepReport& report, TickResult& result);
  int node_of(const std::string& robot) const;

  agent::TestbedConfig testbed_;
  CoordinateMap map_;
  std::unique_ptr<agent::MobilityAgent> agent_;
  MintLog log_;  // after map_, which it reads
  std::map<int, std::string> robot_by_node_;
  std::map<int, std::string> arrival_script_;
  std::map<std::string, agent::PoseReport> last_pose_;  // previous report, for velocity
  agent::RequestId next_request_ = 1;
  std::vector<agent::MoveOutcome> refused_;  // moves the operator stop refused, reported by the next tick
  LagMeter lag_;
  double last_lag_summary_s_ = 0.0;
  std::map<agent::RequestId, agent::MoveReason> ended_;  // outcome reason by request
  std::set<std::string> blocked_now_;  // robots whose move is blocked ("blocked" event, until "resume" or its outcome)
  Fidelity fidelity_;
  bool fidelity_written_ = false;
};

}  // namespace mint::ns2
