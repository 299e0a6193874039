#include "mobility-agent/planning/path_planner.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <queue>
#include <stdexcept>

namespace mint::agent::planning {

const char* to_string(PathStatus status) {
  switch (status) {
    case PathStatus::ok:
      return "ok";
    case PathStatus::invalid_input:
      return "invalid input";
    case PathStatus::start_outside_arena:
      return "start outside arena";
    case PathStatus::start_in_obstacle:
      return "start inside obstacle";
    case PathStatus::target_outside_arena:
      return "target outside arena";
    case PathStatus::target_too_close_to_wall:
      return "target too close to the arena wall";
    case PathStatus::target_in_obstacle:
      return "target inside obstacle";
    case PathStatus::unreachable:
      return "target unreachable";
  }
  return "unknown";
}

namespace {

std::string fmt_point(const Point2& p) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "(%.2f, %.2f)", p.x, p.y);
  return buf;
}

bool finite(const Point2& p) { return std::isfinite(p.x) && std::isfinite(p.y); }

PathResult failure(PathStatus status, std::string reason, std::string blocking = {}) {
  PathResult r;
  r.status = status;
  r.reason = std::move(reason);
  r.blocking = std::move(blocking);
  return r;
}

}  // namespace

PathPlanner::PathPlanner(Arena arena, const std::vector<Polygon>& obstacles, PlannerConfig config)
    : arena_(arena), config_(config), raw_obstacles_(obstacles) {
  if (!(arena_.width_in > 0.0) || !(arena_.height_in > 0.0))
    throw std::invalid_argument("arena width and height must be positive");
  if (!(config_.robot_radius_in > 0.0) || !(config_.margin_in >= 0.0))
    throw std::invalid_argument("robot radius must be positive and margin non-negative");
  if (config_.circle_segments < 6) throw std::invalid_argument("circle_segments must be at least 6");
  if (2.0 * clearance_in() >= std::min(arena_.width_in, arena_.height_in))
    throw std::invalid_argument("arena too small for the robot radius plus margin");
  for (size_t i = 0; i < obstacles.size(); ++i) {
    const std::string label = "obstacle " + std::to_string(i);
    try {
      for (ConvexRegion& r : inflate_polygon(obstacles[i], clearance_in(), config_.circle_segments, label))
        regions_.push_back(std::move(r));
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(label + ": " + e.what());
    }
  }
}

bool PathPlanner::in_free_arena(const Point2& p) const {
  const double c = clearance_in() - kBoundaryEps;
  return p.x >= c && p.y >= c && p.x <= arena_.width_in - c && p.y <= arena_.height_in - c;
}

bool PathPlanner::is_free(const Point2& p, const std::vector<ConvexRegion>& extra) const {
  if (!in_free_arena(p)) return false;
  for (const ConvexRegion& r : regions_)
    if (strictly_inside(r, p)) return false;
  for (const ConvexRegion& r : extra)
    if (strictly_inside(r, p)) return false;
  return true;
}

std::optional<Point2> PathPlanner::nearest_free_point(const Point2& p, const std::vector<ConvexRegion>& extra) const {
  if (!finite(p)) return std::nullopt;
  if (is_free(p, extra)) return p;
  // The nearest point of the free space lies on its boundary: the projection
  // of p onto an edge, or a corner where two edges cross, or a vertex.
  const double c = clearance_in();
  const Point2 lo{c, c}, hi{arena_.width_in - c, arena_.height_in - c};
  std::vector<std::pair<Point2, Point2>> edges = {
      {lo, {hi.x, lo.y}}, {{hi.x, lo.y}, hi}, {hi, {lo.x, hi.y}}, {{lo.x, hi.y}, lo}};
  auto add_region = [&edges](const ConvexRegion& r) {
    for (size_t i = 0; i < r.vertices.size(); ++i)
      edges.push_back({r.vertices[i], r.vertices[(i + 1) % r.vertices.size()]});
  };
  for (const ConvexRegion& r : regions_) add_region(r);
  for (const ConvexRegion& r : extra) add_region(r);

  std::optional<Point2> best;
  double best_d = std::numeric_limits<double>::infinity();
  auto consider = [&](const Point2& q) {
    const double d = distance(p, q);
    if (d < best_d && is_free(q, extra)) {
      best_d = d;
      best = q;
    }
  };
  for (const auto& [a, b] : edges) {
    consider(closest_point_on_segment(p, a, b));
    consider(a);
  }
  // Corners: only edges that come closer than the best candidate matter.
  std::vector<size_t> near;
  for (size_t i = 0; i < edges.size(); ++i) {
    if (distance(p, closest_point_on_segment(p, edges[i].first, edges[i].second)) < best_d) near.push_back(i);
  }
  for (size_t i = 0; i < near.size(); ++i) {
    for (size_t j = i + 1; j < near.size(); ++j) {
      Point2 x;
      const auto& e1 = edges[near[i]];
      const auto& e2 = edges[near[j]];
      if (segment_intersection(e1.first, e1.second, e2.first, e2.second, &x)) consider(x);
    }
  }
  return best;
}

bool PathPlanner::visible(const Point2& a, const Point2& b, const std::vector<const ConvexRegion*>& regions) const {
  for (const ConvexRegion* r : regions)
    if (segment_crosses_interior(*r, a, b)) return false;
  return true;
}

bool PathPlanner::tangent_at(const Node& node, const Point2& other, const std::vector<const ConvexRegion*>& regions) {
  if (node.region < 0) return true;
  // A shortest path only bends at a convex vertex it wraps around: the line
  // towards `other` must leave both neighbouring vertices on one side.
  const Polygon& v = regions[static_cast<size_t>(node.region)]->vertices;
  const size_t n = v.size();
  const size_t i = static_cast<size_t>(node.vertex);
  const double s1 = cross(other, node.p, v[(i + n - 1) % n]);
  const double s2 = cross(other, node.p, v[(i + 1) % n]);
  return s1 * s2 >= -1e-12;
}

std::optional<PathResult> PathPlanner::check_endpoints(const Point2& start, const Point2& target,
                                                       const std::vector<ConvexRegion>& extra) const {
  if (!finite(start)) return failure(PathStatus::invalid_input, "start position is not a finite number");
  if (!finite(target)) return failure(PathStatus::invalid_input, "target position is not a finite number");
  auto in_arena = [this](const Point2& p) {
    return p.x >= 0.0 && p.y >= 0.0 && p.x <= arena_.width_in && p.y <= arena_.height_in;
  };
  char size_text[96];
  std::snprintf(size_text, sizeof size_text, "the arena (0..%.1f x 0..%.1f in)", arena_.width_in, arena_.height_in);
  if (!in_arena(target))
    return failure(PathStatus::target_outside_arena, "target " + fmt_point(target) + " is outside " + size_text);
  if (!in_free_arena(target)) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "target %s is closer than %.2f in (robot radius + margin) to the arena wall",
                  fmt_point(target).c_str(), clearance_in());
    return failure(PathStatus::target_too_close_to_wall, buf);
  }
  for (const auto* list : {&regions_, &extra}) {
    for (const ConvexRegion& r : *list) {
      if (strictly_inside(r, target))
        return failure(PathStatus::target_in_obstacle,
                       "target " + fmt_point(target) + " is inside " + r.label + " (inflated by robot radius + margin)",
                       r.label);
    }
  }
  if (!in_arena(start))
    return failure(PathStatus::start_outside_arena, "start " + fmt_point(start) + " is outside " + size_text);
  for (size_t i = 0; i < raw_obstacles_.size(); ++i) {
    if (inside(raw_obstacles_[i], start))
      return failure(PathStatus::start_in_obstacle,
                     "start " + fmt_point(start) + " is inside obstacle " + std::to_string(i) + " itself");
  }
  return std::nullopt;
}

std::vector<PathPlanner::Node> PathPlanner::graph_nodes(const Point2& origin, const Point2& target,
                                                        const std::vector<const ConvexRegion*>& regions) const {
  // Start and target first (indices 0 and 1), then every region vertex the
  // robot can stand on: inside the shrunk arena and not buried in another region.
  std::vector<Node> nodes{{origin, -1, -1}, {target, -1, -1}};
  for (size_t ri = 0; ri < regions.size(); ++ri) {
    const Polygon& v = regions[ri]->vertices;
    for (size_t vi = 0; vi < v.size(); ++vi) {
      if (!in_free_arena(v[vi])) continue;
      bool buried = false;
      for (size_t rj = 0; rj < regions.size() && !buried; ++rj)
        buried = rj != ri && strictly_inside(*regions[rj], v[vi]);
      if (!buried) nodes.push_back({v[vi], static_cast<int>(ri), static_cast<int>(vi)});
    }
  }
  return nodes;
}

bool PathPlanner::search(const std::vector<Node>& nodes, const std::vector<const ConvexRegion*>& regions,
                         std::vector<Point2>* path, double* length_in) const {
  // A* from node 0 to node 1 with the straight-line distance as heuristic;
  // edges tested lazily.
  const Point2& target = nodes[1].p;
  const size_t n = nodes.size();
  std::vector<double> g(n, std::numeric_limits<double>::infinity());
  std::vector<int> parent(n, -1);
  std::vector<char> closed(n, 0);
  using Entry = std::pair<double, size_t>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> open;
  g[0] = 0.0;
  open.push({distance(nodes[0].p, target), 0});
  while (!open.empty()) {
    const size_t u = open.top().second;
    open.pop();
    if (closed[u]) continue;
    closed[u] = 1;
    if (u == 1) break;
    for (size_t v = 1; v < n; ++v) {
      if (closed[v]) continue;
      const double cand = g[u] + distance(nodes[u].p, nodes[v].p);
      if (cand >= g[v]) continue;
      if (!tangent_at(nodes[u], nodes[v].p, regions) || !tangent_at(nodes[v], nodes[u].p, regions)) continue;
      if (!visible(nodes[u].p, nodes[v].p, regions)) continue;
      g[v] = cand;
      parent[v] = static_cast<int>(u);
      open.push({cand + distance(nodes[v].p, target), v});
    }
  }
  if (!closed[1]) return false;
  std::vector<Point2> rev;
  for (int i = 1; i >= 0; i = parent[static_cast<size_t>(i)]) rev.push_back(nodes[static_cast<size_t>(i)].p);
  path->insert(path->end(), rev.rbegin(), rev.rend());
  *length_in += g[1];
  return true;
}

PathResult PathPlanner::plan(const Point2& start, const Point2& target, const std::vector<ConvexRegion>& extra) const {
  if (std::optional<PathResult> refused = check_endpoints(start, target, extra)) return *refused;

  PathResult result;
  result.status = PathStatus::ok;
  Point2 origin = start;
  if (!is_free(start, extra)) {
    const std::optional<Point2> exit = nearest_free_point(start, extra);
    if (!exit) return failure(PathStatus::unreachable, "no free space to leave the start " + fmt_point(start) + " to");
    result.waypoints.push_back(start);
    result.length_in += distance(start, *exit);
    result.escaped_start = true;
    origin = *exit;
  }

  std::vector<const ConvexRegion*> regions;
  for (const ConvexRegion& r : regions_) regions.push_back(&r);
  for (const ConvexRegion& r : extra) regions.push_back(&r);

  if (!search(graph_nodes(origin, target, regions), regions, &result.waypoints, &result.length_in)) {
    return failure(PathStatus::unreachable, "target " + fmt_point(target) + " is unreachable from " + fmt_point(start) +
                                                ": obstacles or the arena wall separate them");
  }
  return result;
}

}  // namespace mint::agent::planning
