#pragma once
// Arena geometry shared by all modules. Arena frame: inches, x to the right,
// y up (counter-clockwise headings), origin at the arena's lower-left corner.
#include <cmath>
#include <vector>

namespace mint {

constexpr double kPi = 3.14159265358979323846;
constexpr double kMmPerInch = 25.4;

struct Point2 {
  double x = 0.0;
  double y = 0.0;
};

struct Pose2 {
  double x = 0.0;      // inches
  double y = 0.0;      // inches
  double theta = 0.0;  // radians, CCW from +x
};

inline double distance(const Point2& a, const Point2& b) { return std::hypot(a.x - b.x, a.y - b.y); }
inline double distance(const Pose2& a, const Pose2& b) { return std::hypot(a.x - b.x, a.y - b.y); }

// Wraps an angle to (-pi, pi].
inline double wrap_angle(double a) {
  a = std::fmod(a + kPi, 2.0 * kPi);
  if (a <= 0.0) a += 2.0 * kPi;
  return a - kPi;
}

using Polygon = std::vector<Point2>;

// Even-odd rule point-in-polygon test (boundary counts as inside for
// obstacles, which is the safe side).
inline bool inside(const Polygon& poly, const Point2& p) {
  bool in = false;
  for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const Point2& a = poly[i];
    const Point2& b = poly[j];
    if ((a.y > p.y) != (b.y > p.y)) {
      const double x_cross = a.x + (p.y - a.y) * (b.x - a.x) / (b.y - a.y);
      if (p.x <= x_cross) in = !in;
    }
  }
  return in;
}

}  // namespace mint
