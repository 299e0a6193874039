#pragma once
// mint.jsonl, written in one place: one JSON object per line, each with `t`
// (simulation seconds) and `type`. Every record type and its fields are
// listed once, in the README's "mint.jsonl records" table; users' scripts,
// mint-plot, mint-render, the browser view and the Tcl tests parse them, so
// fields only grow (DESIGN.md: nothing renamed or removed without a major
// version).
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <string>

#include "mobility-agent/agent.hpp"
#include "ns2-mint/coordinates.hpp"
#include "ns2-mint/fidelity.hpp"
#include "ns2-mint/move_arguments.hpp"
#include "testbed/testbed_config.hpp"

namespace mint::ns2 {

class MintLog {
 public:
  // out may be null (no mint.jsonl: every record is dropped). The map must
  // outlive the log. A write that fails (disk full) throws
  // std::runtime_error naming `name`: a log with a record lost would not be
  // the run's.
  MintLog(std::unique_ptr<std::ostream> out, std::string name, const CoordinateMap& map);

  void testbed(const testbed::TestbedConfig& testbed, agent::PoseOrigin pose_source);
  void attach(double t_s, int node, const std::string& robot, const Pose2& pose);
  void request(const agent::MoveRequest& request, int node, const MoveTarget& target);
  void report(double t_s, const std::string& name, const std::string& value);
  void event(const agent::AgentEvent& event);
  // node < 0: the robot carries no node (no "node" field).
  void plan(const agent::PlannedPath& plan, int node);
  void pose(const agent::PoseReport& pose, int node, std::optional<double> lag_ms);
  void outcome(const agent::MoveOutcome& outcome, int node, std::optional<double> due_s);
  // A replayed leg the experiment's end ended (blocked or superseded).
  void ended_by_experiment(double t_s, agent::RequestId id, const std::string& robot, int node,
                           const agent::MoveReason& reason, const Pose2& pose, std::optional<double> due_s);
  void lag(double t_s, nlohmann::json summary);
  void replay_refused(double t_s, int node, const std::string& why);
  void fidelity(double t_s, const NodeFidelity& f, const std::string& robot, nlohmann::json intended_m);
  // A record of a type the Tcl layer names (fit, staging, replay, twin, end, ...).
  void note(double t_s, const std::string& type, const nlohmann::json& fields);

 private:
  void write(const nlohmann::json& record);

  std::unique_ptr<std::ostream> out_;
  std::string name_;
  const CoordinateMap& map_;
};

}  // namespace mint::ns2
