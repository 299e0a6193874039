#pragma once
// Shortest collision-free paths for one robot centre: a visibility graph over
// the vertices of the static obstacles inflated by robot radius + margin,
// inside the arena shrunk by the same clearance, searched with A*.
// Extra convex regions (parked robots, other robots' sweeps) can be added per
// query. A start that drifted slightly into an inflated region first leaves
// it by the shortest way (straight to the nearest free point).
#include <optional>
#include <string>
#include <vector>

#include "mint/geometry.hpp"
#include "mobility-agent/planning/convex_geometry.hpp"

namespace mint::agent::planning {

struct PlannerConfig {
  double robot_radius_in = 6.7;  // Roomba body radius
  double margin_in = 1.0;        // extra clearance to walls and obstacles
  int circle_segments = 16;      // polygon used for the disc in the Minkowski sum
};

struct Arena {
  double width_in = 144.0;
  double height_in = 120.0;
};

enum class PathStatus {
  ok,
  invalid_input,             // non-finite coordinates
  start_outside_arena,       // start beyond the arena walls
  start_in_obstacle,         // start inside an obstacle itself (not just its inflation)
  target_outside_arena,      // target beyond the arena walls
  target_too_close_to_wall,  // inside the arena but the robot does not fit there
  target_in_obstacle,        // inside an inflated obstacle / parked robot
  unreachable,               // free, but not connected to the start
};

const char* to_string(PathStatus status);

struct PathResult {
  PathStatus status = PathStatus::unreachable;
  std::string reason;             // user-facing: what was wrong and where
  std::vector<Point2> waypoints;  // start, ..., target (empty unless ok)
  double length_in = 0.0;
  bool escaped_start = false;  // first segment leaves an inflated region
  std::string blocking;        // label of the region involved in a failure
  bool ok() const { return status == PathStatus::ok; }
};

class PathPlanner {
 public:
  // Throws std::invalid_argument naming the obstacle if one is not a simple
  // polygon, or if the arena/config values are not positive.
  PathPlanner(Arena arena, const std::vector<Polygon>& obstacles, PlannerConfig config = {});

  PathResult plan(const Point2& start, const Point2& target, const std::vector<ConvexRegion>& extra_regions = {}) const;

  // Nearest point (to p) of the free space: inside the shrunk arena and
  // outside every static and extra region. nullopt if there is none.
  std::optional<Point2> nearest_free_point(const Point2& p, const std::vector<ConvexRegion>& extra_regions) const;
  bool is_free(const Point2& p, const std::vector<ConvexRegion>& extra_regions) const;
  // Whether p is inside the arena rectangle shrunk by the clearance.
  bool in_free_arena(const Point2& p) const;

  double clearance_in() const { return config_.robot_radius_in + config_.margin_in; }
  const PlannerConfig& config() const { return config_; }
  const Arena& arena() const { return arena_; }
  const std::vector<ConvexRegion>& static_regions() const { return regions_; }

 private:
  struct Node {
    Point2 p;
    int region = -1;  // index into the combined region list, -1 for start/target
    int vertex = -1;
  };
  // The steps of plan(): the refusals that need no search (bad coordinates,
  // a target the robot cannot stand on, a start inside an obstacle itself),
  // the visibility graph's nodes, and A* over it.
  std::optional<PathResult> check_endpoints(const Point2& start, const Point2& target,
                                            const std::vector<ConvexRegion>& extra) const;
  std::vector<Node> graph_nodes(const Point2& origin, const Point2& target,
                                const std::vector<const ConvexRegion*>& regions) const;
  // Appends the path node 0 -> node 1 to *path and its length to *length_in;
  // false if node 1 is not reachable.
  bool search(const std::vector<Node>& nodes, const std::vector<const ConvexRegion*>& regions,
              std::vector<Point2>* path, double* length_in) const;
  bool visible(const Point2& a, const Point2& b, const std::vector<const ConvexRegion*>& regions) const;
  static bool tangent_at(const Node& node, const Point2& other, const std::vector<const ConvexRegion*>& regions);

  Arena arena_;
  PlannerConfig config_;
  std::vector<Polygon> raw_obstacles_;
  std::vector<ConvexRegion> regions_;  // inflated static obstacles
};

}  // namespace mint::agent::planning
