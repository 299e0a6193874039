#include "mobility-agent/daemon/agent_protocol.hpp"

#include <stdexcept>
#include <string>

namespace mint::agent::wire {
namespace {

void to_proto(const Pose2& in, mint::v1::AgentPose& out) {
  out.set_x_in(in.x);
  out.set_y_in(in.y);
  out.set_theta_rad(in.theta);
}

Pose2 from_proto(const mint::v1::AgentPose& in) { return {in.x_in(), in.y_in(), in.theta_rad()}; }

// The wire spells kinds, pose sources and reasons as mint.jsonl does; one it
// does not know (another version's agent) is an error naming what it was.
template <class Parse>
auto parsed(Parse parse, const std::string& text, const std::string& what) {
  try {
    return parse(text);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error("agent protocol: " + what + ": " + e.what());
  }
}

}  // namespace

void to_proto(const PoseReport& in, mint::v1::AgentPoseReport& out) {
  out.set_robot(in.robot);
  out.set_t_s(in.t_s);
  to_proto(in.pose, *out.mutable_pose());
  out.set_source(pose_origin_name(in.source));
  out.set_error_in(in.error_in);
  out.set_inliers(in.inliers);
  out.set_cameras(in.cameras);
}

PoseReport from_proto(const mint::v1::AgentPoseReport& in) {
  PoseReport out;
  out.robot = in.robot();
  out.t_s = in.t_s();
  out.pose = from_proto(in.pose());
  out.source = parsed(parse_pose_origin, in.source(), "the pose of robot " + in.robot());
  out.error_in = in.error_in();
  out.inliers = in.inliers();
  out.cameras = in.cameras();
  return out;
}

void to_proto(const StepReport& in, mint::v1::AgentStepReport& out) {
  for (const auto& p : in.poses) to_proto(p, *out.add_poses());
  for (const auto& o : in.outcomes) {
    auto& m = *out.add_outcomes();
    m.set_id(o.id);
    m.set_robot(o.robot);
    m.set_t_s(o.t_s);
    m.set_arrived(o.arrived);
    m.set_reason(reason_text(o.reason));
    to_proto(o.final_pose, *m.mutable_final_pose());
    m.set_path_in(o.path_in);
    m.set_closest_in(o.closest_in);
    m.set_blocked_by(o.blocked_by);
    m.set_blocked_since_s(o.blocked_since_s);
  }
  for (const auto& e : in.events) {
    auto& m = *out.add_events();
    m.set_t_s(e.t_s);
    m.set_robot(e.robot);
    m.set_kind(event_kind_name(e.kind));
    m.set_detail(e.detail);
  }
  for (const auto& p : in.plans) {
    auto& m = *out.add_plans();
    m.set_t_s(p.t_s);
    m.set_robot(p.robot);
    m.set_id(p.id);
    for (const auto& w : p.waypoints) {
      m.add_x_in(w.x);
      m.add_y_in(w.y);
    }
  }
}

StepReport from_proto(const mint::v1::AgentStepReport& in) {
  StepReport out;
  for (const auto& p : in.poses()) out.poses.push_back(from_proto(p));
  for (const auto& m : in.outcomes()) {
    MoveOutcome o;
    o.id = m.id();
    o.robot = m.robot();
    o.t_s = m.t_s();
    o.arrived = m.arrived();
    o.reason = parsed(parse_reason, m.reason(), "the outcome of move " + std::to_string(m.id()));
    o.final_pose = from_proto(m.final_pose());
    o.path_in = m.path_in();
    o.closest_in = m.closest_in();
    o.blocked_by = m.blocked_by();
    o.blocked_since_s = m.blocked_since_s();
    out.outcomes.push_back(std::move(o));
  }
  for (const auto& m : in.events())
    out.events.push_back(
        {m.t_s(), m.robot(), parsed(parse_event_kind, m.kind(), "an event of robot '" + m.robot() + "'"), m.detail()});
  for (const auto& m : in.plans()) {
    if (m.x_in_size() != m.y_in_size())
      throw std::runtime_error("agent protocol: a plan for robot " + m.robot() + " has " +
                               std::to_string(m.x_in_size()) + " x but " + std::to_string(m.y_in_size()) + " y");
    PlannedPath p{m.t_s(), m.robot(), m.id(), {}};
    for (int i = 0; i < m.x_in_size(); ++i) p.waypoints.push_back({m.x_in(i), m.y_in(i)});
    out.plans.push_back(std::move(p));
  }
  return out;
}

void to_proto(const MoveRequest& in, mint::v1::AgentSubmitRequest& out) {
  out.set_id(in.id);
  out.set_robot(in.robot);
  out.set_target_x_in(in.target.x);
  out.set_target_y_in(in.target.y);
  out.set_speed_mm_s(in.speed_mm_s);
  out.set_issued_at_s(in.issued_at_s);
  out.set_strict(in.strict);
}

MoveRequest from_proto(const mint::v1::AgentSubmitRequest& in) {
  MoveRequest out;
  out.id = in.id();
  out.robot = in.robot();
  out.target = {in.target_x_in(), in.target_y_in()};
  out.speed_mm_s = in.speed_mm_s();
  out.issued_at_s = in.issued_at_s();
  out.strict = in.strict();
  return out;
}

}  // namespace mint::agent::wire
