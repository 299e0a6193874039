// Accepting a move: checks, the joint plan, committing it (and the moves
// aside it asks of parked robots), the approach to a target other robots
// block for now and its retries.
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "mobility-agent/controller.hpp"
#include "mobility-agent/controller_detail.hpp"

namespace mint::agent {

using detail::at;
using detail::battery_text;
using detail::fmt;

namespace {

// Points tried on the way to a target other robots block, half a collision
// threshold apart back from it.
constexpr int kApproachCandidates = 8;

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
    if (requester.move)
      finish(requester, now_s, {requester.move->blocked ? MoveEnd::Blocked : MoveEnd::Superseded, ""}, report);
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
  report.events.push_back({now_s, request.robot, EventKind::Blocked,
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
    report.events.push_back({t_s, r.controlled.config.id, EventKind::Resume,
                             "target " + at(old.request.target) + " free again after " +
                                 fmt(t_s - old.blocked_since_s) + " s blocked by robot " + old.blocked_by});
  }
  for (auto& e : attempt.events)
    if (e.kind != EventKind::Blocked || !fresh.blocked) report.events.push_back(e);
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
  if (requester.out_of_control())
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
    // Moving it aside would fail at once (and the others' plans would
    // count on a move that never happens).
    task.movable = !r.out_of_control() && r.controlled.driver->state() != roomba::DriverState::Failed;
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

// A robot on its way that the committed plan has no schedule for (only a
// move aside from a runaway commits such a plan; plan_problem refuses the
// others) stands where it is: the others' schedules count on it standing
// there, not on its old one. It re-plans once halted long enough.
void Controller::hold_left_out(Robot& r, const std::string& requester, const planning::RobotSchedule* s, double now_s,
                               StepReport& report) {
  r.move->stale = true;
  if (r.halted) return;
  r.halted = true;
  r.halted_since_s = now_s;
  r.controlled.driver->pause();
  report.events.push_back({now_s, r.controlled.config.id, EventKind::Halt,
                           "left out of the joint plan for robot " + requester + "'s move: " +
                               (s ? s->failure : std::string("no plan for it"))});
}

void Controller::commit(Robot& requester, const MoveRequest& request, const planning::MultiRobotPlan& plan,
                        const std::optional<Point2>& goal, double now_s, StepReport& report) {
  // A move still blocked when its successor comes ends "blocked"; one that
  // was merely late, "superseded".
  if (requester.move)
    finish(requester, now_s, {requester.move->blocked ? MoveEnd::Blocked : MoveEnd::Superseded, ""}, report);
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
      if (planned_moving(r, requester)) hold_left_out(r, request.robot, s, now_s, report);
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
      report.events.push_back({now_s, r.controlled.config.id, EventKind::Plan,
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
  m.pause_until_s.reset();
  m.stale = false;
  r.controlled.driver->cancel_all();
  report.events.push_back(
      {now_s, r.controlled.config.id, EventKind::Replan, "joint plan changed for robot " + requester});
  report.plans.push_back({now_s, r.controlled.config.id, m.request.id, s.route.waypoints});
}

}  // namespace mint::agent
