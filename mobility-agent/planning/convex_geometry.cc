#include "mobility-agent/planning/convex_geometry.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace mint::agent::planning {

double cross(const Point2& o, const Point2& a, const Point2& b) {
  return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
}

double signed_area(const Polygon& poly) {
  double twice = 0.0;
  for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    twice += poly[j].x * poly[i].y - poly[i].x * poly[j].y;
  }
  return 0.5 * twice;
}

Polygon convex_hull(std::vector<Point2> pts) {
  std::sort(pts.begin(), pts.end(),
            [](const Point2& a, const Point2& b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
  pts.erase(
      std::unique(pts.begin(), pts.end(), [](const Point2& a, const Point2& b) { return a.x == b.x && a.y == b.y; }),
      pts.end());
  if (pts.size() < 3) return pts;
  Polygon hull(2 * pts.size());
  size_t k = 0;
  for (size_t i = 0; i < pts.size(); ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0.0) --k;
    hull[k++] = pts[i];
  }
  for (size_t i = pts.size() - 1, lower = k + 1; i-- > 0;) {
    while (k >= lower && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0.0) --k;
    hull[k++] = pts[i];
  }
  hull.resize(k - 1);
  return hull;
}

Polygon disc_polygon(const Point2& center, double radius, int segments) {
  if (segments < 3) throw std::invalid_argument("disc approximation needs at least 3 segments");
  // Vertices at radius / cos(pi/n) put the edges' midpoints on the circle,
  // so the polygon contains the whole disc.
  const double circum = radius / std::cos(kPi / segments);
  Polygon poly;
  poly.reserve(static_cast<size_t>(segments));
  for (int i = 0; i < segments; ++i) {
    const double a = 2.0 * kPi * (i + 0.5) / segments;
    poly.push_back({center.x + circum * std::cos(a), center.y + circum * std::sin(a)});
  }
  return poly;
}

bool is_convex(const Polygon& poly) {
  if (poly.size() < 3) return false;
  int sign = 0;
  for (size_t i = 0; i < poly.size(); ++i) {
    const double c = cross(poly[i], poly[(i + 1) % poly.size()], poly[(i + 2) % poly.size()]);
    if (std::abs(c) < 1e-12) continue;
    const int s = c > 0 ? 1 : -1;
    if (sign != 0 && s != sign) return false;
    sign = s;
  }
  return sign != 0;
}

namespace {

bool proper_or_touching_intersection(const Point2& a, const Point2& b, const Point2& c, const Point2& d) {
  const double d1 = cross(c, d, a), d2 = cross(c, d, b), d3 = cross(a, b, c), d4 = cross(a, b, d);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0))) return true;
  auto on_segment = [](const Point2& p, const Point2& q, const Point2& r) {
    return std::min(p.x, q.x) <= r.x && r.x <= std::max(p.x, q.x) && std::min(p.y, q.y) <= r.y &&
           r.y <= std::max(p.y, q.y);
  };
  return (d1 == 0 && on_segment(c, d, a)) || (d2 == 0 && on_segment(c, d, b)) || (d3 == 0 && on_segment(a, b, c)) ||
         (d4 == 0 && on_segment(a, b, d));
}

bool point_in_triangle(const Point2& p, const Point2& a, const Point2& b, const Point2& c) {
  return cross(a, b, p) >= 0 && cross(b, c, p) >= 0 && cross(c, a, p) >= 0;
}

}  // namespace

bool is_simple(const Polygon& poly) {
  const size_t n = poly.size();
  if (n < 3) return false;
  for (size_t i = 0; i < n; ++i) {
    for (size_t j = i + 1; j < n; ++j) {
      const bool adjacent = j == i + 1 || (i == 0 && j == n - 1);
      if (adjacent) continue;
      if (proper_or_touching_intersection(poly[i], poly[(i + 1) % n], poly[j], poly[(j + 1) % n])) return false;
    }
  }
  return true;
}

std::vector<Polygon> triangulate(const Polygon& simple) {
  for (const Point2& p : simple) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) throw std::invalid_argument("polygon has a non-finite vertex");
  }
  if (simple.size() < 3) throw std::invalid_argument("polygon needs at least 3 vertices");
  if (std::abs(signed_area(simple)) < 1e-9) throw std::invalid_argument("polygon has zero area");
  if (!is_simple(simple)) throw std::invalid_argument("polygon is self-intersecting");
  Polygon ring = simple;
  if (signed_area(ring) < 0) std::reverse(ring.begin(), ring.end());
  std::vector<Polygon> triangles;
  while (ring.size() > 3) {
    bool clipped = false;
    for (size_t i = 0; i < ring.size() && !clipped; ++i) {
      const size_t n = ring.size();
      const Point2& prev = ring[(i + n - 1) % n];
      const Point2& cur = ring[i];
      const Point2& next = ring[(i + 1) % n];
      const double turn = cross(prev, cur, next);
      if (std::abs(turn) < 1e-12) {  // collinear vertex: drop it, no triangle lost
        ring.erase(ring.begin() + static_cast<long>(i));
        clipped = true;
        break;
      }
      if (turn < 0) continue;  // reflex vertex cannot be an ear
      bool contains_other = false;
      for (size_t j = 0; j < n && !contains_other; ++j) {
        if (j == i || j == (i + 1) % n || j == (i + n - 1) % n) continue;
        contains_other = point_in_triangle(ring[j], prev, cur, next);
      }
      if (contains_other) continue;
      triangles.push_back({prev, cur, next});
      ring.erase(ring.begin() + static_cast<long>(i));
      clipped = true;
    }
    if (!clipped) throw std::invalid_argument("polygon could not be triangulated (not simple?)");
  }
  if (std::abs(cross(ring[0], ring[1], ring[2])) > 1e-12) triangles.push_back(ring);
  return triangles;
}

ConvexRegion make_region(const Polygon& convex_ccw, const std::string& label) {
  ConvexRegion r;
  r.vertices = convex_ccw;
  r.label = label;
  r.box_min = {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  r.box_max = {-std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
  for (const Point2& p : convex_ccw) {
    r.box_min = {std::min(r.box_min.x, p.x), std::min(r.box_min.y, p.y)};
    r.box_max = {std::max(r.box_max.x, p.x), std::max(r.box_max.y, p.y)};
  }
  for (size_t i = 0; i < convex_ccw.size(); ++i)
    r.edge_length.push_back(distance(convex_ccw[i], convex_ccw[(i + 1) % convex_ccw.size()]));
  return r;
}

ConvexRegion inflate_convex(const Polygon& convex, double radius, int segments, const std::string& label) {
  const Polygon pen = disc_polygon({0.0, 0.0}, radius, segments);
  std::vector<Point2> sums;
  sums.reserve(convex.size() * pen.size());
  // The Minkowski sum of two convex polygons is the hull of pairwise vertex sums.
  for (const Point2& v : convex) {
    for (const Point2& w : pen) sums.push_back({v.x + w.x, v.y + w.y});
  }
  return make_region(convex_hull(std::move(sums)), label);
}

std::vector<ConvexRegion> inflate_polygon(const Polygon& simple, double radius, int segments,
                                          const std::string& label) {
  if (is_convex(simple) && is_simple(simple)) {
    for (const Point2& p : simple) {
      if (!std::isfinite(p.x) || !std::isfinite(p.y)) throw std::invalid_argument("polygon has a non-finite vertex");
    }
    return {inflate_convex(simple, radius, segments, label)};
  }
  std::vector<ConvexRegion> out;
  for (const Polygon& tri : triangulate(simple)) out.push_back(inflate_convex(tri, radius, segments, label));
  return out;
}

ConvexRegion disc_region(const Point2& center, double radius, int segments, const std::string& label) {
  return make_region(disc_polygon(center, radius, segments), label);
}

ConvexRegion capsule_region(const Point2& a, const Point2& b, double radius, int segments, const std::string& label) {
  Polygon pts = disc_polygon(a, radius, segments);
  const Polygon other = disc_polygon(b, radius, segments);
  pts.insert(pts.end(), other.begin(), other.end());
  return make_region(convex_hull(std::move(pts)), label);
}

bool strictly_inside(const ConvexRegion& region, const Point2& p) {
  if (p.x <= region.box_min.x || p.y <= region.box_min.y || p.x >= region.box_max.x || p.y >= region.box_max.y)
    return false;
  const Polygon& v = region.vertices;
  for (size_t i = 0; i < v.size(); ++i) {
    const Point2& a = v[i];
    const Point2& b = v[(i + 1) % v.size()];
    const double len = region.edge_length.size() == v.size() ? region.edge_length[i] : distance(a, b);
    // Signed distance to the left of edge a->b (inside for a CCW polygon).
    if (cross(a, b, p) / len <= kBoundaryEps) return false;
  }
  return true;
}

bool segment_crosses_interior(const ConvexRegion& region, const Point2& a, const Point2& b) {
  if (std::max(a.x, b.x) <= region.box_min.x || std::min(a.x, b.x) >= region.box_max.x ||
      std::max(a.y, b.y) <= region.box_min.y || std::min(a.y, b.y) >= region.box_max.y)
    return false;
  // Cyrus-Beck clipping against the polygon shrunk by kBoundaryEps.
  double t0 = 0.0, t1 = 1.0;
  const Polygon& v = region.vertices;
  const Point2 d{b.x - a.x, b.y - a.y};
  for (size_t i = 0; i < v.size(); ++i) {
    const Point2& p = v[i];
    const Point2& q = v[(i + 1) % v.size()];
    const double len = region.edge_length.size() == v.size() ? region.edge_length[i] : distance(p, q);
    // Inside means left_distance(x) > eps; left_distance is linear along the segment.
    const double at_a = cross(p, q, a) / len - kBoundaryEps;
    const double slope = ((q.x - p.x) * d.y - (q.y - p.y) * d.x) / len;
    if (std::abs(slope) < 1e-15) {
      if (at_a <= 0.0) return false;
      continue;
    }
    const double t = -at_a / slope;
    if (slope > 0) {
      t0 = std::max(t0, t);
    } else {
      t1 = std::min(t1, t);
    }
    if (t1 - t0 <= 1e-12) return false;
  }
  return t1 - t0 > 1e-12;
}

Point2 closest_point_on_segment(const Point2& p, const Point2& a, const Point2& b) {
  const double dx = b.x - a.x, dy = b.y - a.y;
  const double len2 = dx * dx + dy * dy;
  if (len2 <= 0.0) return a;
  const double t = std::clamp(((p.x - a.x) * dx + (p.y - a.y) * dy) / len2, 0.0, 1.0);
  return {a.x + t * dx, a.y + t * dy};
}

double distance_to_polyline(const Point2& p, const std::vector<Point2>& polyline) {
  if (polyline.empty()) return std::numeric_limits<double>::infinity();
  double best = distance(p, polyline.front());
  for (size_t i = 1; i < polyline.size(); ++i) {
    best = std::min(best, distance(p, closest_point_on_segment(p, polyline[i - 1], polyline[i])));
  }
  return best;
}

bool segment_intersection(const Point2& a, const Point2& b, const Point2& c, const Point2& d, Point2* out) {
  const double rx = b.x - a.x, ry = b.y - a.y, sx = d.x - c.x, sy = d.y - c.y;
  const double denom = rx * sy - ry * sx;
  if (std::abs(denom) < 1e-12) return false;
  const double t = ((c.x - a.x) * sy - (c.y - a.y) * sx) / denom;
  const double u = ((c.x - a.x) * ry - (c.y - a.y) * rx) / denom;
  if (t < 0.0 || t > 1.0 || u < 0.0 || u > 1.0) return false;
  *out = {a.x + t * rx, a.y + t * ry};
  return true;
}

}  // namespace mint::agent::planning
