#include "mobility-agent/planning/safety_filter.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace mint::agent::planning {

void SafetyFilterConfig::validate() const {
  auto positive = [](double v, const char* name) {
    if (!(v > 0.0) || !std::isfinite(v))
      throw std::invalid_argument(std::string("safety filter ") + name + " must be a positive number");
  };
  positive(min_separation_in, "min_separation_in");
  positive(arena.width_in, "arena width");
  positive(arena.height_in, "arena height");
  positive(dt_s, "dt_s");
  positive(kappa, "kappa");
  positive(lookahead_in, "lookahead_in");
  positive(max_speed_in_s, "max_speed_in_s");
  positive(max_turn_rate_rad_s, "max_turn_rate_rad_s");
  positive(tolerance, "tolerance");
  if (kappa > 1.0) throw std::invalid_argument("safety filter kappa must be at most 1");
  if (!(latency_s >= 0.0) || !std::isfinite(latency_s))
    throw std::invalid_argument("safety filter latency_s must be >= 0");
  if (!(wall_clearance_in >= 0.0)) throw std::invalid_argument("safety filter wall_clearance_in must be >= 0");
  if (max_sweeps < 1) throw std::invalid_argument("safety filter max_sweeps must be >= 1");
}

struct SafetyFilter::Solution {
  Eigen::VectorXd u;
  bool feasible = false;
  int sweeps = 0;
};

SafetyFilter::SafetyFilter(SafetyFilterConfig config) : config_(config) { config_.validate(); }

namespace {

// A row of G touches the (x, y) velocity of one robot or of two (a pair's
// separation); the rest of the row is zero, so it is kept as those
// coefficients only: a sweep costs O(rows), not O(rows x robots).
struct Row {
  Eigen::Index a = 0;   // index of robot a's x in u
  Eigen::Index b = -1;  // robot b's, or -1 for a row of one robot
  Point2 ga, gb;        // the row's coefficients for a's and b's (x, y)
  double bound = 0.0;   // h_k
  bool limit = false;   // a robot's own speed limit (u = 0 always meets it)

  // Both sums group the x terms, then the y terms, as Eigen's packet
  // reduction groups them in the dense row this replaces (one robot's
  // (x, y) per packet): the iterates are bit for bit the dense solver's.
  double dot(const Eigen::VectorXd& u) const {
    if (b < 0) return ga.x * u(a) + ga.y * u(a + 1);
    return (ga.x * u(a) + gb.x * u(b)) + (ga.y * u(a + 1) + gb.y * u(b + 1));
  }
  double squared_norm() const {
    if (b < 0) return ga.x * ga.x + ga.y * ga.y;
    return (ga.x * ga.x + gb.x * gb.x) + (ga.y * ga.y + gb.y * gb.y);
  }
  // u -= step * G_k
  void subtract(double step, Eigen::VectorXd& u) const {
    u(a) -= step * ga.x;
    u(a + 1) -= step * ga.y;
    if (b < 0) return;
    u(b) -= step * gb.x;
    u(b + 1) -= step * gb.y;
  }
};

// The QP's constraints G u <= h, one row each, in the order the solver
// sweeps them (the order matters to Hildreth's iterates: keep it).
struct Constraints {
  Eigen::Index dim = 0;
  std::vector<Row> rows;

  void add_one(Eigen::Index a, Point2 ga, double h) { rows.push_back({a, -1, ga, {}, h}); }
  void add_limit(Eigen::Index a, Point2 ga, double h) { rows.push_back({a, -1, ga, {}, h, true}); }
  void add_pair(Eigen::Index a, Point2 ga, Eigen::Index b, Point2 gb, double h) { rows.push_back({a, b, ga, gb, h}); }
};

// Robots i and j stay `separation` apart:
// n.(u_i - u_j) >= -kappa (d - D) / dt   <=>   -n.u_i + n.u_j <= kappa (d - D) / dt
void add_separation(Constraints& c, const Point2& pi, const Point2& pj, Eigen::Index xi, Eigen::Index xj,
                    double separation, double kappa, double dt) {
  double dx = pi.x - pj.x, dy = pi.y - pj.y;
  double d = std::hypot(dx, dy);
  if (d < 1e-9) {  // coincident: pick a fixed direction, deterministic
    dx = 1.0;
    dy = 0.0;
    d = 0.0;
  } else {
    dx /= d;
    dy /= d;
  }
  c.add_pair(xi, {-dx, -dy}, xj, {dx, dy}, kappa * (d - separation) / dt);
}

// The robot at p stays `wall` inside each of the four arena walls.
void add_walls(Constraints& c, const Point2& p, Eigen::Index xi, double wall, const SafetyFilterConfig& config) {
  const double kappa = config.kappa, dt = config.dt_s;
  const double lo_x = wall, lo_y = wall, hi_x = config.arena.width_in - wall, hi_y = config.arena.height_in - wall;
  c.add_one(xi, {-1.0, 0.0}, kappa * (p.x - lo_x) / dt);
  c.add_one(xi, {1.0, 0.0}, kappa * (hi_x - p.x) / dt);
  c.add_one(xi, {0.0, -1.0}, kappa * (p.y - lo_y) / dt);
  c.add_one(xi, {0.0, 1.0}, kappa * (hi_y - p.y) / dt);
}

// A unicycle's limits: v = h.u and omega = (h_perp.u) / lookahead.
void add_unicycle_limits(Constraints& c, Eigen::Index xi, double heading, const SafetyFilterConfig& config) {
  const double co = std::cos(heading), s = std::sin(heading);
  const double lat = config.lookahead_in * config.max_turn_rate_rad_s;
  for (double sign : {1.0, -1.0}) {
    c.add_limit(xi, {sign * co, sign * s}, config.max_speed_in_s);
    c.add_limit(xi, {-sign * s, sign * co}, lat);
  }
}

// A point robot's limit |u| <= vmax via an inscribed octagon.
void add_speed_octagon(Constraints& c, Eigen::Index xi, const SafetyFilterConfig& config) {
  const double r = config.max_speed_in_s * std::cos(kPi / 8.0);
  for (int k = 0; k < 8; ++k) c.add_limit(xi, {std::cos(k * kPi / 4.0), std::sin(k * kPi / 4.0)}, r);
}

Constraints build_constraints(const std::vector<Point2>& pts, double separation, double wall,
                              const std::vector<double>* headings, const SafetyFilterConfig& config) {
  const size_t n = pts.size();
  Constraints c;
  c.dim = static_cast<Eigen::Index>(2 * n);
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Index xi = static_cast<Eigen::Index>(2 * i);
    for (size_t j = i + 1; j < n; ++j)
      add_separation(c, pts[i], pts[j], xi, static_cast<Eigen::Index>(2 * j), separation, config.kappa, config.dt_s);
    add_walls(c, pts[i], xi, wall, config);
    if (headings)
      add_unicycle_limits(c, xi, (*headings)[i], config);
    else
      add_speed_octagon(c, xi, config);
  }
  return c;
}

// Hildreth: coordinate ascent on the dual of min 1/2 |u - u_des|^2, G u <= h;
// u = u_des - G^T lambda, lambda >= 0. *u holds u_des on entry; returns the
// number of sweeps made.
int hildreth(const Constraints& c, const SafetyFilterConfig& config, Eigen::VectorXd* u) {
  std::vector<double> lambda(c.rows.size(), 0.0);
  std::vector<double> norm2(c.rows.size());
  for (size_t k = 0; k < c.rows.size(); ++k) norm2[k] = c.rows[k].squared_norm();
  int sweeps = 1;
  for (; sweeps <= config.max_sweeps; ++sweeps) {
    double biggest = 0.0;
    for (size_t k = 0; k < c.rows.size(); ++k) {
      const double step = std::max(-lambda[k], (c.rows[k].dot(*u) - c.rows[k].bound) / norm2[k]);
      if (step == 0.0) continue;
      lambda[k] += step;
      c.rows[k].subtract(step, *u);
      biggest = std::max(biggest, std::abs(step) * std::sqrt(norm2[k]));
    }
    if (biggest < 0.1 * config.tolerance) break;
  }
  return std::min(sweeps, config.max_sweeps);
}

// How far robot i's velocity can go against direction g while it meets its
// own limits within `tol` (what satisfies() accepts): max of -g.u over them.
double reach_against(const Point2& g, size_t i, const std::vector<double>* headings, const SafetyFilterConfig& config,
                     double tol) {
  if (!headings) {
    // Inside the octagon, inside its circumscribed circle.
    const double r = (config.max_speed_in_s * std::cos(kPi / 8.0) + tol) / std::cos(kPi / 8.0);
    return std::sqrt(g.x * g.x + g.y * g.y) * r;
  }
  // u = alpha (cos, sin) + beta (-sin, cos), |alpha| <= vmax + tol, |beta| <= lat + tol.
  const double co = std::cos((*headings)[i]), si = std::sin((*headings)[i]);
  const double lat = config.lookahead_in * config.max_turn_rate_rad_s;
  return (config.max_speed_in_s + tol) * std::abs(g.x * co + g.y * si) + (lat + tol) * std::abs(-g.x * si + g.y * co);
}

// True if one separation or wall row cannot be met (within the tolerance)
// by any velocities within the robots' own limits: then no iterate passes
// satisfies(), and the sweeps would end infeasible whatever they did.
// The margin covers rounding (velocities are tens of in/s).
bool proven_infeasible(const Constraints& c, const std::vector<double>* headings, const SafetyFilterConfig& config) {
  constexpr double kMargin = 1e-6;
  const double tol = config.tolerance;
  for (const Row& row : c.rows) {
    if (row.limit || row.bound >= 0.0) continue;  // u = 0 meets it
    double reach = reach_against(row.ga, static_cast<size_t>(row.a / 2), headings, config, tol);
    if (row.b >= 0) reach += reach_against(row.gb, static_cast<size_t>(row.b / 2), headings, config, tol);
    // The row needs g.u <= bound + tol |g|; the lowest g.u within the limits is -reach.
    if (-reach > row.bound + tol * std::sqrt(row.squared_norm()) + kMargin) return true;
  }
  return false;
}

bool satisfies(const Constraints& c, const Eigen::VectorXd& u, double tolerance) {
  for (const Row& row : c.rows) {
    if (row.dot(u) - row.bound > tolerance * std::sqrt(row.squared_norm())) return false;
  }
  return true;
}

}  // namespace

SafetyFilter::Solution SafetyFilter::solve(const std::vector<Point2>& pts, const std::vector<Point2>& desired,
                                           double separation, double wall, const std::vector<double>* headings) const {
  const Constraints constraints = build_constraints(pts, separation, wall, headings, config_);
  Solution sol;
  sol.u.resize(constraints.dim);
  for (size_t i = 0; i < pts.size(); ++i) {
    sol.u(static_cast<Eigen::Index>(2 * i)) = desired[i].x;
    sol.u(static_cast<Eigen::Index>(2 * i + 1)) = desired[i].y;
  }
  // A robot pressed against a wall or another robot beyond what its limits
  // can undo makes the problem infeasible: the sweeps would run to
  // max_sweeps for nothing (the result is the same, with sweeps = 0).
  if (config_.skip_proven_infeasible && proven_infeasible(constraints, headings, config_)) return sol;
  sol.sweeps = hildreth(constraints, config_, &sol.u);
  sol.feasible = satisfies(constraints, sol.u, config_.tolerance);
  return sol;
}

namespace {

void check_finite(const std::vector<Point2>& v, const char* what) {
  for (size_t i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i].x) || !std::isfinite(v[i].y))
      throw std::invalid_argument(std::string("safety filter: ") + what + " of robot " + std::to_string(i) +
                                  " is not finite");
  }
}

}  // namespace

PlanarFilterResult SafetyFilter::filter_planar(const std::vector<Point2>& measured, const std::vector<Point2>& desired,
                                               const std::vector<Point2>& current) const {
  if (measured.size() != desired.size() || (!current.empty() && current.size() != measured.size()))
    throw std::invalid_argument("safety filter: " + std::to_string(measured.size()) + " positions but " +
                                std::to_string(desired.size()) + " desired and " + std::to_string(current.size()) +
                                " current velocities");
  check_finite(measured, "position");
  check_finite(desired, "desired velocity");
  check_finite(current, "current velocity");
  PlanarFilterResult out;
  if (measured.empty()) return out;
  std::vector<Point2> positions = measured;
  for (size_t i = 0; i < current.size(); ++i) {
    positions[i].x += config_.latency_s * current[i].x;
    positions[i].y += config_.latency_s * current[i].y;
  }
  const Solution sol = solve(positions, desired, config_.min_separation_in, config_.wall_clearance_in, nullptr);
  out.sweeps = sol.sweeps;
  out.velocities.resize(positions.size());
  out.modified.resize(positions.size());
  if (!sol.feasible) {
    out.stopped = true;
    out.reason = "no velocities keep every pair apart and inside the arena: stopping all robots";
    for (size_t i = 0; i < positions.size(); ++i) out.modified[i] = desired[i].x != 0.0 || desired[i].y != 0.0;
    return out;
  }
  for (size_t i = 0; i < positions.size(); ++i) {
    out.velocities[i] = {sol.u(static_cast<Eigen::Index>(2 * i)), sol.u(static_cast<Eigen::Index>(2 * i + 1))};
    out.modified[i] = distance(out.velocities[i], desired[i]) > 1e-6;
  }
  return out;
}

UnicycleFilterResult SafetyFilter::filter_unicycle(const std::vector<Pose2>& measured,
                                                   const std::vector<Velocity>& desired,
                                                   const std::vector<Velocity>& current) const {
  if (measured.size() != desired.size() || (!current.empty() && current.size() != measured.size()))
    throw std::invalid_argument("safety filter: " + std::to_string(measured.size()) + " poses but " +
                                std::to_string(desired.size()) + " desired and " + std::to_string(current.size()) +
                                " current commands");
  const double l = config_.lookahead_in;
  std::vector<Pose2> poses = measured;
  for (size_t i = 0; i < current.size(); ++i) {
    if (!std::isfinite(current[i].v_in_s) || !std::isfinite(current[i].omega_rad_s))
      throw std::invalid_argument("safety filter: current command of robot " + std::to_string(i) + " is not finite");
    // Exact unicycle motion over the latency at constant (v, omega).
    const double w = current[i].omega_rad_s, v = current[i].v_in_s, t = config_.latency_s;
    Pose2& p = poses[i];
    if (std::abs(w) < 1e-9) {
      p.x += v * t * std::cos(p.theta);
      p.y += v * t * std::sin(p.theta);
    } else {
      p.x += v / w * (std::sin(p.theta + w * t) - std::sin(p.theta));
      p.y -= v / w * (std::cos(p.theta + w * t) - std::cos(p.theta));
      p.theta = wrap_angle(p.theta + w * t);
    }
  }
  std::vector<Point2> points, planar;
  std::vector<double> headings;
  for (size_t i = 0; i < poses.size(); ++i) {
    const Pose2& p = poses[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.theta) || !std::isfinite(desired[i].v_in_s) ||
        !std::isfinite(desired[i].omega_rad_s))
      throw std::invalid_argument("safety filter: pose or command of robot " + std::to_string(i) + " is not finite");
    const double c = std::cos(p.theta), s = std::sin(p.theta);
    points.push_back({p.x + l * c, p.y + l * s});
    // Control point velocity: R(theta) [v, l * omega].
    planar.push_back({c * desired[i].v_in_s - s * l * desired[i].omega_rad_s,
                      s * desired[i].v_in_s + c * l * desired[i].omega_rad_s});
    headings.push_back(p.theta);
  }
  UnicycleFilterResult out;
  if (poses.empty()) return out;
  const Solution sol =
      solve(points, planar, config_.min_separation_in + 2.0 * l, config_.wall_clearance_in + l, &headings);
  out.sweeps = sol.sweeps;
  out.commands.resize(poses.size());
  out.modified.resize(poses.size());
  if (!sol.feasible) {
    out.stopped = true;
    out.reason = "no commands keep every pair apart and inside the arena: stopping all robots";
    for (size_t i = 0; i < poses.size(); ++i)
      out.modified[i] = desired[i].v_in_s != 0.0 || desired[i].omega_rad_s != 0.0;
    return out;
  }
  for (size_t i = 0; i < poses.size(); ++i) {
    const double c = std::cos(headings[i]), s = std::sin(headings[i]);
    const double ux = sol.u(static_cast<Eigen::Index>(2 * i)), uy = sol.u(static_cast<Eigen::Index>(2 * i + 1));
    out.commands[i] = {c * ux + s * uy, (-s * ux + c * uy) / l};
    out.modified[i] = std::abs(out.commands[i].v_in_s - desired[i].v_in_s) > 1e-6 ||
                      std::abs(out.commands[i].omega_rad_s - desired[i].omega_rad_s) > 1e-6;
  }
  return out;
}

}  // namespace mint::agent::planning
