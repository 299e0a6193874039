// The multi-robot planner's entry and the pairwise checks it is built on.
// The jobs of a plan live in their own files (see multi_robot_detail.hpp).
#include "mobility-agent/planning/multi_robot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <set>
#include <stdexcept>

#include "mobility-agent/planning/multi_robot_detail.hpp"

namespace mint::agent::planning {

namespace detail {

std::string fmt(const char* format, double a, double b, double c, double d) {
  char buf[200];
  std::snprintf(buf, sizeof buf, format, a, b, c, d);
  return buf;
}

std::string point_text(const Point2& p) { return fmt("(%.1f, %.1f)", p.x, p.y); }

double max_sampling_buffer_in(const MultiRobotConfig& c) { return 0.5 * c.sample_dt_s * 2.0 * (500.0 / kMmPerInch); }

}  // namespace detail

namespace {

// Centre distance; plain sqrt, as std::hypot is slow and these values are small.
double centre_distance(const Point2& a, const Point2& b) {
  const double dx = a.x - b.x, dy = a.y - b.y;
  return std::sqrt(dx * dx + dy * dy);
}

// The centre distance of two robots at times that never decrease. While
// neither moves (both waiting, turning or parked) it is the last one: no
// need to look the poses up again.
class PairDistance {
 public:
  PairDistance(const Trajectory& a, const Trajectory& b) : a_(a), b_(b) {}
  double at(double t) {
    if (t < fixed_until_) return d_;
    d_ = centre_distance(a_.position_at(t), b_.position_at(t));
    fixed_until_ = std::min(a_.fixed_until(), b_.fixed_until());
    return d_;
  }

 private:
  Trajectory::Cursor a_, b_;
  double d_ = 0.0;
  double fixed_until_ = -std::numeric_limits<double>::infinity();
};

}  // namespace

double bounds_distance(const Trajectory& a, const Trajectory& b) {
  const Trajectory::Bounds &p = a.bounds(), &q = b.bounds();
  const double gx = std::max({0.0, p.min_x - q.max_x, q.min_x - p.max_x});
  const double gy = std::max({0.0, p.min_y - q.max_y, q.min_y - p.max_y});
  return std::sqrt(gx * gx + gy * gy);
}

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
  if (max_search_work < 0) throw std::invalid_argument("multi-robot config max_search_work must be >= 0 (0: unbounded)");
  if (rescue_work_factor < 1) throw std::invalid_argument("multi-robot config rescue_work_factor must be >= 1");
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
  // Boxes that stay apart: no sample can come closer (the loop would find nothing).
  if (bounds_distance(a, b) > limit + kBoundsRounding) return std::nullopt;
  // After both robots have stopped for good nothing changes: one last sample.
  const double stop = std::min(t1, std::max(a.end_s(), b.end_s()) + dt);
  PairDistance distance_at(a, b);
  for (double t = t0;;) {
    const double tt = std::min(t, stop);
    const double d = distance_at.at(tt);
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
  PairDistance distance_at(a, b);
  for (double t = t0;;) {
    const double tt = std::min(t, stop);
    const double d = distance_at.at(tt);
    best = std::min(best, d);
    if (tt >= stop) break;
    // Skip what cannot get below the best so far (minus the sampling slack).
    const double slack = d - best + 0.5 * dt * closing;
    t = tt + std::max(dt, closing > 0.0 ? (slack - 0.5 * dt * closing) / closing : stop - tt);
  }
  return best;
}

MultiRobotPlanner::MultiRobotPlanner(const PathPlanner& planner, MultiRobotConfig config)
    : planner_(planner), config_(config) {
  config_.validate();
}

MultiRobotPlan MultiRobotPlanner::plan(const std::vector<RobotTask>& tasks, double now_s) const {
  std::set<std::string> ids;
  for (const RobotTask& t : tasks) {
    if (t.id.empty()) throw std::invalid_argument("robot task with an empty id");
    if (!ids.insert(t.id).second) throw std::invalid_argument("duplicate robot id '" + t.id + "' in plan request");
  }
  detail::WorkMeter work;
  const detail::PlanningContext ctx{planner_, config_, work};
  if (!config_.move_parked_robots_off_targets) {
    MultiRobotPlan result = detail::search_planning_orders(ctx, tasks, now_s);
    result.work.units = work.used();
    return result;
  }

  // Parked robots in the way get moves of their own; they go first.
  detail::ParkedRobotMoves moves = detail::move_parked_robots_aside(ctx, tasks, now_s);
  MultiRobotPlan result = detail::search_planning_orders(ctx, moves.tasks, now_s);
  for (RobotSchedule& r : result.robots) {
    if (auto m = moves.moved_for.find(r.id); m != moves.moved_for.end()) r.moved_aside_for = m->second;
  }
  result.events.insert(result.events.begin(), moves.events.begin(), moves.events.end());
  result.work.units = work.used();
  return result;
}

}  // namespace mint::agent::planning
