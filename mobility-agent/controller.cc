#include "mobility-agent/controller.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "mobility-agent/controller_detail.hpp"

// The controller's state and its outcomes; accepting a move is in
// controller_submit.cc, the per-cycle control in controller_cycle.cc.
namespace mint::agent {
namespace detail {

std::string fmt(double v, int precision) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(precision);
  s << v;
  return s.str();
}

std::string at(const Point2& p) { return "(" + fmt(p.x) + ", " + fmt(p.y) + ") in"; }

std::string battery_text(const roomba::BatteryLevel& b) {
  return fmt(b.charge_mah, 0) + " of " + fmt(b.capacity_mah, 0) + " mAh, " +
         fmt(100.0 * b.charge_mah / b.capacity_mah, 1) + " %";
}

}  // namespace detail

using detail::fmt;

namespace {

double max_radius(const std::vector<ControlledRobot>& robots) {
  double r = 0.0;
  for (const auto& c : robots) r = std::max(r, c.config.radius_in);
  return r;
}

planning::SafetyFilterConfig safety_config(const TestbedConfig& tb, const std::vector<ControlledRobot>& robots,
                                           const ControllerConfig& c) {
  planning::SafetyFilterConfig s;
  // Just above touching: the planner keeps the wider collision threshold;
  // this filter only has to prevent contact when plans and reality disagree.
  s.min_separation_in = 2.0 * max_radius(robots) + 0.3;
  // The filter keeps its control points (lookahead_in ahead of the centres)
  // min_separation + 2 lookahead apart; that must stay below the planner's
  // collision threshold, or robots passing each other as planned make the
  // filter infeasible and it caps everyone at 0 for good (a deadlock).
  s.lookahead_in =
      std::max(0.05, std::min(s.lookahead_in, (c.collision_threshold_in - s.min_separation_in) / 2.0 - 0.05));
  s.arena = {tb.width_in, tb.height_in};
  s.wall_clearance_in = max_radius(robots) + 0.2;
  s.dt_s = tb.cycle_s;
  return s;
}

}  // namespace

planning::PlannerConfig path_planner_config(double robot_radius_in, const ControllerConfig& c) {
  planning::PlannerConfig p;
  p.robot_radius_in = robot_radius_in;
  p.margin_in = c.margin_in;
  return p;
}

planning::MultiRobotConfig multi_robot_config(const ControllerConfig& c) {
  planning::MultiRobotConfig m;
  // Plans keep the margin beyond the halt threshold: a detour that grazes
  // exactly the threshold (around a robot it was halted next to) would trip
  // the halt again at once, replan the same way, and never get past.
  m.collision_threshold_in = c.collision_threshold_in + c.margin_in;
  return m;
}

Controller::Controller(const TestbedConfig& testbed, std::vector<ControlledRobot> robots, ControllerConfig config)
    : testbed_(testbed),
      config_(config),
      planner_({testbed.width_in, testbed.height_in}, testbed.obstacles,
               path_planner_config(max_radius(robots), config)),
      multi_planner_(planner_, multi_robot_config(config)),
      safety_(safety_config(testbed, robots, config)) {
  for (auto& c : robots) {
    Robot r;
    r.controlled = c;
    r.progress_pose = c.config.start;
    robots_.push_back(r);
  }
}

Controller::Robot& Controller::robot(const std::string& id) {
  for (auto& r : robots_)
    if (r.controlled.config.id == id) return r;
  throw std::invalid_argument("unknown robot '" + id + "'");
}

Pose2 Controller::current_pose(const Robot& r) const { return r.pose ? r.pose->pose : r.controlled.driver->pose(); }

bool Controller::unstarted_aside(const Robot& r) const {
  return r.move && r.move->request.id == 0 && !r.move->evading && r.move->next_step == 0;
}

bool Controller::planned_moving(const Robot& r, const Robot& requester) const {
  return &r != &requester && r.move && r.move->goal && !unstarted_aside(r);
}

std::vector<tracker::Prediction> Controller::predictions(double t_s) const {
  std::vector<tracker::Prediction> out;
  for (const auto& r : robots_) {
    tracker::Prediction p;
    p.robot_id = r.controlled.config.id;
    // The driver's odometry, re-anchored to the camera every cycle and
    // integrated up to t_s, is the best guess of where the robot is now.
    p.pose = r.controlled.driver->pose();
    p.velocity_in_s = r.velocity_in_s;
    // A robot out of control is tracked every cycle: where it is updates the zone the others avoid.
    p.moving = r.move.has_value() || r.out_of_control() || std::hypot(r.velocity_in_s.x, r.velocity_in_s.y) > 0.05;
    // Its link is back: where it stands is found afresh by a full scan (it
    // may have been carried while unplugged; its driver's odometry restarted).
    p.rescan = r.control == Robot::Control::Rejoining;
    out.push_back(p);
  }
  (void)t_s;
  return out;
}

void Controller::finish(Robot& r, double now_s, const MoveReason& reason, StepReport& report) {
  Move& m = *r.move;
  const bool arrived = reason.kind == MoveEnd::Arrived;
  if (m.request.id > 0) {
    MoveOutcome o;
    o.id = m.request.id;
    o.robot = r.controlled.config.id;
    o.t_s = now_s;
    o.arrived = arrived;
    o.reason = reason;
    o.final_pose = current_pose(r);
    o.path_in = m.path_in;
    o.closest_in =
        std::min(m.closest_in, std::hypot(o.final_pose.x - m.request.target.x, o.final_pose.y - m.request.target.y));
    o.blocked_by = m.blocked_by;
    o.blocked_since_s = m.blocked_since_s;
    report.outcomes.push_back(o);
  } else {
    // A move aside replaced by another is routine, not a fault.
    const bool routine = arrived || reason.kind == MoveEnd::Superseded || reason.kind == MoveEnd::Blocked;
    report.events.push_back({now_s, r.controlled.config.id, routine ? EventKind::Step : EventKind::Fault,
                             "moved aside: " + reason_text(reason)});
  }
  if (!arrived && r.controlled.driver->state() != roomba::DriverState::Failed) r.controlled.driver->cancel_all();
  r.move.reset();
}

std::optional<PoseReport> Controller::last_pose(const std::string& id) const {
  for (const auto& r : robots_)
    if (r.controlled.config.id == id) {
      if (r.pose) return r.pose;
      return PoseReport{id, 0.0, r.controlled.config.start, PoseOrigin::Start, 0.0, 0, 0};
    }
  return std::nullopt;
}

void Controller::operator_stop(double now_s, const std::string& source, StepReport& report) {
  int ended = 0;
  for (auto& r : robots_) {
    if (r.move) {
      ended += r.move->request.id > 0;
      finish(r, now_s, {MoveEnd::OperatorStop, ""}, report);
    }
    // Not the ramped stop of finish(): an operator stop is an emergency.
    if (r.controlled.driver->state() != roomba::DriverState::Failed) r.controlled.driver->stop_now();
  }
  if (!operator_stopped_)
    report.events.push_back({now_s, "", EventKind::Operator,
                             kOperatorStopReason + " by " + source + ": " + std::to_string(ended) +
                                 " moves ended, every robot stopped; new moves are refused until resumed"});
  operator_stopped_ = true;
}

void Controller::operator_resume(double now_s, const std::string& source, StepReport& report) {
  if (!operator_stopped_) return;
  operator_stopped_ = false;
  report.events.push_back({now_s, "", EventKind::Operator, "resumed by " + source + ": new moves are accepted again"});
}

bool Controller::busy() const {
  return std::any_of(robots_.begin(), robots_.end(), [](const Robot& r) { return r.move.has_value(); });
}

}  // namespace mint::agent
