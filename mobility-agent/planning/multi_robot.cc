#include "mobility-agent/planning/multi_robot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <stdexcept>

namespace mint::agent::planning {

namespace {

std::string fmt(const char* format, double a, double b = 0.0, double c = 0.0, double d = 0.0) {
  char buf[200];
  std::snprintf(buf, sizeof buf, format, a, b, c, d);
  return buf;
}

std::string point_text(const Point2& p) { return fmt("(%.1f, %.1f)", p.x, p.y); }

// Centre distance; plain sqrt, as std::hypot is slow and these values are small.
double centre_distance(const Pose2& a, const Pose2& b) {
  const double dx = a.x - b.x, dy = a.y - b.y;
  return std::sqrt(dx * dx + dy * dy);
}

// Extra clearance (in) kept from another robot's sweep when choosing where to wait.
constexpr double kSweepSlack = 0.5;
const std::string kYieldReason = "wait at start for a lower-priority robot to step aside";
// Largest sampling buffer of a pair (both at the driver's top speed, 500 mm/s).
double max_sampling_buffer_in(const MultiRobotConfig& c) { return 0.5 * c.sample_dt_s * 2.0 * (500.0 / kMmPerInch); }
// Resolution (in) of the backward search for a pause point.
constexpr double kPauseSearchStep = 0.5;

}  // namespace

void MultiRobotConfig::validate() const {
  auto positive = [](double v, const char* name) {
    if (!(v > 0.0) || !std::isfinite(v))
      throw std::invalid_argument(std::string("multi-robot config ") + name + " must be a positive number");
  };
  positive(collision_threshold_in, "collision_threshold_in");
  positive(lookahead_s, "lookahead_s");
  positive(sample_dt_s, "sample_dt_s");
  positive(wait_step_s, "wait_step_s");
  positive(max_wait_s, "max_wait_s");
  if (tie_orders < 1) throw std::invalid_argument("multi-robot config tie_orders must be >= 1");
  if (max_rounds_per_robot < 1 || max_restarts_per_robot < 0)
    throw std::invalid_argument("multi-robot config max_rounds_per_robot must be >= 1 and max_restarts_per_robot >= 0");
}

const RobotSchedule* MultiRobotPlan::find(const std::string& id) const {
  for (const RobotSchedule& r : robots)
    if (r.id == id) return &r;
  return nullptr;
}

std::optional<double> first_conflict_time(const Trajectory& a, const Trajectory& b, double t0, double t1,
                                          double threshold, double dt) {
  // Between samples the centres approach by at most (va + vb) * dt / 2.
  const double closing = a.max_speed_in_s() + b.max_speed_in_s();
  const double limit = threshold + 0.5 * dt * closing;
  // After both robots have stopped for good nothing changes: one last sample.
  const double stop = std::min(t1, std::max(a.end_s(), b.end_s()) + dt);
  for (double t = t0;;) {
    const double tt = std::min(t, stop);
    const double d = centre_distance(a.pose_at(tt), b.pose_at(tt));
    if (d < limit) return tt;
    if (tt >= stop) break;
    // They cannot close the gap above the limit faster than `closing`.
    t = tt + std::max(dt, closing > 0.0 ? (d - limit) / closing : stop - tt);
  }
  return std::nullopt;
}

double min_separation(const Trajectory& a, const Trajectory& b, double t0, double t1, double dt) {
  const double closing = a.max_speed_in_s() + b.max_speed_in_s();
  double best = std::numeric_limits<double>::infinity();
  const double stop = std::min(t1, std::max(a.end_s(), b.end_s()) + dt);
  for (double t = t0;;) {
    const double tt = std::min(t, stop);
    const double d = centre_distance(a.pose_at(tt), b.pose_at(tt));
    best = std::min(best, d);
    if (tt >= stop) break;
    // Skip what cannot get below the best so far (minus the sampling slack).
    const double slack = d - best + 0.5 * dt * closing;
    t = tt + std::max(dt, closing > 0.0 ? (slack - 0.5 * dt * closing) / closing : stop - tt);
  }
  return best;
}

struct MultiRobotPlanner::Planned {
  const RobotTask* task = nullptr;
  Route route;
  Trajectory trajectory;
};

struct MultiRobotPlanner::Outcome {
  enum Kind { ok, failed, needs_delay, needs_swap } kind = failed;
  RobotSchedule schedule;
  std::vector<AgentEvent> events;
  std::string delay_robot;  // needs_delay: who should wait at its start
  double delay_s = 0.0;
};

MultiRobotPlanner::MultiRobotPlanner(const PathPlanner& planner, MultiRobotConfig config)
    : planner_(planner), config_(config) {
  config_.validate();
}

double MultiRobotPlanner::sampling_buffer(const Trajectory& a, const Trajectory& b) const {
  return 0.5 * config_.sample_dt_s * (a.max_speed_in_s() + b.max_speed_in_s());
}

std::optional<double> MultiRobotPlanner::find_wait(const RobotTask& task, const Route& route, double at_arc,
                                                   const Planned& other, double now_s) const {
  const double horizon = now_s + config_.lookahead_s;
  auto clear_with = [&](double wait) {
    Route r = route;
    r.pauses.push_back({at_arc, wait, "", "", 0.0});
    const Trajectory t = Trajectory::from_route(task.pose, r, task.limits, now_s);
    return !first_conflict_time(t, other.trajectory, now_s, horizon, config_.collision_threshold_in,
                                config_.sample_dt_s);
  };
  // Waiting longer than until the other robot has stopped cannot help against it.
  const double useful = std::min(config_.max_wait_s, other.trajectory.end_s() - now_s + 2.0 * config_.wait_step_s);
  // Coarse scan, then refine downwards to the shortest wait on the grid.
  const double coarse = 4.0 * config_.wait_step_s;
  for (double w = coarse; w <= useful + coarse; w += coarse) {
    if (!clear_with(w)) continue;
    double best = w;
    for (double f = w - config_.wait_step_s; f > 0.0 && f > w - coarse + 1e-9; f -= config_.wait_step_s) {
      if (!clear_with(f)) break;
      best = f;
    }
    return best;
  }
  return std::nullopt;
}

MultiRobotPlanner::Outcome MultiRobotPlanner::schedule_one(const RobotTask& task, const std::vector<Planned>& higher,
                                                           double delay_s, const std::string& delay_reason,
                                                           const Swaps& swapped, bool reorder_first,
                                                           const std::vector<ConvexRegion>& static_regions,
                                                           double now_s) const {
  Outcome out;
  RobotSchedule& sched = out.schedule;
  sched.id = task.id;
  sched.moving = true;
  const Point2 start{task.pose.x, task.pose.y};
  const Point2 goal = *task.goal;
  const double thr = config_.collision_threshold_in;
  const int segments = planner_.config().circle_segments;
  auto event = [&](const std::string& kind, const std::string& detail) {
    out.events.push_back({now_s, task.id, kind, detail});
  };
  auto fail = [&](PathStatus status, const std::string& why) {
    out.kind = Outcome::failed;
    sched.ok = false;
    sched.path_status = status;
    sched.failure = why;
    return out;
  };

  std::vector<ConvexRegion> avoid = static_regions;
  PathResult path = planner_.plan(start, goal, avoid);
  if (!path.ok()) return fail(path.status, path.reason);
  sched.shortest_path_in = path.length_in;

  Route route;
  route.waypoints = path.waypoints;
  std::vector<Pause> base_pauses;  // survive re-routing (they are at the start)
  if (delay_s > 0.0) base_pauses.push_back({0.0, delay_s, delay_reason, "", 0.0});
  route.pauses = base_pauses;

  std::set<std::string> detoured;  // robots whose parking spot we route around
  bool sidestepped = false;
  const double horizon = now_s + config_.lookahead_s;

  for (int round = 0; round < config_.max_rounds_per_robot; ++round) {
    const Trajectory traj = Trajectory::from_route(task.pose, route, task.limits, now_s);
    // Earliest conflict with any higher-priority robot.
    const Planned* other = nullptr;
    double t_conflict = std::numeric_limits<double>::infinity();
    for (const Planned& h : higher) {
      const auto t = first_conflict_time(traj, h.trajectory, now_s, horizon, thr, config_.sample_dt_s);
      if (t && *t < t_conflict) {
        t_conflict = *t;
        other = &h;
      }
    }
    if (!other) {
      // Resume conditions in terms of the other robot's progress.
      bool any = false;
      for (const Step& st : traj.steps()) {
        if (st.kind != StepKind::wait || st.pause_index < 0) continue;
        Pause& p = route.pauses[static_cast<size_t>(st.pause_index)];
        for (const Planned& h : higher) {
          if (h.task->id != p.yield_to) continue;
          p.until_other_arc_in = h.trajectory.arc_at(st.t_end_s());
          any = true;
        }
      }
      sched.route = route;
      sched.trajectory = any ? Trajectory::from_route(task.pose, route, task.limits, now_s) : traj;
      out.kind = Outcome::ok;
      event("plan", fmt("path %.1f in (shortest %.1f in), arrives at t=%.2f s", route.length_in(),
                        sched.shortest_path_in, traj.end_s()) +
                        (route.pauses.empty() ? "" : ", " + std::to_string(route.pauses.size()) + " pause(s)"));
      return out;
    }
    const std::string& other_id = other->task->id;
    const double buffer = sampling_buffer(traj, other->trajectory);
    const double sep = distance(traj.pose_at(t_conflict), other->trajectory.pose_at(t_conflict));
    const std::string why = fmt("predicted separation %.1f in < %.1f in at t=%.2f s", sep, thr, t_conflict);

    auto detour_around_parked_other = [&]() -> std::optional<Outcome> {
      const Point2 parked{other->trajectory.final_pose().x, other->trajectory.final_pose().y};
      if (distance(parked, goal) < thr + buffer)
        return fail(PathStatus::target_in_obstacle, "target " + point_text(goal) +
                                                        " is within the collision threshold of robot " + other_id +
                                                        "'s target " + point_text(parked));
      detoured.insert(other_id);
      avoid.push_back(disc_region(parked, thr + buffer, segments, "robot " + other_id + " (at its target)"));
      PathResult detour = planner_.plan(start, goal, avoid);
      if (!detour.ok()) {
        // No way around its parking spot: it has to arrive after we passed
        // (the planner re-plans with it waiting at its start, within budget).
        out.kind = Outcome::needs_delay;
        out.delay_robot = other_id;
        out.delay_s = std::max(config_.wait_step_s, traj.end_s() - now_s);
        out.schedule.failure = "no way to target " + point_text(goal) + " around robot " + other_id +
                               " parked at its target " + point_text(parked) + ": " + detour.reason;
        return out;
      }
      route.waypoints = detour.waypoints;
      route.pauses = base_pauses;
      sidestepped = false;
      event("replan",
            "detour around robot " + other_id + " parked at its target " + point_text(parked) + " (" + why + ")");
      return std::nullopt;
    };

    if (t_conflict >= other->trajectory.end_s() && !detoured.count(other_id)) {
      // The other robot is already parked at its target: waiting cannot help.
      // Going first (passing before it parks) keeps the shortest path; if
      // that was tried, detour around its parking spot.
      if (!swapped.count({task.id, other_id})) {
        out.kind = Outcome::needs_swap;
        out.delay_robot = other_id;
        return out;
      }
      if (auto failed = detour_around_parked_other()) return *failed;
      continue;
    }

    // Latest point before the conflict that is off the other's whole sweep:
    // waiting there is safe however long the other takes.
    const double clear = thr + buffer + kSweepSlack;
    std::vector<Point2> sweep = other->route.waypoints;
    sweep.insert(sweep.begin(), Point2{other->task->pose.x, other->task->pose.y});
    const double s_conflict = traj.arc_at(t_conflict);
    std::optional<double> pause_arc;
    for (double s = s_conflict;; s -= kPauseSearchStep) {
      const double ss = std::max(0.0, s);
      if (distance_to_polyline(route.point_at_arc(ss), sweep) >= clear) {
        pause_arc = ss;
        break;
      }
      if (ss <= 0.0) break;
    }
    // Without such a point, points on the sweep at growing distances before
    // the conflict: safe if the timing works out, which find_wait checks
    // against the other's whole trajectory.
    std::vector<double> candidates;
    if (pause_arc) {
      candidates.push_back(*pause_arc);
    } else {
      for (double back = 0.0; s_conflict - back > 0.0; back = back == 0.0 ? 2.0 : 2.0 * back)
        candidates.push_back(s_conflict - back);
      candidates.push_back(0.0);
    }
    bool paused = false;
    for (double at_arc : candidates) {
      if (const auto wait = find_wait(task, route, at_arc, *other, now_s)) {
        const Point2 at = route.point_at_arc(at_arc);
        route.pauses.push_back({at_arc, *wait, "yield to robot " + other_id + ": " + why, other_id, 0.0});
        event("pause", fmt("will stop at (%.1f, %.1f) for %.2f s to let ", at.x, at.y, *wait) + "robot " + other_id +
                           " pass (" + why + ")");
        paused = true;
        break;
      }
    }
    if (paused) continue;
    if (pause_arc && !detoured.count(other_id)) {
      if (auto failed = detour_around_parked_other()) return *failed;
      continue;
    }

    // Planning this robot first may let both keep their paths.
    if (reorder_first && !swapped.count({task.id, other_id})) {
      out.kind = Outcome::needs_swap;
      out.delay_robot = other_id;
      return out;
    }
    // Step aside: the nearest point off every higher-priority robot's sweep.
    std::optional<Point2> refuge;
    if (!sidestepped) {
      std::vector<ConvexRegion> sweeps = avoid;
      for (const Planned& h : higher) {
        Point2 prev{h.task->pose.x, h.task->pose.y};
        for (const Point2& w : h.route.waypoints) {
          sweeps.push_back(capsule_region(prev, w, clear, segments, "sweep of robot " + h.task->id));
          prev = w;
        }
      }
      // The way out is a straight line: it must not cross a parked robot or obstacle.
      auto way_out_clear = [&](const Point2& q) {
        for (const ConvexRegion& r : avoid)
          if (segment_crosses_interior(r, start, q)) return false;
        for (const ConvexRegion& r : planner_.static_regions())
          if (segment_crosses_interior(r, start, q)) return false;
        return distance(q, start) > kBoundaryEps;
      };
      // Candidates: the nearest points off the sweeps from the start and from
      // a few points ahead on the path; the one adding the least way wins.
      double best_cost = std::numeric_limits<double>::infinity();
      for (double ahead : {0.0, 4.0, 8.0, 16.0, 32.0}) {
        if (ahead > 0.0 && ahead > s_conflict) break;
        const auto q = planner_.nearest_free_point(route.point_at_arc(ahead), sweeps);
        if (!q || !way_out_clear(*q)) continue;
        const double cost = distance(start, *q) + distance(*q, goal);
        if (cost < best_cost - 1e-9) {
          best_cost = cost;
          refuge = q;
        }
      }
      if (refuge) {
        // Going on from the refuge, also keep clear of where the others park.
        std::vector<ConvexRegion> onward_avoid = avoid;
        for (const Planned& h : higher) {
          const Point2 parked{h.trajectory.final_pose().x, h.trajectory.final_pose().y};
          if (!detoured.count(h.task->id) && distance(parked, goal) >= thr + buffer)
            onward_avoid.push_back(
                disc_region(parked, thr + buffer, segments, "robot " + h.task->id + " (at its target)"));
        }
        PathResult onward = planner_.plan(*refuge, goal, onward_avoid);
        if (onward.ok()) {
          avoid = onward_avoid;
        } else {
          onward = planner_.plan(*refuge, goal, avoid);
        }
        if (onward.ok()) {
          Route aside;
          aside.waypoints = {start, *refuge};
          aside.waypoints.insert(aside.waypoints.end(), onward.waypoints.begin() + 1, onward.waypoints.end());
          aside.pauses = base_pauses;
          sidestepped = true;
          // Stepping aside only helps if it is done before anyone arrives.
          const Trajectory t_aside = Trajectory::from_route(task.pose, aside, task.limits, now_s);
          const double at_refuge = t_aside.time_at_arc(distance(start, *refuge));
          for (const Planned& h : higher) {
            if (first_conflict_time(t_aside, h.trajectory, now_s, at_refuge, thr, config_.sample_dt_s)) {
              out.kind = Outcome::needs_delay;
              out.delay_robot = h.task->id;
              out.delay_s = std::max(config_.wait_step_s, at_refuge - now_s);
              return out;
            }
          }
          route = aside;
          event("replan", "step aside to " + point_text(*refuge) + " to let robot " + other_id + " pass (" + why + ")");
          continue;
        }
      }
    }
    out.kind = Outcome::needs_delay;
    out.delay_robot = other_id;
    out.delay_s = 4.0 * config_.wait_step_s;
    return out;
  }
  return fail(PathStatus::unreachable, "no conflict-free schedule found after " +
                                           std::to_string(config_.max_rounds_per_robot) + " resolution rounds");
}

MultiRobotPlan MultiRobotPlanner::plan(const std::vector<RobotTask>& tasks, double now_s) const {
  std::set<std::string> ids;
  for (const RobotTask& t : tasks) {
    if (t.id.empty()) throw std::invalid_argument("robot task with an empty id");
    if (!ids.insert(t.id).second) throw std::invalid_argument("duplicate robot id '" + t.id + "' in plan request");
  }
  if (!config_.move_parked_robots_off_targets) return plan_tasks(tasks, now_s);

  // Parked robots sitting on a target get a move of their own to the nearest
  // spot off that robot's path and target; they go first.
  const double thr = config_.collision_threshold_in;
  const int segments = planner_.config().circle_segments;
  const double clear = thr + kSweepSlack + max_sampling_buffer_in(config_);
  std::vector<RobotTask> work = tasks;
  std::map<std::string, std::string> moved_for;
  std::vector<AgentEvent> events;
  int first_priority = 0;
  for (const RobotTask& t : tasks) first_priority = std::min(first_priority, t.priority);
  // Moves parked robot s off requester k's `path` (and target) to the nearest
  // free spot, planned first; false if there is no such spot.
  auto move_aside = [&](size_t s, size_t k, const std::vector<Point2>& path, const std::string& why) {
    std::vector<ConvexRegion> keep_off;
    for (size_t o = 0; o < work.size(); ++o) {
      if (o != s && o != k && !work[o].goal)
        keep_off.push_back(disc_region({work[o].pose.x, work[o].pose.y}, thr + 0.01, segments, "robot " + work[o].id));
    }
    for (size_t i = 1; i < path.size(); ++i)
      keep_off.push_back(capsule_region(path[i - 1], path[i], clear, segments, "path"));
    // Nor where another robot is going to park.
    for (size_t o = 0; o < work.size(); ++o) {
      if (o != s && work[o].goal)
        keep_off.push_back(disc_region(*work[o].goal, clear, segments, "target of robot " + work[o].id));
    }
    const auto spot = planner_.nearest_free_point({work[s].pose.x, work[s].pose.y}, keep_off);
    if (!spot) return false;
    work[s].goal = *spot;
    work[s].priority = first_priority - 1;
    moved_for[work[s].id] = tasks[k].id;
    events.push_back({now_s, work[s].id, "replan", why + ": moving it aside to " + point_text(*spot)});
    return true;
  };
  auto parked_discs = [&](size_t except_a, size_t except_b) {
    std::vector<ConvexRegion> discs;
    for (size_t o = 0; o < work.size(); ++o) {
      if (o != except_a && o != except_b && !work[o].goal)
        discs.push_back(disc_region({work[o].pose.x, work[o].pose.y}, thr + 0.01, segments, "robot " + work[o].id));
    }
    return discs;
  };
  for (size_t k = 0; k < work.size(); ++k) {
    if (!tasks[k].goal) continue;
    const Point2 start{tasks[k].pose.x, tasks[k].pose.y};
    const Point2 goal = *tasks[k].goal;
    for (size_t s = 0; s < work.size(); ++s) {
      if (work[s].goal || distance(Point2{work[s].pose.x, work[s].pose.y}, goal) >= thr) continue;
      const PathResult path = planner_.plan(start, goal, parked_discs(s, k));
      if (!path.ok()) continue;  // the requester fails on its own account
      move_aside(s, k, path.waypoints, "parked on robot " + tasks[k].id + "'s target");
    }
    // Parked robots that wall off the only way: the shortest path in the
    // static map decides which of them have to make room. The same once the
    // other moving robots have parked at their targets (the requester may
    // have to go after them): then the shortest path around those targets.
    PathResult open;
    if (planner_.plan(start, goal, parked_discs(k, k)).ok()) {
      std::vector<ConvexRegion> targets;
      for (size_t o = 0; o < work.size(); ++o) {
        if (o != k && work[o].goal)
          targets.push_back(disc_region(*work[o].goal, thr + 0.01, segments, "target of robot " + work[o].id));
      }
      std::vector<ConvexRegion> walls = parked_discs(k, k);
      walls.insert(walls.end(), targets.begin(), targets.end());
      if (planner_.plan(start, goal, walls).ok()) continue;
      open = planner_.plan(start, goal, targets);
      if (!open.ok()) continue;  // the targets alone wall it off: moving parked robots does not help
    } else {
      open = planner_.plan(start, goal);
      if (!open.ok()) continue;  // blocked by the static map: the requester fails with that reason
    }
    for (size_t s = 0; s < work.size(); ++s) {
      if (s == k || work[s].goal) continue;
      if (distance_to_polyline({work[s].pose.x, work[s].pose.y}, open.waypoints) >= thr) continue;
      move_aside(s, k, open.waypoints, "parked on robot " + tasks[k].id + "'s only way");
    }
  }
  MultiRobotPlan result = plan_tasks(work, now_s);
  for (RobotSchedule& r : result.robots) {
    if (auto m = moved_for.find(r.id); m != moved_for.end()) r.moved_aside_for = m->second;
  }
  result.events.insert(result.events.begin(), events.begin(), events.end());
  return result;
}

MultiRobotPlan MultiRobotPlanner::plan_tasks(const std::vector<RobotTask>& tasks, double now_s) const {
  // Two strategies for a robot that cannot wait its way past another: plan
  // it ahead of the other first (keeps paths short), or step aside at once
  // (robust in crowds); and several orders among robots of equal priority
  // (the greedy one by blocking score, then shuffles of it). All are
  // planned; the plan that fits more robots in wins, and on a tie the one
  // with less way beyond the shortest paths in the static map.
  std::vector<double> shortest(tasks.size(), 0.0);
  for (size_t i = 0; i < tasks.size(); ++i) {
    if (!tasks[i].goal) continue;
    const PathResult p = planner_.plan({tasks[i].pose.x, tasks[i].pose.y}, *tasks[i].goal);
    if (p.ok()) shortest[i] = p.length_in;
  }
  auto failures = [](const MultiRobotPlan& p) {
    int n = 0;
    for (const RobotSchedule& r : p.robots) n += r.moving && !r.ok;
    return n;
  };
  auto excess = [&](const MultiRobotPlan& p) {
    double e = 0.0;
    for (size_t i = 0; i < p.robots.size(); ++i)
      if (p.robots[i].moving && p.robots[i].ok) e += p.robots[i].route.length_in() - shortest[i];
    return e;
  };
  std::optional<MultiRobotPlan> best;
  int best_failures = 0;
  double best_excess = 0.0;
  std::vector<std::vector<size_t>> tried;
  for (int variant = 0; variant < config_.tie_orders; ++variant) {
    // A shuffle that changes nothing (no ties, one robot moving) would only
    // plan the same again.
    std::vector<size_t> order = planning_order(tasks, variant);
    if (std::find(tried.begin(), tried.end(), order) != tried.end()) continue;
    tried.push_back(order);
    for (bool reorder_first : {true, false}) {
      MultiRobotPlan p = plan_tasks(tasks, now_s, reorder_first, order);
      const int f = failures(p);
      const double e = excess(p);
      if (!best || f < best_failures || (f == best_failures && e < best_excess - 1e-6)) {
        best = std::move(p);
        best_failures = f;
        best_excess = e;
      }
    }
  }
  return std::move(*best);
}

std::vector<size_t> MultiRobotPlanner::planning_order(const std::vector<RobotTask>& tasks, int order_variant) const {
  const double thr = config_.collision_threshold_in;
  std::vector<size_t> order;
  for (size_t i = 0; i < tasks.size(); ++i)
    if (tasks[i].goal) order.push_back(i);
  // Blocking score: +1 per other robot whose straight route passes near my
  // target (I should park late), -1 per one passing near my start (I should leave early).
  std::vector<int> score(tasks.size(), 0);
  if (config_.order_by_blocking) {
    for (size_t a : order) {
      for (size_t b : order) {
        if (a == b) continue;
        const std::vector<Point2> route_b{{tasks[b].pose.x, tasks[b].pose.y}, *tasks[b].goal};
        if (distance_to_polyline(*tasks[a].goal, route_b) < thr) ++score[a];
        if (distance_to_polyline({tasks[a].pose.x, tasks[a].pose.y}, route_b) < thr) --score[a];
      }
    }
  }
  std::sort(order.begin(), order.end(), [&tasks, &score](size_t a, size_t b) {
    if (tasks[a].priority != tasks[b].priority) return tasks[a].priority < tasks[b].priority;
    if (score[a] != score[b]) return score[a] < score[b];
    return tasks[a].id < tasks[b].id;
  });
  if (order_variant > 0) {
    // A seeded shuffle of that order within each run of equal priority
    // (deterministic: the seed is the variant).
    std::mt19937 rng(static_cast<unsigned>(order_variant));
    for (size_t a = 0; a < order.size();) {
      size_t b = a;
      while (b < order.size() && tasks[order[b]].priority == tasks[order[a]].priority) ++b;
      std::shuffle(order.begin() + static_cast<long>(a), order.begin() + static_cast<long>(b), rng);
      a = b;
    }
  }
  return order;
}

MultiRobotPlan MultiRobotPlanner::plan_tasks(const std::vector<RobotTask>& tasks, double now_s, bool reorder_first,
                                             std::vector<size_t> order) const {
  const double thr = config_.collision_threshold_in;
  const int segments = planner_.config().circle_segments;
  std::map<std::string, std::string> failed;  // id -> reason (from earlier passes)
  std::map<std::string, PathStatus> failed_status;
  // Robots that could not be fitted in: they wait (as obstacles) until all
  // others have arrived, then go.
  std::set<std::string> deferred;
  std::vector<std::string> deferred_seq;  // the order they go in
  auto defer = [&](const std::string& id) {
    if (deferred.insert(id).second) deferred_seq.push_back(id);
  };

  const int max_restarts = config_.max_restarts_per_robot * static_cast<int>(order.size());

  // Each pass either succeeds or marks one more robot as failed (it then
  // stays put and becomes an obstacle), so this terminates.
  for (;;) {
    auto is_static = [&](const RobotTask& t) { return !t.goal || failed.count(t.id) || deferred.count(t.id); };
    std::vector<ConvexRegion> static_regions;
    for (const RobotTask& t : tasks) {
      if (!is_static(t)) continue;
      // A deferred robot moves later: the others are checked against it as
      // a moving robot then, with the sampling buffer; keep that much away.
      const bool moves_later = deferred.count(t.id) && !failed.count(t.id);
      static_regions.push_back(disc_region({t.pose.x, t.pose.y},
                                           thr + (moves_later ? max_sampling_buffer_in(config_) : 0.0) + 0.01, segments,
                                           "robot " + t.id));
    }
    bool new_failure = false;
    for (size_t k : order) {
      const RobotTask& t = tasks[k];
      if (failed.count(t.id)) continue;
      for (const RobotTask& s : tasks) {
        if (is_static(s) && s.id != t.id && distance(Point2{s.pose.x, s.pose.y}, *t.goal) < thr) {
          if (deferred.count(s.id) && !failed.count(s.id)) {
            // It leaves late, so arrive after it has left.
            if (!deferred.count(t.id)) {
              defer(t.id);
              new_failure = true;
              break;
            }
            continue;
          }
          failed[t.id] = "target " + point_text(*t.goal) + " is occupied by robot " + s.id + " (parked); move it first";
          failed_status[t.id] = PathStatus::target_in_obstacle;
          new_failure = true;
          break;
        }
      }
      if (new_failure) break;
    }
    if (new_failure) continue;

    std::map<std::string, double> delays;
    Swaps swapped;  // (robot, the one it was moved ahead of)
    std::vector<Planned> planned;
    std::vector<Outcome> outcomes;
    std::vector<size_t> planned_at;  // position in `order` of each planned robot
    int restarts = 0;
    for (size_t pos = 0; pos < order.size() && !new_failure;) {
      const size_t k = order[pos];
      const RobotTask& t = tasks[k];
      if (failed.count(t.id) || deferred.count(t.id)) {
        ++pos;
        continue;
      }
      Outcome o = schedule_one(t, planned, delays[t.id], kYieldReason, swapped, reorder_first, static_regions, now_s);
      if (restarts >= max_restarts) {
        // Out of re-plans: detour around parked robots instead of reordering.
        Swaps no_more = swapped;
        while (o.kind == Outcome::needs_swap && no_more.insert({t.id, o.delay_robot}).second)
          o = schedule_one(t, planned, delays[t.id], kYieldReason, no_more, reorder_first, static_regions, now_s);
      }
      const bool wants_help = o.kind == Outcome::needs_delay || o.kind == Outcome::needs_swap;
      if (wants_help && restarts < max_restarts) {
        ++restarts;
        const size_t other_pos = static_cast<size_t>(
            std::find_if(order.begin(), order.end(), [&](size_t i) { return tasks[i].id == o.delay_robot; }) -
            order.begin());
        // First let this robot plan before the one it cannot get around;
        // if that was tried already, make the other wait at its start.
        if (swapped.insert({t.id, o.delay_robot}).second) {
          std::rotate(order.begin() + static_cast<long>(other_pos), order.begin() + static_cast<long>(pos),
                      order.begin() + static_cast<long>(pos) + 1);
        } else {
          delays[o.delay_robot] += o.delay_s;
        }
        // Robots planned before the changed one keep their schedules.
        while (!planned_at.empty() && planned_at.back() >= other_pos) {
          planned_at.pop_back();
          planned.pop_back();
          outcomes.pop_back();
        }
        pos = other_pos;
        continue;
      }
      if (wants_help && !deferred.count(t.id)) {
        defer(t.id);
        new_failure = true;
        break;
      }
      if (o.kind != Outcome::ok) {
        failed[t.id] = o.kind == Outcome::failed || !o.schedule.failure.empty()
                           ? o.schedule.failure
                           : "no conflict-free schedule with robot " + o.delay_robot + " within the lookahead";
        failed_status[t.id] = o.kind == Outcome::failed ? o.schedule.path_status : PathStatus::unreachable;
        new_failure = true;
        break;
      }
      planned.push_back({&t, o.schedule.route, o.schedule.trajectory});
      outcomes.push_back(std::move(o));
      planned_at.push_back(pos);
      ++pos;
    }
    if (new_failure) continue;

    // Deferred robots go one after the other once everyone else has arrived.
    std::set<std::string> gone;  // deferred robots already scheduled: no longer at their start
    for (const std::string& id : deferred_seq) {
      const RobotTask& t = *std::find_if(tasks.begin(), tasks.end(), [&](const RobotTask& x) { return x.id == id; });
      if (failed.count(t.id)) continue;
      double others_done = now_s;
      Swaps no_reordering;
      for (const Planned& p : planned) {
        others_done = std::max(others_done, p.trajectory.end_s());
        no_reordering.insert({t.id, p.task->id});
      }
      std::vector<ConvexRegion> others_static;
      for (const ConvexRegion& r : static_regions) {
        bool moved = r.label == "robot " + t.id;
        for (const std::string& g : gone) moved = moved || r.label == "robot " + g;
        if (!moved) others_static.push_back(r);
      }
      Outcome o =
          schedule_one(t, planned, others_done - now_s + config_.wait_step_s,
                       "wait at start until the other robots have arrived", no_reordering, false, others_static, now_s);
      if (o.kind != Outcome::ok) {
        failed[t.id] = o.kind == Outcome::failed ? o.schedule.failure
                                                 : "no conflict-free schedule, not even after the others arrived";
        failed_status[t.id] = o.kind == Outcome::failed ? o.schedule.path_status : PathStatus::unreachable;
        new_failure = true;
        break;
      }
      o.events.push_back(
          {now_s, t.id, "pause", "deferred: no conflict-free way among the others, goes after they arrive"});
      gone.insert(t.id);
      planned.push_back({&t, o.schedule.route, o.schedule.trajectory});
      outcomes.push_back(std::move(o));
    }
    if (new_failure) continue;

    MultiRobotPlan result;
    for (const RobotTask& t : tasks) {
      RobotSchedule s;
      s.id = t.id;
      s.moving = t.goal.has_value();
      s.route.waypoints = {{t.pose.x, t.pose.y}};
      s.trajectory = Trajectory::stationary(t.pose, now_s);
      if (auto f = failed.find(t.id); f != failed.end()) {
        s.ok = false;
        s.failure = f->second;
        s.path_status = failed_status[t.id];
        result.events.push_back({now_s, t.id, "fault", "not moving: " + f->second});
      }
      result.robots.push_back(std::move(s));
    }
    for (Outcome& o : outcomes) {
      for (RobotSchedule& s : result.robots) {
        if (s.id == o.schedule.id) s = std::move(o.schedule);
      }
      result.events.insert(result.events.end(), o.events.begin(), o.events.end());
    }
    for (const auto& [id, d] : delays) {
      if (d > 0.0)
        result.events.push_back(
            {now_s, id, "pause", fmt("will wait %.2f s at its start so a lower-priority robot can step aside", d)});
    }
    result.min_separation_in = std::numeric_limits<double>::infinity();
    result.end_s = now_s;
    for (size_t i = 0; i < result.robots.size(); ++i) {
      result.end_s = std::max(result.end_s, result.robots[i].trajectory.end_s());
      for (size_t j = i + 1; j < result.robots.size(); ++j) {
        result.min_separation_in =
            std::min(result.min_separation_in, min_separation(result.robots[i].trajectory, result.robots[j].trajectory,
                                                              now_s, now_s + config_.lookahead_s, config_.sample_dt_s));
      }
    }
    return result;
  }
}

}  // namespace mint::agent::planning
