#pragma once
// Convex-polygon geometry for the planner: inflation (Minkowski sum with a
// disc, approximated from outside), decomposition of simple polygons into
// convex pieces, and the tolerant inside / segment tests the visibility graph
// needs. All polygons returned here are counter-clockwise.
#include <string>
#include <vector>

#include "mint/geometry.hpp"

namespace mint::agent::planning {

// A convex region the robot's CENTRE must not enter (already inflated).
struct ConvexRegion {
  Polygon vertices;                 // counter-clockwise, no repeated or collinear vertices
  std::string label;                // what it came from: "obstacle 2", "robot r1", ...
  Point2 box_min, box_max;          // bounding box, for quick rejection
  std::vector<double> edge_length;  // edge i runs from vertex i to i+1 (filled by make_region)
};

// Tolerance (inches) below which a point counts as on a boundary. Touching
// an inflated region is allowed: the inflation already contains the margin.
constexpr double kBoundaryEps = 1e-6;

double cross(const Point2& o, const Point2& a, const Point2& b);
double signed_area(const Polygon& poly);

// Convex hull (Andrew's monotone chain), counter-clockwise, collinear points dropped.
Polygon convex_hull(std::vector<Point2> points);

// Regular polygon whose inscribed circle is the disc: it contains the disc.
Polygon disc_polygon(const Point2& center, double radius, int segments);

// Splits a simple polygon (either orientation) into triangles by ear
// clipping. Throws std::invalid_argument if it is degenerate or self-intersecting.
std::vector<Polygon> triangulate(const Polygon& simple);

bool is_convex(const Polygon& poly);
bool is_simple(const Polygon& poly);

// Convex region containing (polygon ⊕ disc(radius)); the polygon must be convex.
ConvexRegion inflate_convex(const Polygon& convex, double radius, int segments, const std::string& label);

// Inflates any simple polygon: convex ones directly, others piece by piece
// (the union of the returned regions contains polygon ⊕ disc).
std::vector<ConvexRegion> inflate_polygon(const Polygon& simple, double radius, int segments, const std::string& label);

ConvexRegion disc_region(const Point2& center, double radius, int segments, const std::string& label);
// Region containing every point within `radius` of the segment a-b.
ConvexRegion capsule_region(const Point2& a, const Point2& b, double radius, int segments, const std::string& label);
// The only way to build a region: fills the bounding box and edge lengths.
ConvexRegion make_region(const Polygon& convex_ccw, const std::string& label);

// True if p is inside the region by more than kBoundaryEps.
bool strictly_inside(const ConvexRegion& region, const Point2& p);
// True if the segment a-b passes through the region's interior (shrunk by
// kBoundaryEps): grazing a vertex or running along an edge is allowed.
bool segment_crosses_interior(const ConvexRegion& region, const Point2& a, const Point2& b);

Point2 closest_point_on_segment(const Point2& p, const Point2& a, const Point2& b);
double distance_to_polyline(const Point2& p, const std::vector<Point2>& polyline);
// Intersection point of segments a-b and c-d, if they cross (not parallel).
bool segment_intersection(const Point2& a, const Point2& b, const Point2& c, const Point2& d, Point2* out);

}  // namespace mint::agent::planning
