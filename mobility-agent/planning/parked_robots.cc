// The parked-robot pre-pass. A parked robot ON a requester's target, or
// near the only way to it, gets a move of its own to the nearest free spot
// off that way and off every target, planned first (the lowest priority
// number). The way that decides is the requester's shortest path around the
// other parked robots; if even that is walled off, the shortest path in the
// static map; and if the way is open now but closed once the other moving
// robots have parked at their targets, the shortest path around those
// targets (the requester may have to go after them). A robot that cannot
// drive (RobotTask::movable false) is never moved: it stays an obstacle.
#include <algorithm>

#include "mobility-agent/planning/multi_robot_detail.hpp"

namespace mint::agent::planning::detail {

namespace {

class ParkedRobotMover {
 public:
  ParkedRobotMover(const PlanningContext& ctx, const std::vector<RobotTask>& tasks, double now_s)
      : ctx_(ctx),
        tasks_(tasks),
        now_s_(now_s),
        thr_(ctx.config.collision_threshold_in),
        segments_(ctx.planner.config().circle_segments),
        clear_(thr_ + kSweepSlack + max_sampling_buffer_in(ctx.config)) {
    out_.tasks = tasks;
    for (const RobotTask& t : tasks) first_priority_ = std::min(first_priority_, t.priority);
  }

  ParkedRobotMoves run() {
    for (size_t k = 0; k < tasks_.size(); ++k) {
      if (!tasks_[k].goal) continue;
      clear_target(k);
      clear_only_way(k);
    }
    return std::move(out_);
  }

 private:
  std::vector<RobotTask>& work() { return out_.tasks; }
  Point2 start_of(size_t k) const { return {tasks_[k].pose.x, tasks_[k].pose.y}; }
  Point2 parked_at(size_t s) const { return {out_.tasks[s].pose.x, out_.tasks[s].pose.y}; }

  // Discs of the robots still parked, but for two.
  std::vector<ConvexRegion> parked_discs(size_t except_a, size_t except_b) const {
    std::vector<ConvexRegion> discs;
    for (size_t o = 0; o < out_.tasks.size(); ++o) {
      if (o != except_a && o != except_b && !out_.tasks[o].goal)
        discs.push_back(disc_region(parked_at(o), thr_ + 0.01, segments_, "robot " + out_.tasks[o].id));
    }
    return discs;
  }
  // Discs round the targets of the moving robots but k.
  std::vector<ConvexRegion> other_targets(size_t k, double radius) const {
    std::vector<ConvexRegion> discs;
    for (size_t o = 0; o < out_.tasks.size(); ++o) {
      if (o != k && out_.tasks[o].goal)
        discs.push_back(disc_region(*out_.tasks[o].goal, radius, segments_, "target of robot " + out_.tasks[o].id));
    }
    return discs;
  }

  void clear_target(size_t k);
  void clear_only_way(size_t k);
  bool move_aside(size_t s, size_t k, const std::vector<Point2>& path, const std::string& why);

  const PlanningContext& ctx_;
  const std::vector<RobotTask>& tasks_;
  const double now_s_;
  const double thr_;
  const int segments_;
  const double clear_;  // distance kept from the requester's path and the targets
  int first_priority_ = 0;
  ParkedRobotMoves out_;
};

// Moves parked robot s off requester k's `path` (and target) to the nearest
// free spot, planned first; false if there is no such spot.
bool ParkedRobotMover::move_aside(size_t s, size_t k, const std::vector<Point2>& path, const std::string& why) {
  std::vector<ConvexRegion> keep_off;
  for (size_t o = 0; o < work().size(); ++o) {
    if (o != s && o != k && !work()[o].goal)
      keep_off.push_back(disc_region(parked_at(o), thr_ + 0.01, segments_, "robot " + work()[o].id));
  }
  for (size_t i = 1; i < path.size(); ++i)
    keep_off.push_back(capsule_region(path[i - 1], path[i], clear_, segments_, "path"));
  // Nor where another robot is going to park.
  for (size_t o = 0; o < work().size(); ++o) {
    if (o != s && work()[o].goal)
      keep_off.push_back(disc_region(*work()[o].goal, clear_, segments_, "target of robot " + work()[o].id));
  }
  const auto spot = ctx_.planner.nearest_free_point(parked_at(s), keep_off);
  if (!spot) return false;
  work()[s].goal = *spot;
  work()[s].priority = first_priority_ - 1;
  out_.moved_for[work()[s].id] = tasks_[k].id;
  out_.events.push_back({now_s_, work()[s].id, EventKind::Replan, why + ": moving it aside to " + point_text(*spot)});
  return true;
}

// Parked robots on requester k's target.
void ParkedRobotMover::clear_target(size_t k) {
  const Point2 goal = *tasks_[k].goal;
  for (size_t s = 0; s < work().size(); ++s) {
    if (work()[s].goal || !work()[s].movable || distance(parked_at(s), goal) >= thr_) continue;
    const PathResult path = ctx_.plan_path(start_of(k), goal, parked_discs(s, k));
    if (!path.ok()) continue;  // the requester fails on its own account
    move_aside(s, k, path.waypoints, "parked on robot " + tasks_[k].id + "'s target");
  }
}

// Parked robots that wall off requester k's only way.
void ParkedRobotMover::clear_only_way(size_t k) {
  const Point2 start = start_of(k);
  const Point2 goal = *tasks_[k].goal;
  PathResult open;
  if (ctx_.plan_path(start, goal, parked_discs(k, k)).ok()) {
    const std::vector<ConvexRegion> targets = other_targets(k, thr_ + 0.01);
    std::vector<ConvexRegion> walls = parked_discs(k, k);
    walls.insert(walls.end(), targets.begin(), targets.end());
    if (ctx_.plan_path(start, goal, walls).ok()) return;
    open = ctx_.plan_path(start, goal, targets);
    if (!open.ok()) return;  // the targets alone wall it off: moving parked robots does not help
  } else {
    open = ctx_.plan_path(start, goal);
    if (!open.ok()) return;  // blocked by the static map: the requester fails with that reason
  }
  for (size_t s = 0; s < work().size(); ++s) {
    if (s == k || work()[s].goal || !work()[s].movable) continue;
    if (distance_to_polyline(parked_at(s), open.waypoints) >= thr_) continue;
    move_aside(s, k, open.waypoints, "parked on robot " + tasks_[k].id + "'s only way");
  }
}

}  // namespace

ParkedRobotMoves move_parked_robots_aside(const PlanningContext& ctx, const std::vector<RobotTask>& tasks,
                                          double now_s) {
  return ParkedRobotMover(ctx, tasks, now_s).run();
}

}  // namespace mint::agent::planning::detail
