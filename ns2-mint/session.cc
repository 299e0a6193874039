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
  outcome.reason = agent::kOperatorStopReason;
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

// The arena quadrilateral a camera's image covers, for the pictures: from an
// inline homography, or a virtual camera looking straight down; none for a
// calibration file's camera or a tilted one (the tracker's business).
std::optional<Polygon> camera_footprint(const agent::CameraConfig& c) {
  const double w = c.width_px, h = c.height_px;
  const Point2 corners_px[] = {{-0.5, -0.5}, {w - 0.5, -0.5}, {w - 0.5, h - 0.5}, {-0.5, h - 0.5}};
  Polygon out;
  if (c.homography) {
    const auto& m = *c.homography;
    for (const auto& p : corners_px) {
      const double z = m[6] * p.x + m[7] * p.y + m[8];
      if (!(std::abs(z) > 1e-12)) return std::nullopt;
      out.push_back({(m[0] * p.x + m[1] * p.y + m[2]) / z, (m[3] * p.x + m[4] * p.y + m[5]) / z});
    }
    return out;
  }
  if (c.source != "virtual" || !c.calibration_file.empty() || c.tilt_deg != 0.0 || !(c.px_per_in > 0))
    return std::nullopt;
  const double yaw = c.yaw_deg * kPi / 180.0;
  for (const auto& p : corners_px) {
    const double dx = (p.x - (w - 1) / 2) / c.px_per_in, dy = (p.y - (h - 1) / 2) / c.px_per_in;
    out.push_back({c.center_in.x + dx * std::cos(yaw) - dy * std::sin(yaw),
                   c.center_in.y + dx * std::sin(yaw) + dy * std::cos(yaw)});
  }
  return out;
}

}  // namespace

Session::Session(agent::TestbedConfig testbed, std::unique_ptr<agent::MobilityAgent> agent,
                 std::unique_ptr<std::ostream> log, std::string log_name)
    : testbed_(fitted(std::move(testbed))),
      map_(testbed_.scale),
      agent_(std::move(agent)),
      log_(std::move(log)),
      log_name_(std::move(log_name)),
      fidelity_(late_threshold_m(testbed_)) {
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
  for (const auto& c : testbed_.cameras) {
    json camera = {{"id", c.id}, {"source", c.source}};
    if (const auto footprint = camera_footprint(c)) {
      json pts = json::array();
      for (const auto& p : *footprint) pts.push_back({r6(p.x), r6(p.y)});
      camera["footprint_in"] = pts;
    }
    cameras.push_back(camera);
  }
  header["cameras"] = cameras;
  log_line(header.dump());
}

void Session::log_line(const std::string& line) {
  if (!log_) return;
  errno = 0;
  *log_ << line << '\n';
  log_->flush();  // a script may end with exit at any time
  // A record lost (disk full) ends the run: its log would not be the run's.
  if (!*log_)
    throw std::runtime_error("cannot write " + log_name_ + ": " + (errno ? std::strerror(errno) : "write failed"));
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
    if (agent_->operator_stopped())
      refused_.push_back(refused_by_operator_stop(request, *agent_, *testbed_.find_robot(robot)));
    else
      agent_->submit(request);
  } catch (const std::invalid_argument& e) {
    throw ArgumentError(std::string("rejected by the testbed: ") + e.what());  // the Tcl layer names mint-move
  }
  ++next_request_;
  fidelity_.request(node, now_s);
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
  agent::StepReport report = agent_->advance_to(now_s);
  report.outcomes.insert(report.outcomes.begin(), refused_.begin(), refused_.end());
  refused_.clear();
  for (const auto& e : report.events) {
    log_line(
        json{{"t", r6(e.t_s)}, {"type", "event"}, {"robot", e.robot}, {"kind", e.kind}, {"detail", e.detail}}.dump());
    if (e.kind == "blocked") blocked_now_.insert(e.robot);
    if (e.kind == "resume") blocked_now_.erase(e.robot);
  }
  for (const auto& plan : report.plans) log_plan(plan);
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
    if (node >= 0) {
      result.updates.push_back(update);
      fidelity_.observe(node, pose.t_s, sim);
    }
  }
  for (const auto& outcome : report.outcomes) {
    // A replayed leg the experiment's end already ended (end_replay_moves):
    // the stop that follows ends it again in the agent; one outcome is enough.
    if (ended_.count(outcome.id)) continue;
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
    ended_[outcome.id] = outcome.reason;
    blocked_now_.erase(outcome.robot);
    if (const auto due = fidelity_.outcome(outcome.id, outcome.t_s, outcome.reason)) {
      line["due_s"] = r6(*due);
      line["late_s"] = r6(std::max(0.0, outcome.t_s - *due));
    }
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

// A planned path, in simulation metres to the millimetre: the view draws it;
// written only when the controller makes or changes a plan.
void Session::log_plan(const agent::PlannedPath& plan) {
  json waypoints = json::array();
  for (const auto& w : plan.waypoints) {
    const Point2 sim = map_.to_sim(w);
    waypoints.push_back({std::round(sim.x * 1e3) / 1e3, std::round(sim.y * 1e3) / 1e3});
  }
  json line = {{"t", r6(plan.t_s)}, {"type", "plan"}, {"robot", plan.robot}, {"waypoints_m", waypoints}};
  if (plan.id > 0) line["id"] = plan.id;
  if (const int node = node_of(plan.robot); node >= 0) line["node"] = node;
  log_line(line.dump());
}

void Session::log_lag_summary(double now_s) {
  last_lag_summary_s_ = now_s;
  json line = lag_.summary();
  line["t"] = r6(now_s);
  line["type"] = "lag";
  log_line(line.dump());
}

std::pair<double, double> Session::speed_limits_m_s(int node) const {
  const agent::RobotConfig& robot = *testbed_.find_robot(robot_of(node));
  return {map_.speed_to_sim_m_s(min_drive_speed_mm_s(robot)), map_.speed_to_sim_m_s(robot.max_speed_mm_s)};
}

void Session::replay_refused(int node, double t_s, const std::string& why) {
  fidelity_.refused(node, t_s);
  log_line(json{{"t", r6(t_s)}, {"type", "replay"}, {"node", node}, {"kind", "refused"}, {"detail", why}}.dump());
}

void Session::note(const std::string& type, const json& fields, double t_s) {
  json line = {{"t", r6(t_s)}, {"type", type}};
  for (const auto& [key, value] : fields.items()) line[key] = value;
  log_line(line.dump());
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
      json line = {{"t", r6(now_s)},
                   {"type", "fidelity"},
                   {"node", f.node},
                   {"robot", robot_id},
                   {"mean_m", r6(f.mean_m)},
                   {"max_m", r6(f.max_m)},
                   {"observed_s", r6(f.observed_s)},
                   {"waypoints", f.waypoints},
                   {"mean_late_s", r6(f.mean_late_s)},
                   {"max_late_s", r6(f.max_late_s)},
                   {"late_share", r6(f.late_share)},
                   {"blocked_share", r6(f.blocked_share)},
                   {"blocked_legs", f.blocked_legs},
                   {"slow_legs", f.slow_legs}};
      line["intended_m"] = intended;  // {t, x, y} corners of the scenario's trajectory
      log_line(line.dump());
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
    const std::string reason = blocked_now_.count(robot) ? "blocked" : "superseded";
    const auto pose = agent_->last_pose(robot);
    const Pose2 p = pose ? pose->pose : testbed_.find_robot(robot)->start;
    const Point2 sim = map_.to_sim({p.x, p.y});
    json line = {{"t", r6(end_s)},       {"type", "outcome"},   {"id", id},
                 {"robot", robot},       {"node", node},        {"arrived", false},
                 {"reason", reason},     {"ended_by", "end of the experiment"},
                 {"x_in", r6(p.x)},      {"y_in", r6(p.y)},     {"x_m", r6(sim.x)},
                 {"y_m", r6(sim.y)}};
    ended_[id] = reason;
    if (const auto due = fidelity_.outcome(id, end_s, reason)) {
      line["due_s"] = r6(*due);
      line["late_s"] = r6(std::max(0.0, end_s - *due));
    }
    log_line(line.dump());
  }
}

std::string Session::outcome_of(agent::RequestId id) const {
  auto it = ended_.find(id);
  return it == ended_.end() ? "" : it->second;
}

Session::~Session() {
  try {
    if (lag_.count() > 0) log_lag_summary(last_lag_summary_s_);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mint: %s\n", e.what());  // a destructor cannot throw; the failed write was said already
  }
}

}  // namespace mint::ns2
