#pragma once
// Helpers shared by the planner tests: clearance checks and a simple
// kinematic simulation that executes schedules through their commanded
// velocities (not through pose_at), so a schedule whose velocities and poses
// disagree fails the tests.
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "mint/geometry.hpp"
#include "mobility-agent/planning/convex_geometry.hpp"
#include "mobility-agent/planning/trajectory.hpp"

namespace mint::agent::planning::testing {

// Distance from p to a polygon (0 inside).
inline double distance_to_polygon(const Point2& p, const Polygon& poly) {
  if (inside(poly, p)) return 0.0;
  std::vector<Point2> ring = poly;
  ring.push_back(poly.front());
  return distance_to_polyline(p, ring);
}

// Smallest distance between the path (sampled every `step` in) and the polygon.
inline double path_clearance(const std::vector<Point2>& path, const Polygon& poly, double step = 0.1) {
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 1; i < path.size(); ++i) {
    const double len = distance(path[i - 1], path[i]);
    const int n = std::max(1, static_cast<int>(len / step));
    for (int k = 0; k <= n; ++k) {
      const double f = static_cast<double>(k) / n;
      const Point2 p{path[i - 1].x + f * (path[i].x - path[i - 1].x), path[i - 1].y + f * (path[i].y - path[i - 1].y)};
      best = std::min(best, distance_to_polygon(p, poly));
    }
  }
  return best;
}

inline double path_length(const std::vector<Point2>& path) {
  double len = 0.0;
  for (size_t i = 1; i < path.size(); ++i) len += distance(path[i - 1], path[i]);
  return len;
}

struct SimResult {
  std::vector<Pose2> final_poses;
  double min_separation = std::numeric_limits<double>::infinity();
  double min_wall_clearance = std::numeric_limits<double>::infinity();
  double max_pose_divergence = 0.0;  // simulated vs planned pose
};

// Integrates each robot as a unicycle driven by its schedule's commanded
// (v, omega), midpoint rule at dt, until t_end.
inline SimResult simulate(const std::vector<const Trajectory*>& plans, const std::vector<Pose2>& starts, double t0,
                          double t_end, double arena_w, double arena_h, double dt = 0.005) {
  SimResult r;
  std::vector<Pose2> pose = starts;
  for (double t = t0; t < t_end; t += dt) {
    for (size_t i = 0; i < pose.size(); ++i) {
      const Velocity v = plans[i]->command_at(t + 0.5 * dt);
      const double mid_theta = pose[i].theta + 0.5 * dt * v.omega_rad_s;
      pose[i].x += dt * v.v_in_s * std::cos(mid_theta);
      pose[i].y += dt * v.v_in_s * std::sin(mid_theta);
      pose[i].theta = wrap_angle(pose[i].theta + dt * v.omega_rad_s);
      const Pose2 planned = plans[i]->pose_at(t + dt);
      r.max_pose_divergence = std::max(r.max_pose_divergence, distance(pose[i], planned));
      r.min_wall_clearance =
          std::min({r.min_wall_clearance, pose[i].x, pose[i].y, arena_w - pose[i].x, arena_h - pose[i].y});
    }
    for (size_t i = 0; i < pose.size(); ++i)
      for (size_t j = i + 1; j < pose.size(); ++j)
        r.min_separation = std::min(r.min_separation, distance(pose[i], pose[j]));
  }
  r.final_poses = pose;
  return r;
}

}  // namespace mint::agent::planning::testing
