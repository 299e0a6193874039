#include "mobility-agent/controller.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "testbed/robot_model.hpp"

namespace mint::agent {
namespace {

constexpr double kHalfWheelBaseMm = testbed::nominal_wheelbase_mm(testbed::Protocol::Sci) / 2.0;
constexpr double kMinRotateRad = 0.005;  // smaller heading changes are left to the translation's steering
// Closing speed that counts as driving at another robot: above the jitter of
// velocities differenced from tracked poses (a robot turning in place next
// to another must not halt itself), below any cruise speed (>= 10 mm/s).
constexpr double kClosingSpeedInS = 0.4;
// Points tried on the way to a target other robots block, half a collision
// threshold apart back from it.
constexpr int kApproachCandidates = 8;

std::string fmt(double v, int precision = 2) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(precision);
  s << v;
  return s.str();
}

std::string at(const Point2& p) { return "(" + fmt(p.x) + ", " + fmt(p.y) + ") in"; }

// The point `back_in` before the end of a polyline, or nullopt when it is shorter.
std::optional<Point2> point_back_along(const std::vector<Point2>& path, double back_in) {
  for (size_t i = path.size(); i-- > 1;) {
    const Point2 a = path[i - 1], b = path[i];
    const double len = std::hypot(b.x - a.x, b.y - a.y);
    if (back_in <= len && len > 0) {
      const double u = 1.0 - back_in / len;
      return Point2{a.x + u * (b.x - a.x), a.y + u * (b.y - a.y)};
    }
    back_in -= len;
  }
  return std::nullopt;
}

std::string battery_text(const roomba::BatteryLevel& b) {
  return fmt(b.charge_mah, 0) + " of " + fmt(b.capacity_mah, 0) + " mAh, " +
         fmt(100.0 * b.charge_mah / b.capacity_mah, 1) + " %";
}

// The outcome of a move whose driver failed: its hazard first, when it names one.
std::string driver_failure_reason(const std::string& why) {
  for (const char* hazard : {"cliff", "wheel drop"})
    if (why.find(hazard) != std::string::npos) return std::string(hazard) + ": " + why;
  return "robot failed: " + why;
}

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

// The translate targets a schedule still has to drive from step `from` on,
// or nullopt if a wait lies ahead (its timing is the plan's, not ours).
std::optional<std::vector<Point2>> targets_ahead(const planning::Trajectory& t, size_t from) {
  std::vector<Point2> out;
  const auto& steps = t.steps();
  for (size_t i = from; i < steps.size(); ++i) {
    if (steps[i].kind == planning::StepKind::wait) return std::nullopt;
    if (steps[i].kind == planning::StepKind::translate) out.push_back({steps[i].to.x, steps[i].to.y});
  }
  return out;
}

// Whether a robot executing `old_schedule` (last fed step next_step - 1)
// already drives what the new joint plan asks of it.
bool same_plan_ahead(const planning::Trajectory& old_schedule, size_t next_step, const planning::Trajectory& fresh) {
  const auto a = targets_ahead(old_schedule, next_step > 0 ? next_step - 1 : 0);
  const auto b = targets_ahead(fresh, 0);
  if (!a || !b || a->size() != b->size()) return false;
  for (size_t i = 0; i < a->size(); ++i)
    if (std::hypot((*a)[i].x - (*b)[i].x, (*a)[i].y - (*b)[i].y) > 0.5) return false;
  return true;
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
  return r.move && r.move->request.id == 0 && r.move->next_step == 0;
}

bool Controller::planned_moving(const Robot& r, const Robot& requester) const {
  return &r != &requester && r.move && r.move->goal && !unstarted_aside(r);
}

void Controller::submit(const MoveRequest& request, double now_s, StepReport& report) {
  Robot& requester = robot(request.robot);
  check_request(requester, request);
  const planning::MultiRobotPlan plan = plan_jointly(requester, request, request.target, now_s);
  const std::string problem = plan_problem(requester, request, plan);
  if (problem.empty()) return commit(requester, request, plan, request.target, now_s, report);
  if (request.strict || !reachable_alone(requester, request.target)) throw std::invalid_argument(problem);
  approach(requester, request, problem, now_s, report);
}

bool Controller::reachable_alone(const Robot& r, const Point2& target) const {
  const Pose2 here = current_pose(r);
  return planner_.plan({here.x, here.y}, target).ok();
}

std::string Controller::nearest_other(const Robot& r, const Point2& target) const {
  std::string id;
  double best = HUGE_VAL;
  for (const auto& o : robots_) {
    if (&o == &r) continue;
    double d = distance(current_pose(o), Pose2{target.x, target.y, 0.0});
    if (o.move && o.move->goal) d = std::min(d, std::hypot(o.move->goal->x - target.x, o.move->goal->y - target.y));
    if (d < best) best = d, id = o.controlled.config.id;
  }
  return id;
}

// Only other robots stand in the way (the target is free and reachable on
// its own): the move is accepted, the robot drives as near as a joint plan
// allows (points back along its static path, nearest the target first) or
// stands, and retry_blocked() tries the target again while the move lasts.
void Controller::approach(Robot& requester, const MoveRequest& request, const std::string& problem, double now_s,
                          StepReport& report) {
  const Pose2 here = current_pose(requester);
  const planning::PathResult path = planner_.plan({here.x, here.y}, request.target);
  std::optional<Point2> chosen;
  std::optional<planning::MultiRobotPlan> plan;
  for (int k = 1; k <= kApproachCandidates && !plan; ++k) {
    const auto c = point_back_along(path.waypoints, 0.5 * k * config_.collision_threshold_in);
    if (!c) break;
    planning::MultiRobotPlan p = plan_jointly(requester, request, *c, now_s);
    if (plan_problem(requester, request, p).empty()) plan = std::move(p), chosen = c;
  }
  if (!plan) {  // nowhere nearer: it stands, planned as parked
    planning::MultiRobotPlan p = plan_jointly(requester, request, std::nullopt, now_s);
    if (plan_problem(requester, request, p).empty()) plan = std::move(p);
  }
  const std::string blocker = nearest_other(requester, request.target);
  if (plan) {
    commit(requester, request, *plan, chosen, now_s, report);
  } else {  // not even standing fits a joint plan: stand, and let the halts keep everyone apart
    if (requester.move) finish(requester, now_s, false, requester.move->blocked ? "blocked" : "superseded", report);
    Move move;
    move.request = request;
    requester.controlled.driver->cancel_all();
    requester.move = move;
  }
  Move& m = *requester.move;
  m.blocked = true;
  m.blocked_by = blocker;
  m.blocked_since_s = now_s;
  m.retry_at_s = now_s + config_.replan_after_halt_s;
  report.events.push_back({now_s, request.robot, "blocked",
                           "target " + at(request.target) + " blocked by robot " + blocker + " for now (" + problem +
                               "); " + (chosen ? "waits at " + at(*chosen) : std::string("waits where it is")) +
                               " and tries again"});
}

void Controller::retry_blocked(Robot& r, double t_s, StepReport& report) {
  if (!r.move || !r.move->blocked || r.lost || r.halted || t_s < r.move->retry_at_s) return;
  const Move& m = *r.move;
  if (r.controlled.driver->pending_steps() > 0 || m.next_step < m.schedule.trajectory.steps().size()) return;
  const Move old = *r.move;
  r.move.reset();
  StepReport attempt;
  try {
    submit(old.request, t_s, attempt);
  } catch (const std::invalid_argument& e) {  // e.g. the battery ran low meanwhile
    r.move = old;
    r.move->retry_at_s = t_s + config_.replan_after_halt_s;
    return;
  }
  Move& fresh = *r.move;
  fresh.path_in = old.path_in;
  fresh.closest_in = old.closest_in;
  if (fresh.blocked) {
    fresh.blocked_since_s = old.blocked_since_s;
    const bool same_spot = fresh.goal.has_value() == old.goal.has_value() &&
                           (!fresh.goal || std::hypot(fresh.goal->x - old.goal->x, fresh.goal->y - old.goal->y) < 0.5);
    if (same_spot) return;  // nothing changed: not news
  } else {
    fresh.blocked_by = old.blocked_by;
    fresh.blocked_since_s = old.blocked_since_s;
    report.events.push_back({t_s, r.controlled.config.id, "resume",
                             "target " + at(old.request.target) + " free again after " +
                                 fmt(t_s - old.blocked_since_s) + " s blocked by robot " + old.blocked_by});
  }
  for (auto& e : attempt.events)
    if (e.kind != "blocked" || !fresh.blocked) report.events.push_back(e);
  for (auto& o : attempt.outcomes) report.outcomes.push_back(o);
  for (auto& p : attempt.plans) report.plans.push_back(p);
}

void Controller::check_request(const Robot& requester, const MoveRequest& request) const {
  if (!(request.speed_mm_s > 0.0) || request.speed_mm_s > requester.controlled.config.max_speed_mm_s)
    throw std::invalid_argument("speed " + fmt(request.speed_mm_s) + " mm/s is outside (0, " +
                                fmt(requester.controlled.config.max_speed_mm_s) + "]");
  if (request.speed_mm_s < roomba::kMinDriveSpeedMmS)
    throw std::invalid_argument("speed " + fmt(request.speed_mm_s) + " mm/s is below the slowest a Roomba drives, " +
                                fmt(roomba::kMinDriveSpeedMmS, 0) + " mm/s: the move would never end");
  if (operator_stopped_)
    throw std::invalid_argument(kOperatorStopReason + ": robot " + request.robot +
                                " takes no move until the operator resumes");
  if (requester.out_of_control)
    throw std::invalid_argument("robot " + request.robot + " is out of control since t=" +
                                fmt(requester.lost_control_s) +
                                " s (its driver lost the link): it may still be moving; it takes moves again once "
                                "its link is back and a camera has seen it");
  if (requester.controlled.driver->state() == roomba::DriverState::Failed)
    throw std::invalid_argument("robot " + request.robot +
                                " has failed: " + requester.controlled.driver->failure_reason());
  if (requester.low_battery)
    throw std::invalid_argument("robot " + request.robot + "'s battery is low (" +
                                battery_text(*requester.controlled.driver->battery()) + ", below " +
                                fmt(100.0 * config_.low_battery_fraction, 0) + " %): it takes no new move");
}

// Plan everyone. Requests issued earlier plan first, so they keep their
// paths; requests issued at the same instant have equal standing (the
// planner chooses their order, to keep the paths short), which is what
// priority = rank of the issue time gives.
// A robot on a move aside (for an earlier request) that has no step in
// progress stands still: it plans as parked, so the planner picks its
// spot afresh, off every target it now knows of (the spot chosen before
// may be where this request goes).
planning::MultiRobotPlan Controller::plan_jointly(const Robot& requester, const MoveRequest& request,
                                                  const std::optional<Point2>& goal, double now_s) {
  std::vector<planning::RobotTask> tasks;
  std::vector<double> issued;  // distinct issue times of the moving robots
  auto issued_at = [&](const Robot& r) { return &r == &requester ? request.issued_at_s : r.move->request.issued_at_s; };
  for (const auto& r : robots_)
    if (&r == &requester || planned_moving(r, requester)) issued.push_back(issued_at(r));
  std::sort(issued.begin(), issued.end());
  issued.erase(std::unique(issued.begin(), issued.end()), issued.end());
  auto rank = [&](double t) {
    return static_cast<int>(std::lower_bound(issued.begin(), issued.end(), t) - issued.begin());
  };
  for (const auto& r : robots_) {
    planning::RobotTask task;
    task.id = r.controlled.config.id;
    task.pose = current_pose(r);
    task.limits.rotate_speed_mm_s = config_.rotate_speed_mm_s;
    if (&r == &requester) {
      task.goal = goal;
      task.limits.max_speed_mm_s = request.speed_mm_s;
      task.priority = rank(issued_at(r));
    } else if (planned_moving(r, requester)) {
      task.goal = r.move->goal;
      task.limits.max_speed_mm_s = r.move->request.speed_mm_s;
      task.priority = rank(issued_at(r));
    }
    tasks.push_back(task);
  }
  return multi_planner_.plan(tasks, now_s);
}

// Commit only if the requester's plan works and every robot already on
// its way still has one. A robot the new joint plan cannot fit in would
// otherwise drive on along its old schedule, which the new plan (the one
// everyone else follows) did not account for. Refusing the newcomer keeps
// every running plan valid and puts the failure where it arose; halting
// and failing the earlier request instead would let a later request
// cancel an accepted one.
std::string Controller::plan_problem(const Robot& requester, const MoveRequest& request,
                                     const planning::MultiRobotPlan& plan) const {
  const planning::RobotSchedule* mine = plan.find(request.robot);
  if (!mine || !mine->ok) return mine ? mine->failure : "no plan for robot " + request.robot;
  // A halted robot is exempt: it stands still and is marked to re-plan
  // before it goes on (two robots halted next to each other must be able to
  // re-plan one after the other).
  for (const auto& r : robots_) {
    if (!planned_moving(r, requester) || r.halted) continue;
    const planning::RobotSchedule* s = plan.find(r.controlled.config.id);
    if (!s || !s->ok)
      return "robot " + request.robot + "'s move would strand robot " + r.controlled.config.id + " on its way to " +
             at(r.move->request.target) + ": " + (s ? s->failure : "no plan for it");
  }
  return "";
}

void Controller::commit(Robot& requester, const MoveRequest& request, const planning::MultiRobotPlan& plan,
                        const std::optional<Point2>& goal, double now_s, StepReport& report) {
  // A move still blocked when its successor comes ends "blocked"; one that
  // was merely late, "superseded".
  if (requester.move) finish(requester, now_s, false, requester.move->blocked ? "blocked" : "superseded", report);
  for (const auto& e : plan.events) report.events.push_back(e);
  for (auto& r : robots_) {
    const planning::RobotSchedule* s = plan.find(r.controlled.config.id);
    const bool is_requester = &r == &requester;
    if (!is_requester && unstarted_aside(r) && (!s || !s->ok || s->moved_aside_for.empty())) {
      // Planned as parked and no longer in anyone's way: it stays.
      r.move.reset();
      r.controlled.driver->cancel_all();
      continue;
    }
    if (!s || !s->ok) {
      if (planned_moving(r, requester)) r.move->stale = true;  // halted (see plan_problem)
      continue;
    }
    const bool moved_aside = !s->moved_aside_for.empty() && (!r.move || unstarted_aside(r));
    if (!is_requester && !moved_aside) {
      if (r.move) follow_joint_plan(r, *s, request.robot, now_s, report);
      continue;
    }
    Move move;
    if (is_requester) {
      move.request = request;
      move.goal = goal;
      if (!goal && !s->moved_aside_for.empty())
        move.goal = Point2{s->trajectory.final_pose().x, s->trajectory.final_pose().y};
    } else {  // a parked robot moved off the requester's target: an internal move
      const Pose2 aside = s->trajectory.final_pose();
      move.request = MoveRequest{0, r.controlled.config.id, {aside.x, aside.y}, testbed_.default_speed_mm_s, now_s};
      move.goal = move.request.target;
      report.events.push_back({now_s, r.controlled.config.id, "plan",
                               "moved aside for robot " + s->moved_aside_for + " to " + at(move.request.target)});
    }
    move.schedule = *s;
    r.controlled.driver->cancel_all();
    r.move = move;
    report.plans.push_back({now_s, r.controlled.config.id, move.request.id, s->route.waypoints});
  }
}

// Another moving robot: the joint plan may have given it a pause or a
// detour for the requester; it must follow it for the plan to hold.
void Controller::follow_joint_plan(Robot& r, const planning::RobotSchedule& s, const std::string& requester,
                                   double now_s, StepReport& report) {
  Move& m = *r.move;
  if (same_plan_ahead(m.schedule.trajectory, m.next_step, s.trajectory)) {
    m.stale = false;
    return;
  }
  m.schedule = s;
  m.next_step = 0;
  m.wait_until_s = -1.0;
  m.stale = false;
  r.controlled.driver->cancel_all();
  report.events.push_back({now_s, r.controlled.config.id, "replan", "joint plan changed for robot " + requester});
  report.plans.push_back({now_s, r.controlled.config.id, m.request.id, s.route.waypoints});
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
    p.moving = r.move.has_value() || r.out_of_control || std::hypot(r.velocity_in_s.x, r.velocity_in_s.y) > 0.05;
    out.push_back(p);
  }
  (void)t_s;
  return out;
}

void Controller::finish(Robot& r, double now_s, bool arrived, const std::string& reason, StepReport& report) {
  Move& m = *r.move;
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
    const bool routine = arrived || reason == "superseded" || reason == "blocked";
    report.events.push_back(
        {now_s, r.controlled.config.id, routine ? "step" : "fault", std::string("moved aside: ") + reason});
  }
  if (!arrived && r.controlled.driver->state() != roomba::DriverState::Failed) r.controlled.driver->cancel_all();
  r.move.reset();
}

double Controller::route_progress_in(const std::string& id) const {
  const Robot* other = nullptr;
  for (const auto& r : robots_)
    if (r.controlled.config.id == id) other = &r;
  if (!other || !other->move) return HUGE_VAL;
  const Move& m = *other->move;
  const auto& steps = m.schedule.trajectory.steps();
  const Pose2 seen = current_pose(*other);
  double arc = 0.0;
  // Steps before next_step were sent to the driver; the last of them may
  // still be under way: its part is where the robot is along it.
  for (size_t i = 0; i < steps.size() && i < m.next_step; ++i) {
    const planning::Step& s = steps[i];
    if (s.kind != planning::StepKind::translate) continue;
    const double len = std::fabs(s.amount);
    if (i + 1 < m.next_step || len < 1e-9) {
      arc += len;
      continue;
    }
    const double ux = (s.to.x - s.from.x) / len, uy = (s.to.y - s.from.y) / len;
    arc += std::clamp((seen.x - s.from.x) * ux + (seen.y - s.from.y) * uy, 0.0, len);
  }
  return arc;
}

void Controller::feed(Robot& r, double now_s, StepReport& report) {
  if (!r.move || r.lost || r.halted) return;
  roomba::RobotPort& driver = *r.controlled.driver;
  if (driver.state() == roomba::DriverState::Failed) {
    finish(r, now_s, false, driver_failure_reason(driver.failure_reason()), report);
    return;
  }
  if (driver.state() != roomba::DriverState::Idle || driver.pending_steps() > 0) return;
  if (!r.pose) return;  // not seen yet: wait for the camera
  Move& m = *r.move;
  if (m.wait_until_s > now_s) return;

  const Pose2 here = r.pose->pose;
  const auto& steps = m.schedule.trajectory.steps();
  while (m.next_step < steps.size()) {
    const planning::Step& s = steps[m.next_step];
    if (s.kind == planning::StepKind::wait) {
      if (m.wait_until_s < 0) {
        m.wait_until_s = now_s + s.duration_s;
        report.events.push_back({now_s, r.controlled.config.id, "pause", fmt(s.duration_s) + " s: " + s.reason});
        return;
      }
      // The planned duration assumed the other robot keeps to its plan; it
      // is safe to go on only once the camera sees it past the conflict.
      if (!s.yield_to.empty() && route_progress_in(s.yield_to) < s.until_other_arc_in) return;
      m.wait_until_s = -1;
      ++m.next_step;
      report.events.push_back({now_s, r.controlled.config.id, "resume",
                               s.yield_to.empty() ? "after the planned pause" : "robot " + s.yield_to + " has passed"});
      continue;
    }
    ++m.next_step;
    if (s.kind == planning::StepKind::rotate) continue;  // folded into the translation below
    // One segment, from where the camera sees the robot to the step's end.
    const Point2 target{s.to.x, s.to.y};
    const double d = std::hypot(target.x - here.x, target.y - here.y);
    const double turn = wrap_angle(std::atan2(target.y - here.y, target.x - here.x) - here.theta);
    if (std::fabs(turn) > kMinRotateRad) driver.enqueue_rotate(turn, config_.rotate_speed_mm_s);
    driver.enqueue_translate(d, m.request.speed_mm_s);
    report.events.push_back(
        {now_s, r.controlled.config.id, "step",
         "rotate " + fmt(turn * 180.0 / kPi, 1) + " deg, translate " + fmt(d) + " in to " + at(target)});
    return;
  }

  if (m.blocked) return;  // at the nearest safe point: retry_blocked() tries again
  // Steps done: the camera decides whether the robot is there.
  const Point2 goal = m.request.target;
  const double err = std::hypot(goal.x - here.x, goal.y - here.y);
  if (err <= config_.arrival_tolerance_in || m.corrections >= config_.max_corrections) {
    finish(r, now_s, true, "arrived", report);
    return;
  }
  ++m.corrections;
  double turn = wrap_angle(std::atan2(goal.y - here.y, goal.x - here.x) - here.theta);
  double d = err;
  if (std::fabs(turn) > kPi / 2) {  // behind: back up rather than turn around
    turn = wrap_angle(turn - kPi);
    d = -err;
  }
  if (std::fabs(turn) > kMinRotateRad) driver.enqueue_rotate(turn, config_.rotate_speed_mm_s);
  driver.enqueue_translate(d, config_.correction_speed_mm_s);
  report.events.push_back(
      {now_s, r.controlled.config.id, "correct",
       "camera sees the robot " + fmt(err, 3) + " in from its target; correction " + std::to_string(m.corrections)});
}

void Controller::observe(Robot& r, const tracker::RobotTrack& track, double t_s, StepReport& report) {
  const std::string& id = r.controlled.config.id;
  if (track.measured && !track.lost) {
    PoseReport p;
    p.robot = id;
    p.t_s = track.measured_at_s >= 0 ? track.measured_at_s : t_s;
    p.pose = track.pose;
    p.source = track.source;
    p.error_in = track.error_in;
    p.inliers = track.inliers;
    p.cameras = static_cast<int>(track.cameras.size());
    if (r.pose && p.t_s > r.pose->t_s) {
      const double dt = p.t_s - r.pose->t_s;
      r.velocity_in_s = {(p.pose.x - r.pose->pose.x) / dt, (p.pose.y - r.pose->pose.y) / dt};
      if (r.move) r.move->path_in += distance(p.pose, r.pose->pose);
    }
    if (r.move)
      r.move->closest_in = std::min(
          r.move->closest_in, std::hypot(p.pose.x - r.move->request.target.x, p.pose.y - r.move->request.target.y));
    r.pose = p;
    report.poses.push_back(p);
    r.controlled.driver->reset_pose(p.pose);  // the camera, not odometry, is the reference
    r.unseen_cycles = 0;
    r.seen_s = t_s;
    track_runaway(r, t_s, report);
    if (r.lost) {
      r.lost = false;
      report.events.push_back({t_s, id, "found", "tracked again with " + std::to_string(p.inliers) + " inliers"});
      if (!r.halted) r.controlled.driver->resume();
    }
    return;
  }
  const bool expected = r.move.has_value() || track.lost;
  if (!expected) {  // a static robot between rescans
    r.seen_s = t_s;
    return;
  }
  ++r.unseen_cycles;
  const double unseen_s = t_s - r.seen_s;
  // Counted in cycles and in time: one slow cycle (a wait for a full scan)
  // must not leave a robot driving blind.
  if (!r.lost && (r.unseen_cycles >= config_.lost_cycles || unseen_s >= config_.blind_pause_s)) {
    r.lost = true;
    r.velocity_in_s = {};
    r.controlled.driver->pause();
    report.events.push_back({t_s, id, "lost",
                             "no pose for " + std::to_string(r.unseen_cycles) + " cycles, " + fmt(unseen_s) + " s (" +
                                 (track.reason.empty() ? "not found" : track.reason) + "): robot stopped"});
  }
  if (r.lost && r.move && unseen_s >= config_.lost_timeout_s)
    finish(r, t_s, false, "lost: no pose for " + fmt(unseen_s, 1) + " s", report);
}

void Controller::read_driver(Robot& r, double t_s, StepReport& report) {
  read_driver_events(r, t_s, report);
  roomba::RobotPort& driver = *r.controlled.driver;
  for (const roomba::StepEvent& e : driver.drain_events()) {
    if (e.kind == roomba::StepEvent::Kind::Completed) r.progress_s = t_s;
    // The driver stops a translation on a bumper and cancels the rest; the
    // move cannot go on as planned (something is in the way).
    if (e.kind == roomba::StepEvent::Kind::Failed && r.move && driver.state() != roomba::DriverState::Failed &&
        e.reason.find("bumper") != std::string::npos)
      finish(r, t_s, false, "bump: " + e.reason, report);
  }
  const auto battery = driver.battery();
  if (!battery || r.low_battery || battery->charge_mah >= config_.low_battery_fraction * battery->capacity_mah) return;
  r.low_battery = true;
  report.events.push_back({t_s, r.controlled.config.id, "battery",
                           "battery low (" + battery_text(*battery) + ", below " +
                               fmt(100.0 * config_.low_battery_fraction, 0) +
                               " %): " + (r.move ? "finishes its move, then" : "it") + " takes no new move"});
}

void Controller::watch_progress(Robot& r, double t_s, StepReport& report) {
  const Pose2 here = current_pose(r);
  const roomba::RobotPort& driver = *r.controlled.driver;
  // Capped below a drivable speed by the safety filter: waiting for another robot.
  const bool driving = r.move && r.pose && !r.lost && !r.halted && r.move->wait_until_s < 0 &&
                       driver.state() == roomba::DriverState::Moving &&
                       driver.speed_limit() >= roomba::kMinDriveSpeedMmS;
  const bool progressed = distance(here, r.progress_pose) > config_.stall_progress_in ||
                          std::fabs(wrap_angle(here.theta - r.progress_pose.theta)) > config_.stall_progress_rad;
  if (!driving || progressed) {
    r.progress_pose = here;
    r.progress_s = t_s;
    return;
  }
  if (t_s - r.progress_s < config_.stall_timeout_s) return;
  finish(r, t_s, false,
         "no progress: driven for " + fmt(t_s - r.progress_s, 1) + " s and still within " +
             fmt(config_.stall_progress_in) + " in of " + at({r.progress_pose.x, r.progress_pose.y}),
         report);
}

void Controller::replan(Robot& r, double t_s, const std::string& why, StepReport& report) {
  Move old = *r.move;
  report.events.push_back({t_s, r.controlled.config.id, "replan", why});
  r.move.reset();
  r.controlled.driver->cancel_all();
  try {
    submit(old.request, t_s, report);
    r.move->path_in = old.path_in;
    r.move->corrections = old.corrections;
    r.move->closest_in = old.closest_in;
    if (old.blocked_since_s >= 0 && r.move->blocked_since_s < 0) {
      r.move->blocked_since_s = old.blocked_since_s;
      r.move->blocked_by = old.blocked_by;
    }
  } catch (const std::invalid_argument& e) {
    r.move = old;
    if (++r.move->failed_replans <= config_.max_failed_replans) {
      // Often passing: a robot halted next to another has no plan while that
      // one is still there, and does once it has moved on. Hold still (halted,
      // so the halt logic re-plans again after replan_after_halt_s) and
      // re-drive the interrupted segment when going on.
      if (r.move->next_step > 0 && r.move->wait_until_s < 0) --r.move->next_step;
      r.halted = true;
      r.halted_since_s = t_s;
      r.controlled.driver->pause();
      report.events.push_back({t_s, r.controlled.config.id, "halt",
                               "cannot re-plan yet (" + std::to_string(r.move->failed_replans) + " of " +
                                   std::to_string(config_.max_failed_replans) + "): " + e.what()});
      return;
    }
    finish(r, t_s, false, std::string("cannot re-plan: ") + e.what(), report);
  }
}

void Controller::monitor_separation(double t_s, StepReport& report) {
  const double h = config_.halt_horizon_s;
  auto ahead = [&](const Robot& r) {
    const Pose2 p = current_pose(r);
    return Point2{p.x + r.velocity_in_s.x * h, p.y + r.velocity_in_s.y * h};
  };
  std::vector<bool> must_halt(robots_.size(), false);
  std::vector<std::string> why(robots_.size());
  for (size_t i = 0; i < robots_.size(); ++i) {
    const Robot& a = robots_[i];
    if (!a.move || !a.pose) continue;
    // Leaving the arena?
    const Point2 pa = ahead(a);
    const double r = a.controlled.config.radius_in;
    if (pa.x < r || pa.y < r || pa.x > testbed_.width_in - r || pa.y > testbed_.height_in - r) {
      must_halt[i] = true;
      why[i] = "about to leave the arena at " + at(pa);
    }
    for (size_t j = 0; j < robots_.size(); ++j) {
      if (i == j || !robots_[j].pose) continue;
      const Robot& b = robots_[j];
      const Pose2 qa = current_pose(a), qb = current_pose(b);
      const double d_now = std::hypot(qa.x - qb.x, qa.y - qb.y);
      const Point2 pb = ahead(b);
      const double d_ahead = std::hypot(pa.x - pb.x, pa.y - pb.y);
      // a closes in on b by its own motion
      const double ux = (qb.x - qa.x) / std::max(d_now, 1e-9), uy = (qb.y - qa.y) / std::max(d_now, 1e-9);
      const double closing = a.velocity_in_s.x * ux + a.velocity_in_s.y * uy;
      if (std::min(d_now, d_ahead) < config_.collision_threshold_in && closing > kClosingSpeedInS) {
        must_halt[i] = true;
        why[i] = "predicted separation " + fmt(std::min(d_now, d_ahead)) + " in from robot " + b.controlled.config.id +
                 " (threshold " + fmt(config_.collision_threshold_in) + " in)";
      }
    }
    if (i < runaway_halt_.size() && !runaway_halt_[i].empty()) {
      must_halt[i] = true;
      why[i] = runaway_halt_[i];
    }
  }
  for (size_t i = 0; i < robots_.size(); ++i) {
    Robot& r = robots_[i];
    const std::string& id = r.controlled.config.id;
    if (must_halt[i] && !r.halted) {
      r.halted = true;
      r.halted_since_s = t_s;
      r.controlled.driver->pause();
      report.events.push_back({t_s, id, "halt", why[i]});
    } else if (r.halted && !must_halt[i]) {
      // Clear when nobody is within the threshold any more.
      bool clear = true;
      for (size_t j = 0; j < robots_.size(); ++j) {
        if (i == j || !robots_[j].pose) continue;
        if (distance(current_pose(r), current_pose(robots_[j])) < config_.collision_threshold_in) clear = false;
      }
      const bool waited = t_s - r.halted_since_s > config_.replan_after_halt_s;
      // A stale schedule is re-planned at the re-plan pace too (its last try may just have failed).
      if ((clear && !(r.move && r.move->stale && !waited)) || waited) {
        r.halted = false;
        if (!r.move) continue;
        if (!clear || r.move->stale) {
          // Stuck, or its schedule is no longer part of the joint plan: plan
          // again from here around the others.
          replan(r, t_s, "halted for " + fmt(t_s - r.halted_since_s) + " s", report);
        } else {
          if (!r.lost) r.controlled.driver->resume();
          report.events.push_back({t_s, id, "resume", "separation restored"});
        }
      }
    }
  }
}

void Controller::apply_safety_filter() {
  std::vector<Pose2> poses;
  std::vector<planning::Velocity> desired;
  for (const auto& r : robots_) {
    const Pose2 p = current_pose(r);
    poses.push_back(p);
    const double v = r.velocity_in_s.x * std::cos(p.theta) + r.velocity_in_s.y * std::sin(p.theta);
    desired.push_back({r.move ? v : 0.0, 0.0});
  }
  const auto result = safety_.filter_unicycle(poses, desired);
  for (size_t i = 0; i < robots_.size(); ++i) {
    roomba::RobotPort& driver = *robots_[i].controlled.driver;
    double limit = robots_[i].controlled.config.max_speed_mm_s;
    if (result.stopped && robots_[i].move) {
      limit = 0.0;
    } else if (result.modified[i] && robots_[i].move) {
      const auto& c = result.commands[i];
      limit = std::min(limit, std::fabs(c.v_in_s) * kMmPerInch + std::fabs(c.omega_rad_s) * kHalfWheelBaseMm);
    }
    if (std::fabs(driver.speed_limit() - limit) > 1e-9) driver.set_speed_limit(limit);
  }
}

void Controller::update(double t_s, const std::vector<tracker::RobotTrack>& tracks, StepReport& report) {
  for (auto& r : robots_) read_driver(r, t_s, report);
  for (const auto& track : tracks) {
    for (auto& r : robots_)
      if (r.controlled.config.id == track.robot_id) observe(r, track, t_s, report);
  }
  for (auto& r : robots_) watch_progress(r, t_s, report);
  for (auto& r : robots_) {
    if (!r.move || r.lost || r.halted || !r.pose) continue;
    // Off the plan? (only while translating: the plan's timing is not the robot's)
    const Move& m = *r.move;
    if (m.next_step > 0 && m.next_step <= m.schedule.trajectory.steps().size()) {
      const planning::Step& s = m.schedule.trajectory.steps()[m.next_step - 1];
      if (s.kind == planning::StepKind::translate) {
        // Distance of the robot from the segment it is driving.
        const double vx = s.to.x - s.from.x, vy = s.to.y - s.from.y;
        const double len2 = vx * vx + vy * vy;
        const Pose2 p = r.pose->pose;
        double u = len2 > 0 ? ((p.x - s.from.x) * vx + (p.y - s.from.y) * vy) / len2 : 0.0;
        u = std::clamp(u, 0.0, 1.0);
        const double off = std::hypot(p.x - (s.from.x + u * vx), p.y - (s.from.y + u * vy));
        if (off > config_.replan_deviation_in) replan(r, t_s, fmt(off) + " in off the planned segment", report);
      }
    }
  }
  keep_clear_of_runaways(t_s, report);
  monitor_separation(t_s, report);
  for (auto& r : robots_) retry_blocked(r, t_s, report);
  apply_safety_filter();
  for (auto& r : robots_) feed(r, t_s, report);
}

std::optional<PoseReport> Controller::last_pose(const std::string& id) const {
  for (const auto& r : robots_)
    if (r.controlled.config.id == id) {
      if (r.pose) return r.pose;
      return PoseReport{id, 0.0, r.controlled.config.start, "start", 0.0, 0, 0};
    }
  return std::nullopt;
}

void Controller::operator_stop(double now_s, const std::string& source, StepReport& report) {
  int ended = 0;
  for (auto& r : robots_) {
    if (r.move) {
      ended += r.move->request.id > 0;
      finish(r, now_s, false, kOperatorStopReason, report);
    }
    // Not the ramped stop of finish(): an operator stop is an emergency.
    if (r.controlled.driver->state() != roomba::DriverState::Failed) r.controlled.driver->stop_now();
  }
  if (!operator_stopped_)
    report.events.push_back({now_s, "", "operator",
                             kOperatorStopReason + " by " + source + ": " + std::to_string(ended) +
                                 " moves ended, every robot stopped; new moves are refused until resumed"});
  operator_stopped_ = true;
}

void Controller::operator_resume(double now_s, const std::string& source, StepReport& report) {
  if (!operator_stopped_) return;
  operator_stopped_ = false;
  report.events.push_back({now_s, "", "operator", "resumed by " + source + ": new moves are accepted again"});
}

bool Controller::busy() const {
  return std::any_of(robots_.begin(), robots_.end(), [](const Robot& r) { return r.move.has_value(); });
}

}  // namespace mint::agent
