// One robot against the robots planned before it: its shortest path, then,
// round by round, the earliest predicted conflict and a remedy for it, tried
// in this order: a pause before the conflict (off the other's sweep if there
// is such a point), a detour around the other's parking spot, a request to
// be planned first, a step aside off everyone's sweeps; failing all of them,
// a request that the other waits at its start.
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "mobility-agent/planning/multi_robot_detail.hpp"

namespace mint::agent::planning::detail {

namespace {

// What a remedy did: changed the route (check it again), did not apply, or
// decided the robot's outcome (returned as it is).
enum class Remedy { rerouted, no_help, decided };

struct Conflict {
  const Trajectory* traj = nullptr;  // ours, this round
  const Planned* other = nullptr;
  double t_s = 0.0;     // earliest sampled time of the conflict
  double buffer = 0.0;  // the pair's sampling buffer
  double clear = 0.0;   // distance kept from the other's sweep when waiting or stepping aside
  double s_arc = 0.0;   // where along our route it happens
  std::string why;      // for the events
  const std::string& other_id() const { return other->task->id; }
};

class RobotScheduler {
 public:
  RobotScheduler(const PlanningContext& ctx, const ScheduleRequest& req)
      : ctx_(ctx),
        req_(req),
        task_(req.task),
        thr_(ctx.config.collision_threshold_in),
        segments_(ctx.planner.config().circle_segments),
        start_{req.task.pose.x, req.task.pose.y},
        goal_(*req.task.goal),
        horizon_(req.now_s + ctx.config.lookahead_s),
        avoid_(req.static_regions) {
    out_.schedule.id = task_.id;
    out_.schedule.moving = true;
  }

  Outcome run() {
    PathResult path = ctx_.plan_path(start_, goal_, avoid_);
    if (!path.ok()) return fail(path.status, path.reason);
    out_.schedule.shortest_path_in = path.length_in;
    route_.waypoints = path.waypoints;
    if (req_.delay_s > 0.0) base_pauses_.push_back({0.0, req_.delay_s, req_.delay_reason, "", 0.0});
    route_.pauses = base_pauses_;

    for (int round = 0; round < ctx_.config.max_rounds_per_robot; ++round) {
      const Trajectory traj = Trajectory::from_route(task_.pose, route_, task_.limits, req_.now_s);
      const std::optional<Conflict> c = earliest_conflict(traj);
      if (!c) return finish(traj);
      if (resolve(*c) == Remedy::decided) return out_;
    }
    return fail(PathStatus::unreachable, "no conflict-free schedule found after " +
                                             std::to_string(ctx_.config.max_rounds_per_robot) + " resolution rounds");
  }

 private:
  void event(EventKind kind, const std::string& detail) { out_.events.push_back({req_.now_s, task_.id, kind, detail}); }
  Outcome fail(PathStatus status, const std::string& why) {
    out_.kind = Outcome::failed;
    out_.schedule.ok = false;
    out_.schedule.path_status = status;
    out_.schedule.failure = why;
    return out_;
  }
  // Hands the conflict back to the pass: plan us first, or delay the other.
  Remedy ask_pass(Outcome::Kind kind, const std::string& other, double delay_s) {
    out_.kind = kind;
    out_.delay_robot = other;
    out_.delay_s = delay_s;
    return Remedy::decided;
  }
  bool swapped_with(const std::string& other) const { return req_.swapped.count({task_.id, other}) > 0; }

  std::optional<Conflict> earliest_conflict(const Trajectory& traj) const;
  Outcome finish(const Trajectory& traj);
  Remedy resolve(const Conflict& c);
  // The remedies.
  Remedy pause_before(const Conflict& c, const std::optional<double>& pause_arc);
  Remedy detour_around_parked(const Conflict& c);
  Remedy step_aside(const Conflict& c);
  std::optional<double> pause_point_off_sweep(const Conflict& c) const;
  std::optional<double> find_wait(double at_arc, const Planned& other) const;
  std::optional<Point2> refuge_off_sweeps(const Conflict& c) const;

  const PlanningContext& ctx_;
  const ScheduleRequest& req_;
  const RobotTask& task_;
  const double thr_;
  const int segments_;
  const Point2 start_;
  const Point2 goal_;
  const double horizon_;
  Outcome out_;
  std::vector<ConvexRegion> avoid_;  // static regions, plus parking spots we route around
  Route route_;
  std::vector<Pause> base_pauses_;  // survive re-routing (they are at the start)
  std::set<std::string> detoured_;  // robots whose parking spot we route around
  bool sidestepped_ = false;
};

// Earliest conflict with any robot planned before us.
std::optional<Conflict> RobotScheduler::earliest_conflict(const Trajectory& traj) const {
  const Planned* other = nullptr;
  double t_conflict = std::numeric_limits<double>::infinity();
  for (const Planned& h : req_.higher) {
    const auto t = ctx_.conflict_time(traj, h.trajectory, req_.now_s, horizon_);
    if (t && *t < t_conflict) {
      t_conflict = *t;
      other = &h;
    }
  }
  if (!other) return std::nullopt;
  Conflict c;
  c.traj = &traj;
  c.other = other;
  c.t_s = t_conflict;
  c.buffer = 0.5 * ctx_.config.sample_dt_s * (traj.max_speed_in_s() + other->trajectory.max_speed_in_s());
  c.clear = thr_ + c.buffer + kSweepSlack;
  c.s_arc = traj.arc_at(t_conflict);
  const double sep = distance(traj.pose_at(t_conflict), other->trajectory.pose_at(t_conflict));
  c.why = fmt("predicted separation %.1f in < %.1f in at t=%.2f s", sep, thr_, t_conflict);
  return c;
}

// No conflict left: resume conditions in terms of the other robot's progress.
Outcome RobotScheduler::finish(const Trajectory& traj) {
  bool any = false;
  for (const Step& st : traj.steps()) {
    if (st.kind != StepKind::wait || st.pause_index < 0) continue;
    Pause& p = route_.pauses[static_cast<size_t>(st.pause_index)];
    for (const Planned& h : req_.higher) {
      if (h.task->id != p.yield_to) continue;
      p.until_other_arc_in = h.trajectory.arc_at(st.t_end_s());
      any = true;
    }
  }
  RobotSchedule& sched = out_.schedule;
  sched.route = route_;
  sched.trajectory = any ? Trajectory::from_route(task_.pose, route_, task_.limits, req_.now_s) : traj;
  out_.kind = Outcome::ok;
  event(EventKind::Plan, fmt("path %.1f in (shortest %.1f in), arrives at t=%.2f s", route_.length_in(),
                             sched.shortest_path_in, traj.end_s()) +
                             (route_.pauses.empty() ? "" : ", " + std::to_string(route_.pauses.size()) + " pause(s)"));
  return out_;
}

Remedy RobotScheduler::resolve(const Conflict& c) {
  const std::string& other_id = c.other_id();
  if (c.t_s >= c.other->trajectory.end_s() && !detoured_.count(other_id)) {
    // The other robot is already parked at its target: waiting cannot help.
    // Going first (passing before it parks) keeps the shortest path; if
    // that was tried, detour around its parking spot.
    if (!swapped_with(other_id)) return ask_pass(Outcome::needs_swap, other_id, 0.0);
    return detour_around_parked(c);
  }
  const std::optional<double> pause_arc = pause_point_off_sweep(c);
  if (pause_before(c, pause_arc) == Remedy::rerouted) return Remedy::rerouted;
  if (pause_arc && !detoured_.count(other_id)) return detour_around_parked(c);
  // Planning this robot first may let both keep their paths.
  if (req_.reorder_first && !swapped_with(other_id)) return ask_pass(Outcome::needs_swap, other_id, 0.0);
  if (!sidestepped_) {
    const Remedy r = step_aside(c);
    if (r != Remedy::no_help) return r;
  }
  return ask_pass(Outcome::needs_delay, other_id, 4.0 * ctx_.config.wait_step_s);
}

// Latest point before the conflict that is off the other's whole sweep:
// waiting there is safe however long the other takes.
std::optional<double> RobotScheduler::pause_point_off_sweep(const Conflict& c) const {
  std::vector<Point2> sweep = c.other->route.waypoints;
  sweep.insert(sweep.begin(), Point2{c.other->task->pose.x, c.other->task->pose.y});
  for (double s = c.s_arc;; s -= kPauseSearchStep) {
    const double ss = std::max(0.0, s);
    if (distance_to_polyline(route_.point_at_arc(ss), sweep) >= c.clear) return ss;
    if (ss <= 0.0) return std::nullopt;
  }
}

// Remedy: pause before the conflict until the other has passed.
Remedy RobotScheduler::pause_before(const Conflict& c, const std::optional<double>& pause_arc) {
  // Without a point off the sweep, points on it at growing distances before
  // the conflict: safe if the timing works out, which find_wait checks
  // against the other's whole trajectory.
  std::vector<double> candidates;
  if (pause_arc) {
    candidates.push_back(*pause_arc);
  } else {
    for (double back = 0.0; c.s_arc - back > 0.0; back = back == 0.0 ? 2.0 : 2.0 * back)
      candidates.push_back(c.s_arc - back);
    candidates.push_back(0.0);
  }
  for (double at_arc : candidates) {
    if (const auto wait = find_wait(at_arc, *c.other)) {
      const Point2 at = route_.point_at_arc(at_arc);
      route_.pauses.push_back({at_arc, *wait, "yield to robot " + c.other_id() + ": " + c.why, c.other_id(), 0.0});
      event(EventKind::Pause, fmt("will stop at (%.1f, %.1f) for %.2f s to let ", at.x, at.y, *wait) + "robot " +
                                  c.other_id() + " pass (" + c.why + ")");
      return Remedy::rerouted;
    }
  }
  return Remedy::no_help;
}

// The shortest wait at `at_arc` (on the wait_step grid) after which the
// other robot is no longer in the way, if there is one.
std::optional<double> RobotScheduler::find_wait(double at_arc, const Planned& other) const {
  const MultiRobotConfig& cfg = ctx_.config;
  auto clear_with = [&](double wait) {
    Route r = route_;
    r.pauses.push_back({at_arc, wait, "", "", 0.0});
    const Trajectory t = Trajectory::from_route(task_.pose, r, task_.limits, req_.now_s);
    return !ctx_.conflict_time(t, other.trajectory, req_.now_s, horizon_);
  };
  // Waiting longer than until the other robot has stopped cannot help against it.
  const double useful = std::min(cfg.max_wait_s, other.trajectory.end_s() - req_.now_s + 2.0 * cfg.wait_step_s);
  // Coarse scan, then refine downwards to the shortest wait on the grid.
  const double coarse = 4.0 * cfg.wait_step_s;
  for (double w = coarse; w <= useful + coarse; w += coarse) {
    if (!clear_with(w)) continue;
    double best = w;
    for (double f = w - cfg.wait_step_s; f > 0.0 && f > w - coarse + 1e-9; f -= cfg.wait_step_s) {
      if (!clear_with(f)) break;
      best = f;
    }
    return best;
  }
  return std::nullopt;
}

// Remedy: route around the spot where the other robot parks.
Remedy RobotScheduler::detour_around_parked(const Conflict& c) {
  const std::string& other_id = c.other_id();
  const Point2 parked{c.other->trajectory.final_pose().x, c.other->trajectory.final_pose().y};
  if (distance(parked, goal_) < thr_ + c.buffer) {
    fail(PathStatus::target_in_obstacle, "target " + point_text(goal_) +
                                             " is within the collision threshold of robot " + other_id + "'s target " +
                                             point_text(parked));
    return Remedy::decided;
  }
  detoured_.insert(other_id);
  avoid_.push_back(disc_region(parked, thr_ + c.buffer, segments_, "robot " + other_id + " (at its target)"));
  PathResult detour = ctx_.plan_path(start_, goal_, avoid_);
  if (!detour.ok()) {
    // No way around its parking spot: it has to arrive after we passed
    // (the pass re-plans with it waiting at its start, within budget).
    out_.schedule.failure = "no way to target " + point_text(goal_) + " around robot " + other_id +
                            " parked at its target " + point_text(parked) + ": " + detour.reason;
    return ask_pass(Outcome::needs_delay, other_id, std::max(ctx_.config.wait_step_s, c.traj->end_s() - req_.now_s));
  }
  route_.waypoints = detour.waypoints;
  route_.pauses = base_pauses_;
  sidestepped_ = false;
  event(EventKind::Replan,
        "detour around robot " + other_id + " parked at its target " + point_text(parked) + " (" + c.why + ")");
  return Remedy::rerouted;
}

// The nearest point off every higher-priority robot's sweep, reached in a
// straight line, from the start or a few points ahead on the path; the one
// adding the least way wins.
std::optional<Point2> RobotScheduler::refuge_off_sweeps(const Conflict& c) const {
  std::vector<ConvexRegion> sweeps = avoid_;
  for (const Planned& h : req_.higher) {
    Point2 prev{h.task->pose.x, h.task->pose.y};
    for (const Point2& w : h.route.waypoints) {
      sweeps.push_back(capsule_region(prev, w, c.clear, segments_, "sweep of robot " + h.task->id));
      prev = w;
    }
  }
  // The way out is a straight line: it must not cross a parked robot or obstacle.
  auto way_out_clear = [&](const Point2& q) {
    for (const ConvexRegion& r : avoid_)
      if (segment_crosses_interior(r, start_, q)) return false;
    for (const ConvexRegion& r : ctx_.planner.static_regions())
      if (segment_crosses_interior(r, start_, q)) return false;
    return distance(q, start_) > kBoundaryEps;
  };
  std::optional<Point2> refuge;
  double best_cost = std::numeric_limits<double>::infinity();
  for (double ahead : {0.0, 4.0, 8.0, 16.0, 32.0}) {
    if (ahead > 0.0 && ahead > c.s_arc) break;
    const auto q = ctx_.planner.nearest_free_point(route_.point_at_arc(ahead), sweeps);
    if (!q || !way_out_clear(*q)) continue;
    const double cost = distance(start_, *q) + distance(*q, goal_);
    if (cost < best_cost - 1e-9) {
      best_cost = cost;
      refuge = q;
    }
  }
  return refuge;
}

// Remedy: step aside off the others' sweeps and go on from there.
Remedy RobotScheduler::step_aside(const Conflict& c) {
  const std::optional<Point2> refuge = refuge_off_sweeps(c);
  if (!refuge) return Remedy::no_help;
  // Going on from the refuge, also keep clear of where the others park.
  std::vector<ConvexRegion> onward_avoid = avoid_;
  for (const Planned& h : req_.higher) {
    const Point2 parked{h.trajectory.final_pose().x, h.trajectory.final_pose().y};
    if (!detoured_.count(h.task->id) && distance(parked, goal_) >= thr_ + c.buffer)
      onward_avoid.push_back(
          disc_region(parked, thr_ + c.buffer, segments_, "robot " + h.task->id + " (at its target)"));
  }
  PathResult onward = ctx_.plan_path(*refuge, goal_, onward_avoid);
  if (onward.ok()) {
    avoid_ = onward_avoid;
  } else {
    onward = ctx_.plan_path(*refuge, goal_, avoid_);
  }
  if (!onward.ok()) return Remedy::no_help;
  Route aside;
  aside.waypoints = {start_, *refuge};
  aside.waypoints.insert(aside.waypoints.end(), onward.waypoints.begin() + 1, onward.waypoints.end());
  aside.pauses = base_pauses_;
  sidestepped_ = true;
  // Stepping aside only helps if it is done before anyone arrives.
  const Trajectory t_aside = Trajectory::from_route(task_.pose, aside, task_.limits, req_.now_s);
  const double at_refuge = t_aside.time_at_arc(distance(start_, *refuge));
  for (const Planned& h : req_.higher) {
    if (ctx_.conflict_time(t_aside, h.trajectory, req_.now_s, at_refuge))
      return ask_pass(Outcome::needs_delay, h.task->id, std::max(ctx_.config.wait_step_s, at_refuge - req_.now_s));
  }
  route_ = aside;
  event(EventKind::Replan,
        "step aside to " + point_text(*refuge) + " to let robot " + c.other_id() + " pass (" + c.why + ")");
  return Remedy::rerouted;
}

}  // namespace

Outcome schedule_robot(const PlanningContext& ctx, const ScheduleRequest& request) {
  return RobotScheduler(ctx, request).run();
}

}  // namespace mint::agent::planning::detail
