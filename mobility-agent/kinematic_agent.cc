#include "mobility-agent/kinematic_agent.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace mint::agent {

KinematicAgent::KinematicAgent(const TestbedConfig& config) {
  for (const auto& rc : config.robots) robots_[rc.id] = Robot{rc, rc.start, std::nullopt, true};
}

void KinematicAgent::submit(const MoveRequest& request) {
  auto it = robots_.find(request.robot);
  if (it == robots_.end()) throw std::invalid_argument("unknown robot '" + request.robot + "'");
  if (!(request.speed_mm_s > 0.0) || request.speed_mm_s > it->second.config.max_speed_mm_s)
    throw std::invalid_argument("speed must be in (0, " + std::to_string(it->second.config.max_speed_mm_s) + "] mm/s");
  if (operator_stopped_)
    throw std::invalid_argument(kOperatorStopReason + ": robot " + request.robot +
                                " takes no move until the operator resumes");
  Robot& robot = it->second;
  if (robot.move) {
    pending_.outcomes.push_back(ended(robot, MoveEnd::Superseded));
  }
  robot.move = Move{request, true, 0.0};
  std::ostringstream detail;
  detail << "turn then drive straight to (" << request.target.x << ", " << request.target.y << ") in at "
         << request.speed_mm_s << " mm/s";
  pending_.events.push_back({now_s_, robot.config.id, EventKind::Plan, detail.str()});
  pending_.plans.push_back({now_s_, robot.config.id, request.id, {{robot.pose.x, robot.pose.y}, request.target}});
}

MoveOutcome KinematicAgent::ended(const Robot& robot, MoveEnd how) const {
  MoveOutcome o;
  o.id = robot.move->request.id;
  o.robot = robot.config.id;
  o.t_s = now_s_;
  o.reason = {how, ""};
  o.final_pose = robot.pose;
  o.path_in = robot.move->path_in;
  o.closest_in = std::hypot(robot.pose.x - robot.move->request.target.x, robot.pose.y - robot.move->request.target.y);
  return o;
}

void KinematicAgent::operator_stop(const std::string& source) {
  for (auto& [id, robot] : robots_) {
    if (!robot.move) continue;
    pending_.outcomes.push_back(ended(robot, MoveEnd::OperatorStop));
    robot.move.reset();
    robot.report_pending = true;
  }
  if (!operator_stopped_)
    pending_.events.push_back({now_s_, "", EventKind::Operator, kOperatorStopReason + " by " + source});
  operator_stopped_ = true;
}

void KinematicAgent::operator_resume(const std::string& source) {
  if (operator_stopped_) pending_.events.push_back({now_s_, "", EventKind::Operator, "resumed by " + source});
  operator_stopped_ = false;
}

std::optional<MoveOutcome> KinematicAgent::integrate(Robot& robot, double dt, double t_end) {
  Move& move = *robot.move;
  const double v_in_s = move.request.speed_mm_s / kMmPerInch;
  const double dx = move.request.target.x - robot.pose.x;
  const double dy = move.request.target.y - robot.pose.y;
  const double remaining = std::hypot(dx, dy);
  if (move.turning) {
    if (remaining < 1e-9) {
      move.turning = false;
      return integrate(robot, dt, t_end);
    }
    const double heading_error = wrap_angle(std::atan2(dy, dx) - robot.pose.theta);
    if (std::fabs(heading_error) < 1e-12) {
      move.turning = false;
      return integrate(robot, dt, t_end);
    }
    const double max_turn = move.request.speed_mm_s / kHalfWheelBaseMm * dt;
    if (std::fabs(heading_error) <= max_turn) {
      robot.pose.theta = wrap_angle(robot.pose.theta + heading_error);
      move.turning = false;
    } else {
      robot.pose.theta = wrap_angle(robot.pose.theta + std::copysign(max_turn, heading_error));
    }
    return std::nullopt;
  }
  const double step = v_in_s * dt;
  if (step >= remaining) {
    robot.pose.x = move.request.target.x;
    robot.pose.y = move.request.target.y;
    move.path_in += remaining;
    MoveOutcome done = ended(robot, MoveEnd::Arrived);
    done.t_s = t_end;
    done.arrived = true;
    robot.move.reset();
    robot.report_pending = true;
    return done;
  }
  robot.pose.x += dx / remaining * step;
  robot.pose.y += dy / remaining * step;
  move.path_in += step;
  return std::nullopt;
}

StepReport KinematicAgent::advance_to(double t_s) {
  StepReport report = std::move(pending_);
  pending_ = StepReport{};
  if (t_s < now_s_) t_s = now_s_;
  for (auto& [id, robot] : robots_) {
    double t = now_s_;
    while (robot.move && t < t_s - 1e-12) {
      const double dt = std::min(kIntegrationStepS, t_s - t);
      t += dt;
      if (auto outcome = integrate(robot, dt, t)) report.outcomes.push_back(*outcome);
    }
    if (robot.move || robot.report_pending) {
      report.poses.push_back({id, t_s, robot.pose, PoseOrigin::GroundTruth, 0.0, 0, 0});
      robot.report_pending = false;
    }
  }
  now_s_ = t_s;
  return report;
}

std::optional<PoseReport> KinematicAgent::last_pose(const std::string& robot) const {
  auto it = robots_.find(robot);
  if (it == robots_.end()) return std::nullopt;
  return PoseReport{robot, now_s_, it->second.pose, PoseOrigin::GroundTruth, 0.0, 0, 0};
}

bool KinematicAgent::busy() const {
  return std::any_of(robots_.begin(), robots_.end(), [](const auto& kv) { return kv.second.move.has_value(); });
}

}  // namespace mint::agent
