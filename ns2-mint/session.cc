#include "ns2-mint/session.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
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

}  // namespace

Session::Session(agent::TestbedConfig testbed, std::unique_ptr<agent::MobilityAgent> agent,
                 std::unique_ptr<std::ostream> log)
    : testbed_(std::move(testbed)), map_(testbed_.scale), agent_(std::move(agent)), log_(std::move(log)) {
  json header = {{"t", 0.0},
                 {"type", "testbed"},
                 {"file", testbed_.file},
                 {"arena", {{"width_in", testbed_.width_in}, {"height_in", testbed_.height_in}}},
                 {"scale",
                  {{"sim_m_per_arena_in", testbed_.scale.sim_m_per_arena_in},
                   {"origin_sim_m", {testbed_.scale.origin_sim_m.x, testbed_.scale.origin_sim_m.y}}}},
                 {"cycle_ms", testbed_.cycle_s * 1000.0},
                 {"pose_source", agent_->pose_source()},
                 {"seed", testbed_.seed}};
  json obstacles = json::array();
  for (const auto& poly : testbed_.obstacles) {
    json pts = json::array();
    for (const auto& p : poly) pts.push_back({p.x, p.y});
    obstacles.push_back(pts);
  }
  header["obstacles"] = obstacles;
  json robots = json::array();
  for (const auto& r : testbed_.robots)
    robots.push_back({{"id", r.id}, {"radius_in", r.radius_in}, {"start", {r.start.x, r.start.y, deg(r.start.theta)}}});
  header["robots"] = robots;
  json cameras = json::array();
  for (const auto& c : testbed_.cameras) cameras.push_back({{"id", c.id}, {"source", c.source}});
  header["cameras"] = cameras;
  log_line(header.dump());
}

void Session::log_line(const std::string& line) {
  if (!log_) return;
  *log_ << line << '\n';
  log_->flush();  // a script may end with exit at any time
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
  const Point2 sim = map_.to_sim({p.x, p.y});
  log_line(json{
      {"t", r6(now_s)}, {"type", "attach"}, {"node", node}, {"robot", robot}, {"x_m", r6(sim.x)}, {"y_m", r6(sim.y)}}
               .dump());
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
    agent_->submit(request);
  } catch (const std::invalid_argument& e) {
    throw ArgumentError(std::string("rejected by the testbed: ") + e.what());  // the Tcl layer names mint-move
  }
  ++next_request_;
  const Point2 sim = map_.to_sim(target.target_in);
  log_line(json{{"t", r6(now_s)},
                {"type", "request"},
                {"id", request.id},
                {"node", node},
                {"robot", robot},
                {"target_in", {r6(target.target_in.x), r6(target.target_in.y)}},
                {"target_m", {r6(sim.x), r6(sim.y)}},
                {"speed_mm_s", r6(target.speed_mm_s)},
                {"speed_m_s", r6(map_.speed_to_sim_m_s(target.speed_mm_s))},
                {"strict", target.strict}}
               .dump());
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
  json line = {{"t", r6(now_s)}, {"type", "report"}, {"name", name}};
  char* end = nullptr;
  const double number = std::strtod(value.c_str(), &end);
  if (!value.empty() && end == value.c_str() + value.size() && std::isfinite(number))
    line["value"] = number;
  else
    line["value"] = value;
  log_line(line.dump());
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
  const agent::StepReport report = agent_->advance_to(now_s);
  for (const auto& e : report.events)
    log_line(
        json{{"t", r6(e.t_s)}, {"type", "event"}, {"robot", e.robot}, {"kind", e.kind}, {"detail", e.detail}}.dump());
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
    json line = {{"t", r6(pose.t_s)},       {"type", "pose"},          {"robot", pose.robot},
                 {"x_in", r6(pose.pose.x)}, {"y_in", r6(pose.pose.y)}, {"theta_deg", r6(deg(pose.pose.theta))},
                 {"x_m", r6(sim.x)},        {"y_m", r6(sim.y)},        {"source", pose.source}};
    if (node >= 0) line["node"] = node;
    if (pose.captured_wall_s > 0) {
      const double lag_ms = (arrived_wall_s - pose.captured_wall_s) * 1000.0;
      lag_.record(lag_ms);
      line["lag_ms"] = std::round(lag_ms * 1000.0) / 1000.0;
    }
    if (pose.source != "ground-truth") {
      line["err_in"] = r6(pose.error_in);
      line["inliers"] = pose.inliers;
      line["cameras"] = pose.cameras;
    }
    log_line(line.dump());
    if (node >= 0) result.updates.push_back(update);
  }
  for (const auto& outcome : report.outcomes) {
    const int node = node_of(outcome.robot);
    const Point2 sim = map_.to_sim({outcome.final_pose.x, outcome.final_pose.y});
    json line = {{"t", r6(outcome.t_s)},
                 {"type", "outcome"},
                 {"id", outcome.id},
                 {"robot", outcome.robot},
                 {"arrived", outcome.arrived},
                 {"reason", outcome.reason},
                 {"x_in", r6(outcome.final_pose.x)},
                 {"y_in", r6(outcome.final_pose.y)},
                 {"x_m", r6(sim.x)},
                 {"y_m", r6(sim.y)},
                 {"path_in", r6(outcome.path_in)},
                 {"closest_in", r6(outcome.closest_in)},
                 {"closest_m", r6(map_.length_to_sim(outcome.closest_in))}};
    if (outcome.blocked_since_s >= 0) {
      line["blocked_by"] = outcome.blocked_by;
      line["blocked_since"] = r6(outcome.blocked_since_s);
    }
    if (node >= 0) line["node"] = node;
    log_line(line.dump());
    auto script = arrival_script_.find(node);
    if (node >= 0 && script != arrival_script_.end())
      result.callbacks.push_back(
          {node,
           script->second,
           {std::to_string(outcome.id), outcome.arrived ? "arrived" : outcome.reason, num(sim.x), num(sim.y)}});
  }
  if (lag_.count() > 0 && now_s >= last_lag_summary_s_ + kLagSummaryEveryS) log_lag_summary(now_s);
  return result;
}

void Session::log_lag_summary(double now_s) {
  last_lag_summary_s_ = now_s;
  json line = lag_.summary();
  line["t"] = r6(now_s);
  line["type"] = "lag";
  log_line(line.dump());
}

Session::~Session() {
  if (lag_.count() > 0) log_lag_summary(last_lag_summary_s_);
}

}  // namespace mint::ns2
