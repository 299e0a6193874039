#include "ns2-mint/fit.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "mobility-agent/controller.hpp"

namespace mint::ns2 {
namespace {

std::string fmt(double v, int precision = 4) {
  std::ostringstream s;
  s << std::setprecision(precision) << v;
  return s.str();
}

double planner_margin_in() { return agent::ControllerConfig{}.margin_in; }

double max_radius_in(const agent::TestbedConfig& testbed) {
  double r = 0.0;
  for (const auto& robot : testbed.robots) r = std::max(r, robot.radius_in);
  return r > 0.0 ? r : agent::RobotConfig{}.radius_in;
}

double segment_distance(const Point2& p, const Point2& a, const Point2& b) {
  const double vx = b.x - a.x, vy = b.y - a.y;
  const double len2 = vx * vx + vy * vy;
  double t = len2 > 0 ? ((p.x - a.x) * vx + (p.y - a.y) * vy) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return std::hypot(p.x - (a.x + t * vx), p.y - (a.y + t * vy));
}

bool clear_of_obstacles(const agent::TestbedConfig& testbed, const Point2& p, double clearance_in) {
  for (const auto& poly : testbed.obstacles) {
    if (inside(poly, p)) return false;
    for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++)
      if (segment_distance(p, poly[j], poly[i]) < clearance_in) return false;
  }
  return true;
}

}  // namespace

ArenaRect reachable_rect(const agent::TestbedConfig& testbed) {
  const double edge = max_radius_in(testbed) + planner_margin_in();
  return {{edge, edge}, {testbed.width_in - edge, testbed.height_in - edge}};
}

agent::ScaleConfig fit_scale(const agent::TestbedConfig& testbed, const Point2& lo, const Point2& hi) {
  for (double v : {lo.x, lo.y, hi.x, hi.y})
    if (!std::isfinite(v)) throw std::invalid_argument("the field's corners must be finite numbers");
  const double w = hi.x - lo.x, h = hi.y - lo.y;
  if (w < 0 || h < 0 || (w == 0 && h == 0))
    throw std::invalid_argument("the field is empty: (" + fmt(lo.x) + ", " + fmt(lo.y) + ") to (" + fmt(hi.x) + ", " +
                                fmt(hi.y) + ") m");
  const ArenaRect reach = reachable_rect(testbed);
  if (reach.width() <= 0 || reach.height() <= 0)
    throw std::invalid_argument("the arena leaves no room for a robot's centre");
  agent::ScaleConfig scale;
  scale.sim_m_per_arena_in = std::max(w / reach.width(), h / reach.height());
  // sim = origin + arena * s: the field's centre sits on the reachable centre.
  const Point2 field_c{(lo.x + hi.x) / 2, (lo.y + hi.y) / 2};
  const Point2 reach_c{(reach.lo.x + reach.hi.x) / 2, (reach.lo.y + reach.hi.y) / 2};
  scale.origin_sim_m = {field_c.x - reach_c.x * scale.sim_m_per_arena_in,
                        field_c.y - reach_c.y * scale.sim_m_per_arena_in};
  return scale;
}

std::string describe_fit(const agent::ScaleConfig& scale, const Point2& lo, const Point2& hi, const ArenaRect& reach) {
  const double s = scale.sim_m_per_arena_in;
  const auto arena = [&](const Point2& p) {
    return Point2{(p.x - scale.origin_sim_m.x) / s, (p.y - scale.origin_sim_m.y) / s};
  };
  const Point2 a = arena(lo), b = arena(hi);
  return "field (" + fmt(lo.x) + ", " + fmt(lo.y) + ")-(" + fmt(hi.x) + ", " + fmt(hi.y) + ") m onto arena (" +
         fmt(a.x) + ", " + fmt(a.y) + ")-(" + fmt(b.x) + ", " + fmt(b.y) + ") in (reachable (" + fmt(reach.lo.x) +
         ", " + fmt(reach.lo.y) + ")-(" + fmt(reach.hi.x) + ", " + fmt(reach.hi.y) + ") in): " + fmt(s, 6) +
         " m per arena inch, origin (" + fmt(scale.origin_sim_m.x) + ", " + fmt(scale.origin_sim_m.y) + ") m";
}

double staging_separation_in() {
  const agent::ControllerConfig c;
  // The multi-robot planner keeps collision_threshold + margin between centres.
  return c.collision_threshold_in + 2.0 * c.margin_in;
}

std::vector<Placement> place_robots(const agent::TestbedConfig& testbed,
                                    const std::vector<std::pair<std::string, Point2>>& wanted,
                                    const std::vector<Point2>& others, double separation_in) {
  const ArenaRect reach = reachable_rect(testbed);
  const double clearance = max_radius_in(testbed) + planner_margin_in();
  std::vector<Point2> taken = others;
  const auto free_at = [&](const Point2& p) {
    if (p.x < reach.lo.x || p.x > reach.hi.x || p.y < reach.lo.y || p.y > reach.hi.y) return false;
    if (!clear_of_obstacles(testbed, p, clearance)) return false;
    for (const auto& q : taken)
      if (distance(p, q) < separation_in) return false;
    return true;
  };
  std::vector<Placement> out;
  const double step = 0.5;
  const double max_ring = std::hypot(testbed.width_in, testbed.height_in);
  for (const auto& [robot, want] : wanted) {
    // Nearest free point: the wanted one clamped into reach, then rings of
    // growing radius, each sampled every `step` inches of circumference.
    const Point2 start{std::clamp(want.x, reach.lo.x, reach.hi.x), std::clamp(want.y, reach.lo.y, reach.hi.y)};
    std::optional<Point2> found;
    for (double ring = 0.0; !found && ring <= max_ring; ring += step) {
      const int samples = ring == 0.0 ? 1 : static_cast<int>(std::ceil(2 * kPi * ring / step));
      double best = INFINITY;
      for (int k = 0; k < samples; ++k) {
        const double a = 2 * kPi * k / samples;
        const Point2 p{start.x + ring * std::cos(a), start.y + ring * std::sin(a)};
        if (free_at(p) && distance(p, want) < best) {
          best = distance(p, want);
          found = p;
        }
      }
    }
    if (!found) throw std::invalid_argument("no free place on the arena for robot " + robot);
    taken.push_back(*found);
    out.push_back({robot, want, *found});
  }
  return out;
}

Point2 nearest_reachable(const agent::TestbedConfig& testbed, const Point2& want_in) {
  // One robot placed with nobody else around: the staging search's rings.
  return place_robots(testbed, {{"the waypoint", want_in}}, {}, 0.0).front().placed_in;
}

}  // namespace mint::ns2
