#include "ns2-mint/mint_log.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace mint::ns2 {
namespace {

using nlohmann::json;

double deg(double rad) { return rad * 180.0 / kPi; }

// Rounded for the log: micro-inches and micro-seconds are plenty.
double r6(double v) { return std::round(v * 1e6) / 1e6; }

// The arena quadrilateral a camera's image covers, for the pictures: from an
// inline homography, or a virtual camera looking straight down; none for a
// calibration file's camera or a tilted one (the tracker's business).
std::optional<Polygon> camera_footprint(const testbed::CameraConfig& c) {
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

json cameras_record(const testbed::TestbedConfig& tb) {
  json cameras = json::array();
  for (const auto& c : tb.cameras) {
    json camera = {{"id", c.id}, {"source", c.source}};
    if (const auto footprint = camera_footprint(c)) {
      json pts = json::array();
      for (const auto& p : *footprint) pts.push_back({r6(p.x), r6(p.y)});
      camera["footprint_in"] = pts;
    }
    cameras.push_back(camera);
  }
  return cameras;
}

}  // namespace

MintLog::MintLog(std::unique_ptr<std::ostream> out, std::string name, const CoordinateMap& map)
    : out_(std::move(out)), name_(std::move(name)), map_(map) {}

void MintLog::write(const json& record) {
  if (!out_) return;
  errno = 0;
  *out_ << record.dump() << '\n';
  out_->flush();  // a script may end with exit at any time
  if (!*out_)
    throw std::runtime_error("cannot write " + name_ + ": " + (errno ? std::strerror(errno) : "write failed"));
}

void MintLog::testbed(const testbed::TestbedConfig& tb, agent::PoseOrigin pose_source) {
  json header = {{"t", 0.0},
                 {"type", "testbed"},
                 {"file", tb.file},
                 {"arena", {{"width_in", tb.width_in}, {"height_in", tb.height_in}}},
                 {"scale",
                  {{"sim_m_per_arena_in", tb.scale.sim_m_per_arena_in},
                   {"origin_sim_m", {tb.scale.origin_sim_m.x, tb.scale.origin_sim_m.y}}}},
                 {"cycle_ms", tb.cycle_s * 1000.0},
                 {"pose_source", agent::pose_origin_name(pose_source)},
                 {"seed", tb.seed}};
  json obstacles = json::array();
  for (const auto& poly : tb.obstacles) {
    json pts = json::array();
    for (const auto& p : poly) pts.push_back({p.x, p.y});
    obstacles.push_back(pts);
  }
  header["obstacles"] = obstacles;
  json robots = json::array();
  for (const auto& r : tb.robots)
    robots.push_back({{"id", r.id}, {"radius_in", r.radius_in}, {"start", {r.start.x, r.start.y, deg(r.start.theta)}}});
  header["robots"] = robots;
  header["cameras"] = cameras_record(tb);
  write(header);
}

void MintLog::attach(double t_s, int node, const std::string& robot, const Pose2& pose) {
  const Point2 sim = map_.to_sim({pose.x, pose.y});
  write({{"t", r6(t_s)}, {"type", "attach"}, {"node", node}, {"robot", robot}, {"x_m", r6(sim.x)}, {"y_m", r6(sim.y)}});
}

void MintLog::request(const agent::MoveRequest& request, int node, const MoveTarget& target) {
  const Point2 sim = map_.to_sim(target.target_in);
  write({{"t", r6(request.issued_at_s)},
         {"type", "request"},
         {"id", request.id},
         {"node", node},
         {"robot", request.robot},
         {"target_in", {r6(target.target_in.x), r6(target.target_in.y)}},
         {"target_m", {r6(sim.x), r6(sim.y)}},
         {"speed_mm_s", r6(target.speed_mm_s)},
         {"speed_m_s", r6(map_.speed_to_sim_m_s(target.speed_mm_s))},
         {"strict", target.strict}});
}

void MintLog::report(double t_s, const std::string& name, const std::string& value) {
  json line = {{"t", r6(t_s)}, {"type", "report"}, {"name", name}};
  char* end = nullptr;
  const double number = std::strtod(value.c_str(), &end);
  if (!value.empty() && end == value.c_str() + value.size() && std::isfinite(number))
    line["value"] = number;
  else
    line["value"] = value;
  write(line);
}

void MintLog::event(const agent::AgentEvent& e) {
  write({{"t", r6(e.t_s)},
         {"type", "event"},
         {"robot", e.robot},
         {"kind", agent::event_kind_name(e.kind)},
         {"detail", e.detail}});
}

// In simulation metres to the millimetre: the view draws it.
void MintLog::plan(const agent::PlannedPath& plan, int node) {
  json waypoints = json::array();
  for (const auto& w : plan.waypoints) {
    const Point2 sim = map_.to_sim(w);
    waypoints.push_back({std::round(sim.x * 1e3) / 1e3, std::round(sim.y * 1e3) / 1e3});
  }
  json line = {{"t", r6(plan.t_s)}, {"type", "plan"}, {"robot", plan.robot}, {"waypoints_m", waypoints}};
  if (plan.id > 0) line["id"] = plan.id;
  if (node >= 0) line["node"] = node;
  write(line);
}

void MintLog::pose(const agent::PoseReport& pose, int node, std::optional<double> lag_ms) {
  const Point2 sim = map_.to_sim({pose.pose.x, pose.pose.y});
  json line = {{"t", r6(pose.t_s)},       {"type", "pose"},          {"robot", pose.robot},
               {"x_in", r6(pose.pose.x)}, {"y_in", r6(pose.pose.y)}, {"theta_deg", r6(deg(pose.pose.theta))},
               {"x_m", r6(sim.x)},        {"y_m", r6(sim.y)},        {"source", agent::pose_origin_name(pose.source)}};
  if (node >= 0) line["node"] = node;
  if (lag_ms) line["lag_ms"] = std::round(*lag_ms * 1000.0) / 1000.0;
  if (pose.source != agent::PoseOrigin::GroundTruth) {
    line["err_in"] = r6(pose.error_in);
    line["inliers"] = pose.inliers;
    line["cameras"] = pose.cameras;
  }
  write(line);
}

void MintLog::outcome(const agent::MoveOutcome& outcome, int node, std::optional<double> due_s) {
  const Point2 sim = map_.to_sim({outcome.final_pose.x, outcome.final_pose.y});
  json line = {{"t", r6(outcome.t_s)},
               {"type", "outcome"},
               {"id", outcome.id},
               {"robot", outcome.robot},
               {"arrived", outcome.arrived},
               {"reason", agent::reason_text(outcome.reason)},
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
  if (due_s) {
    line["due_s"] = r6(*due_s);
    line["late_s"] = r6(std::max(0.0, outcome.t_s - *due_s));
  }
  write(line);
}

void MintLog::ended_by_experiment(double t_s, agent::RequestId id, const std::string& robot, int node,
                                  const agent::MoveReason& reason, const Pose2& pose, std::optional<double> due_s) {
  const Point2 sim = map_.to_sim({pose.x, pose.y});
  json line = {{"t", r6(t_s)},
               {"type", "outcome"},
               {"id", id},
               {"robot", robot},
               {"node", node},
               {"arrived", false},
               {"reason", agent::reason_text(reason)},
               {"ended_by", "end of the experiment"},
               {"x_in", r6(pose.x)},
               {"y_in", r6(pose.y)},
               {"x_m", r6(sim.x)},
               {"y_m", r6(sim.y)}};
  if (due_s) {
    line["due_s"] = r6(*due_s);
    line["late_s"] = r6(std::max(0.0, t_s - *due_s));
  }
  write(line);
}

void MintLog::lag(double t_s, json summary) {
  summary["t"] = r6(t_s);
  summary["type"] = "lag";
  write(summary);
}

void MintLog::replay_refused(double t_s, int node, const std::string& why) {
  write({{"t", r6(t_s)}, {"type", "replay"}, {"node", node}, {"kind", "refused"}, {"detail", why}});
}

void MintLog::fidelity(double t_s, const NodeFidelity& f, const std::string& robot, json intended_m) {
  json line = {{"t", r6(t_s)},
               {"type", "fidelity"},
               {"node", f.node},
               {"robot", robot},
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
  line["intended_m"] = std::move(intended_m);  // {t, x, y} corners of the scenario's trajectory
  write(line);
}

void MintLog::note(double t_s, const std::string& type, const json& fields) {
  json line = {{"t", r6(t_s)}, {"type", type}};
  for (const auto& [key, value] : fields.items()) line[key] = value;
  write(line);
}

}  // namespace mint::ns2
