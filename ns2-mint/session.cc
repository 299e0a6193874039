#include "ns2-mint/session.hpp"

#include "ns2-mint/fit.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <optional>
#include <cmath>
#include <cstdlib>
#include <iomanip>
#include <sstream>

namespace mint::ns2 {
namespace {

using nlohmann::json;

double deg(double rad) { return rad * 180.0 / kPi; }

// Rounded for the log: micro-inches and micro-seconds are plenty.
double r6(double v) { return std::round(v * 1e6) / 1e6; }

std::string num(double v) {
  std::ostringstream s;
  s << std::setprecision(10) << v;
  return s.str();
}

// A move asked for while the operator stop latches ends where the robot stands.
agent::MoveOutcome refused_by_operator_stop(const agent::MoveRequest& request, const agent::MobilityAgent& agent,
                                            const agent::RobotConfig& robot) {
  agent::MoveOutcome outcome;
  outcome.id = request.id;
  outcome.robot = request.robot;
  outcome.t_s = request.issued_at_s;
  outcome.arrived = false;
  outcome.reason = {agent::MoveEnd::OperatorStop, ""};
  const auto pose = agent.last_pose(request.robot);
  outcome.final_pose = pose ? pose->pose : robot.start;
  return outcome;
}

// A node is late when it is more than a robot's diameter off its intended
// position: then it is visibly somewhere else.
double late_threshold_m(const agent::TestbedConfig& testbed) {
  double r = agent::RobotConfig{}.radius_in;
  for (const auto& robot : testbed.robots) r = std::max(r, robot.radius_in);
  return 2.0 * r * testbed.scale.sim_m_per_arena_in;
}

// The testbed file's scale: {fit_field_m: [W, H]} becomes the scale that fits it.
agent::TestbedConfig fitted(agent::TestbedConfig testbed) {
  if (testbed.scale.fit_field_m) {
    testbed.scale = fit_scale(testbed, {0, 0}, *testbed.scale.fit_field_m);
  }
  return testbed;
}

}  // namespace

Session::Session(agent::TestbedConfig testbed, std::unique_ptr<agent::MobilityAgent> agent,
                 std::unique_ptr<std::ostream> log, std::string log_name)
    : testbed_(fitted(std::move(testbed))),
      map_(testbed_.scale),
      agent_(std::move(agent)),
      log_(std::move(log), std::move(log_name), map_),
      fidelity_(late_threshold_m(testbed_)) {
  log_.testbed(testbed_, agent_->pose_source());
}

int Session::node_of(const std::string& robot) const {
  for (const auto& [node, r] : robot_by_node_)
    if (r == robot) return node;
  return -1;
}

const std::string& Session::robot_of(int node) const {
  auto it = robot_by_node_.find(node);
  if (it == robot_by_node_.end())
    throw ArgumentError("node " + std::to_string(node) + " has no robot: call \"$node mint-attach ROBOT\" first");
  return it->second;
}

NodeUpdate Session::attach(int node, const std::string& robot, double now_s) {
  const agent::RobotConfig* rc = testbed_.find_robot(robot);
  if (!rc) {
    std::string known;
    for (const auto& r : testbed_.robots) known += (known.empty() ? "" : ", ") + r.id;
    throw ArgumentError("unknown robot \"" + robot + "\": the testbed " + testbed_.file + " has " + known);
  }
  const int other = node_of(robot);
  if (other >= 0 && other != node)
    throw ArgumentError("robot " + robot + " already carries node " + std::to_string(other));
  if (robot_by_node_.count(node) && robot_by_node_[node] != robot)
    throw ArgumentError("node " + std::to_string(node) + " is already attached to robot " + robot_by_node_[node]);
  robot_by_node_[node] = robot;
  const auto pose = agent_->last_pose(robot);
  const Pose2 p = pose ? pose->pose : rc->start;
  log_.attach(now_s, node, robot, p);
  const Point2 sim = map_.to_sim({p.x, p.y});
  return NodeUpdate{node, sim.x, sim.y, p.theta, 0.0, 0.0};
}

MoveTarget Session::check_move(int node, const std::vector<std::string>& args) const {
  return ns2::check_move(args, testbed_, *testbed_.find_robot(robot_of(node)), map_);
}

agent::RequestId Session::move(int node, const std::vector<std::string>& args, double now_s) {
  const std::string& robot = robot_of(node);
  const MoveTarget target = check_move(node, args);
  agent::MoveRequest request{next_request_, robot, target.target_in, target.speed_mm_s, now_s, target.strict};
  try {
    if (agent_->operator_stopped())
      refused_.push_back(refused_by_operator_stop(request, *agent_, *testbed_.find_robot(robot)));
    else
      agent_->submit(request);
  } catch (const std::invalid_argument& e) {
    throw ArgumentError(std::string("rejected by the testbed: ") + e.what());  // the Tcl layer names mint-move
  }
  ++next_request_;
  fidelity_.request(node, now_s);
  log_.request(request, node, target);
  return request.id;
}

void Session::on_arrival(int node, const std::string& script) {
  robot_of(node);  // must be attached
  if (script.empty())
    arrival_script_.erase(node);
  else
    arrival_script_[node] = script;
}

void Session::report(const std::string& name, const std::string& value, double now_s) {
  const bool identifier = !name.empty() && std::all_of(name.begin(), name.end(), [](unsigned char c) {
    return std::isalnum(c) || c == '_' || c == '-' || c == '.';
  });
  if (!identifier) throw ArgumentError("name \"" + name + "\" must be letters, digits, _ - or . (and not empty)");
  log_.report(now_s, name, value);
}

std::string Session::position(int node) const {
  const std::string& robot = robot_of(node);
  const auto pose = agent_->last_pose(robot);
  const Pose2 p = pose ? pose->pose : testbed_.find_robot(robot)->start;
  const Point2 sim = map_.to_sim({p.x, p.y});
  return num(sim.x) + " " + num(sim.y) + " " + num(deg(p.theta));
}

TickResult Session::tick(double now_s) {
  TickResult result;
  agent::StepReport report = agent_->advance_to(now_s);
  report.outcomes.insert(report.outcomes.begin(), refused_.begin(), refused_.end());
  refused_.clear();
  take_events(report);
  take_poses(report, now_s, result);
  take_outcomes(report, result);
  if (lag_.count() > 0 && now_s >= last_lag_summary_s_ + kLagSummaryEveryS) log_lag_summary(now_s);
  return result;
}

void Session::take_events(const agent::StepReport& report) {
  for (const auto& e : report.events) {
    log_.event(e);
    if (e.kind == agent::EventKind::Blocked) blocked_now_.insert(e.robot);
    if (e.kind == agent::EventKind::Resume) blocked_now_.erase(e.robot);
  }
  for (const auto& plan : report.plans) log_.plan(plan, node_of(plan.robot));
}

void Session::take_poses(const agent::StepReport& report, double now_s, TickResult& result) {
  const double arrived_wall_s = agent::monotonic_now_s();
  for (const auto& pose : report.poses) {
    const int node = node_of(pose.robot);
    const Point2 sim = map_.to_sim({pose.pose.x, pose.pose.y});
    NodeUpdate update{node, sim.x, sim.y, pose.pose.theta, 0.0, 0.0};
    auto prev = last_pose_.find(pose.robot);
    if (prev != last_pose_.end() && pose.t_s > prev->second.t_s) {
      const double dt = pose.t_s - prev->second.t_s;
      update.vx_m_s = map_.length_to_sim(pose.pose.x - prev->second.pose.x) / dt;
      update.vy_m_s = map_.length_to_sim(pose.pose.y - prev->second.pose.y) / dt;
    }
    // Real time: the pose is from its capture time; the node is placed where
    // it is now along the measured velocity.
    const double age_s = std::max(0.0, now_s - pose.t_s);
    update.x_m += update.vx_m_s * age_s;
    update.y_m += update.vy_m_s * age_s;
    last_pose_[pose.robot] = pose;
    std::optional<double> lag_ms;
    if (pose.captured_wall_s > 0) {
      lag_ms = (arrived_wall_s - pose.captured_wall_s) * 1000.0;
      lag_.record(*lag_ms);
    }
    log_.pose(pose, node, lag_ms);
    if (node >= 0) {
      result.updates.push_back(update);
      fidelity_.observe(node, pose.t_s, sim);
    }
  }
}

void Session::take_outcomes(const agent::StepReport& report, TickResult& result) {
  for (const auto& outcome : report.outcomes) {
    // A replayed leg the experiment's end already ended (end_replay_moves):
    // the stop that follows ends it again in the agent; one outcome is enough.
    if (ended_.count(outcome.id)) continue;
    const int node = node_of(outcome.robot);
    ended_[outcome.id] = outcome.reason;
    blocked_now_.erase(outcome.robot);
    log_.outcome(outcome, node, fidelity_.outcome(outcome.id, outcome.t_s, outcome.reason.kind));
    auto script = arrival_script_.find(node);
    if (node >= 0 && script != arrival_script_.end()) {
      const Point2 sim = map_.to_sim({outcome.final_pose.x, outcome.final_pose.y});
      result.callbacks.push_back(
          {node,
           script->second,
           {std::to_string(outcome.id), outcome.arrived ? "arrived" : agent::reason_text(outcome.reason), num(sim.x),
            num(sim.y)}});
    }
  }
}

void Session::log_lag_summary(double now_s) {
  last_lag_summary_s_ = now_s;
  log_.lag(now_s, lag_.summary());
}

std::pair<double, double> Session::speed_limits_m_s(int node) const {
  const agent::RobotConfig& robot = *testbed_.find_robot(robot_of(node));
  return {map_.speed_to_sim_m_s(min_drive_speed_mm_s(robot)), map_.speed_to_sim_m_s(robot.max_speed_mm_s)};
}

void Session::replay_refused(int node, double t_s, const std::string& why) {
  fidelity_.refused(node, t_s);
  log_.replay_refused(t_s, node, why);
}

void Session::note(const std::string& type, const json& fields, double t_s) {
  log_.note(t_s, type, fields);
}

std::string Session::finish_fidelity(double now_s) {
  if (fidelity_.empty()) return "";
  std::ostringstream table;
  table << "fidelity of the replay at t = " << num(r6(now_s)) << " s (distance from the intended trajectory, sim m):\n"
        << "  node robot   mean_m    max_m  late_wp_mean_s  late_wp_max_s  late%  blocked%  slow_legs\n";
  for (const auto& f : fidelity_.summary(now_s)) {
    auto robot = robot_by_node_.find(f.node);
    const std::string robot_id = robot == robot_by_node_.end() ? "-" : robot->second;
    if (!fidelity_written_) {
      json intended = json::array();
      for (const auto& w : fidelity_.plan(f.node)) intended.push_back({r6(w[0]), r6(w[1]), r6(w[2])});
      log_.fidelity(now_s, f, robot_id, std::move(intended));
    }
    char row[200];
    std::snprintf(row, sizeof row, "  %4d %-5s %8.2f %8.2f %15.2f %14.2f %6.1f %9.1f %10d\n", f.node, robot_id.c_str(),
                  f.mean_m, f.max_m, f.mean_late_s, f.max_late_s, 100 * f.late_share, 100 * f.blocked_share,
                  f.slow_legs);
    table << row;
  }
  fidelity_written_ = true;
  return table.str();
}

void Session::end_replay_moves(double end_s) {
  for (const auto& [id, node] : fidelity_.open_requests()) {
    if (ended_.count(id)) continue;
    const std::string& robot = robot_of(node);
    const agent::MoveReason reason{blocked_now_.count(robot) ? agent::MoveEnd::Blocked : agent::MoveEnd::Superseded,
                                   ""};
    const auto pose = agent_->last_pose(robot);
    const Pose2 p = pose ? pose->pose : testbed_.find_robot(robot)->start;
    ended_[id] = reason;
    log_.ended_by_experiment(end_s, id, robot, node, reason, p, fidelity_.outcome(id, end_s, reason.kind));
  }
}

std::string Session::outcome_of(agent::RequestId id) const {
  auto it = ended_.find(id);
  return it == ended_.end() ? "" : agent::reason_text(it->second);
}

Session::~Session() {
  try {
    if (lag_.count() > 0) log_lag_summary(last_lag_summary_s_);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mint: %s\n", e.what());  // a destructor cannot throw; the failed write was said already
  }
}

}  // namespace mint::ns2
