#pragma once
// Fitting a scenario's field onto the arena (mint-replay -fit, the testbed
// file's scale: {fit_field_m: [W, H]}) and staging robots at a scenario's
// initial positions. A scenario written for a 1150 m x 950 m field uses it
// to its edges and starts nodes a few metres apart; a robot's centre
// reaches only the arena less its radius and margin, and two robots need a
// diameter and more between them.
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "mint/geometry.hpp"
#include "testbed/testbed_config.hpp"

namespace mint::ns2 {

// Where every robot's centre may go: the arena less the largest robot
// radius and the planner's margin, in arena inches.
struct ArenaRect {
  Point2 lo, hi;
  double width() const { return hi.x - lo.x; }
  double height() const { return hi.y - lo.y; }
};
ArenaRect reachable_rect(const agent::TestbedConfig& testbed);

// One scale for both axes (the larger of the two ratios, so the whole field
// fits) and the origin that centres the field on the reachable rectangle.
// field_lo/field_hi: the field in simulation metres (setdest: 0,0 and its
// max x/max y). Throws std::invalid_argument for an empty or non-finite field.
agent::ScaleConfig fit_scale(const agent::TestbedConfig& testbed, const Point2& field_lo_m, const Point2& field_hi_m);

// A human-readable summary of a fit, for the terminal.
std::string describe_fit(const agent::ScaleConfig& scale, const Point2& field_lo_m, const Point2& field_hi_m,
                         const ArenaRect& reach);

// Robots placed at or as near as possible to the wanted arena positions:
// inside the reachable rectangle, clear of obstacles by radius + margin, and
// `separation_in` from every robot placed before (in the given order) and
// from the robots that are not being placed (`others`). Searches rings
// around the wanted point; throws std::invalid_argument when nothing is
// free within the arena.
struct Placement {
  std::string robot;
  Point2 wanted_in, placed_in;
  double moved_in() const { return distance(wanted_in, placed_in); }
};
std::vector<Placement> place_robots(const agent::TestbedConfig& testbed,
                                    const std::vector<std::pair<std::string, Point2>>& wanted,
                                    const std::vector<Point2>& others, double separation_in);

// The point nearest `want_in` where a robot's centre may stand: inside the
// reachable rectangle and clear of every obstacle by radius + margin (what
// a fitted replay drives to when the file's waypoint maps into an obstacle).
// `want_in` itself when it is such a point. Throws std::invalid_argument
// when the arena has no such point.
Point2 nearest_reachable(const agent::TestbedConfig& testbed, const Point2& want_in);

// The planner's minimum centre distance plus a little: where staged robots
// may stand without their first moves being refused.
double staging_separation_in();

}  // namespace mint::ns2
