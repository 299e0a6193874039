#include "ns2-mint/move_arguments.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "roomba/driver.hpp"
#include "roomba/robot_port.hpp"

namespace mint::ns2 {
namespace {

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

double distance_to_segment(const Point2& p, const Point2& a, const Point2& b) {
  const double vx = b.x - a.x, vy = b.y - a.y;
  const double len2 = vx * vx + vy * vy;
  double t = len2 > 0 ? ((p.x - a.x) * vx + (p.y - a.y) * vy) / len2 : 0.0;
  t = std::fmax(0.0, std::fmin(1.0, t));
  return std::hypot(p.x - (a.x + t * vx), p.y - (a.y + t * vy));
}

// Distance from p to a polygon's boundary, 0 if p is inside.
double clearance(const Polygon& poly, const Point2& p) {
  if (inside(poly, p)) return 0.0;
  double best = INFINITY;
  for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++)
    best = std::fmin(best, distance_to_segment(p, poly[j], poly[i]));
  return best;
}

}  // namespace

double min_drive_speed_mm_s(const agent::RobotConfig&) { return roomba::DriverConfig{}.min_speed_mm_s; }

double parse_number(const std::string& text, const std::string& what) {
  const char* begin = text.c_str();
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(begin, &end);
  while (end && (*end == ' ' || *end == '\t')) ++end;
  if (text.empty() || end == begin || *end != '\0')
    throw ArgumentError(what + " must be a number, not \"" + text + "\"");
  if (!std::isfinite(v) || errno == ERANGE)
    throw ArgumentError(what + " must be a finite number, not \"" + text + "\"");
  return v;
}

MoveTarget check_move(std::vector<std::string> args, const agent::TestbedConfig& testbed,
                      const agent::RobotConfig& robot, const CoordinateMap& map) {
  MoveTarget move;
  if (!args.empty() && args.back() == "-strict") {
    move.strict = true;
    args.pop_back();
  }
  if (args.size() != 2 && args.size() != 3)
    throw ArgumentError("wrong # args: should be \"mint-move x y ?speed? ?-strict?\"");
  const Point2 sim{parse_number(args[0], "x"), parse_number(args[1], "y")};
  move.target_in = map.to_arena(sim);

  const double r = robot.radius_in;
  const Point2 lo = map.to_sim({r, r});
  const Point2 hi = map.to_sim({testbed.width_in - r, testbed.height_in - r});
  const Point2& t = move.target_in;
  if (t.x < r || t.x > testbed.width_in - r)
    throw ArgumentError("x " + args[0] + " is outside the arena: robot " + robot.id + " can reach x in [" + fmt(lo.x) +
                        ", " + fmt(hi.x) + "] m");
  if (t.y < r || t.y > testbed.height_in - r)
    throw ArgumentError("y " + args[1] + " is outside the arena: robot " + robot.id + " can reach y in [" + fmt(lo.y) +
                        ", " + fmt(hi.y) + "] m");
  for (size_t i = 0; i < testbed.obstacles.size(); ++i) {
    const double c = clearance(testbed.obstacles[i], t);
    if (c == 0.0)
      throw ArgumentError("destination (" + args[0] + ", " + args[1] + ") is inside obstacle " + std::to_string(i) +
                          " of the testbed");
    if (c < r)
      throw ArgumentError("destination (" + args[0] + ", " + args[1] + ") is too close to obstacle " +
                          std::to_string(i) + ": robot " + robot.id + " (radius " + fmt(map.length_to_sim(r)) +
                          " m) would overlap it");
  }

  const double limit_m_s = map.speed_to_sim_m_s(robot.max_speed_mm_s);
  if (args.size() == 3) {
    const double speed = parse_number(args[2], "speed");
    if (speed <= 0.0) throw ArgumentError("speed must be positive, not " + args[2]);
    if (speed > limit_m_s * (1 + 1e-12))
      throw ArgumentError("speed " + args[2] + " m/s exceeds robot " + robot.id + "'s limit of " + fmt(limit_m_s) +
                          " m/s (" + fmt(robot.max_speed_mm_s) + " mm/s on the arena)");
    move.speed_mm_s = map.speed_to_arena_mm_s(speed);
    if (move.speed_mm_s < roomba::kMinDriveSpeedMmS)
      throw ArgumentError("speed " + args[2] + " m/s is below the slowest a Roomba drives, " +
                          fmt(map.speed_to_sim_m_s(roomba::kMinDriveSpeedMmS)) + " m/s (" +
                          fmt(roomba::kMinDriveSpeedMmS) + " mm/s on the arena): the move would never end");
  } else {
    move.speed_mm_s = std::fmin(testbed.default_speed_mm_s, robot.max_speed_mm_s);
  }
  return move;
}

}  // namespace mint::ns2
