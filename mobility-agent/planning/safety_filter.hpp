#pragma once
// Last-line safety filter under the planner: each control cycle it takes the
// commanded velocities of all robots and returns the closest velocities (in
// the least-squares sense) that keep every pair at least `min_separation_in`
// apart and every robot inside the arena for the next control period.
//
// Planar model: over one period dt each centre moves in a straight line, so
// the linear constraint  n_ij . (u_i - u_j) >= -kappa (d_ij - D) / dt  (n_ij the
// unit vector between the centres) keeps the separation along n_ij, hence
// the distance, >= D for the whole period (discrete-time barrier
// certificate, kappa in (0, 1] controls how fast a gap may close). Walls are
// handled the same way. The QP  min |u - u_desired|^2  s.t.  G u <= h  is solved
// with Hildreth's dual coordinate ascent (exact projection, Eigen only).
// u = 0 satisfies every constraint whenever the present state is safe, so
// the QP is feasible then; if the solver still does not reach a feasible
// point (the present state is already unsafe and cannot be fixed within the
// limits) every robot is commanded to stop.
//
// Differential drive: the filter acts on a control point `lookahead_in` ahead
// of each centre, whose velocity maps one-to-one to (v, omega); distances are
// enlarged by 2*lookahead and walls moved in by lookahead so that the centres
// keep the required clearance.
#include <string>
#include <vector>

#include "mint/geometry.hpp"
#include "mobility-agent/planning/path_planner.hpp"
#include "mobility-agent/planning/trajectory.hpp"

namespace mint::agent::planning {

struct SafetyFilterConfig {
  double min_separation_in = 14.4;  // centre-to-centre distance to keep
  Arena arena;
  double wall_clearance_in = 7.7;  // centre to wall: robot radius + margin
  double dt_s = 0.05;              // control period over which the constraints hold
  double kappa = 0.5;              // share of the remaining gap allowed to close per period
  double lookahead_in = 2.0;       // differential drive: control point ahead of the centre
  double max_speed_in_s = 500.0 / kMmPerInch;
  double max_turn_rate_rad_s = 3.8;  // Roomba: 500 mm/s wheel speed over half the wheelbase
  int max_sweeps = 2000;             // solver passes over all constraints
  double tolerance = 1e-7;           // feasibility tolerance (in/s)
  // Delay between the poses' capture and the commands taking effect: with
  // current velocities given, poses are first predicted this far ahead
  // (the robots keep their current velocities until the new ones apply).
  double latency_s = 0.0;
  // A problem proven infeasible before solving (one robot pressed against a
  // wall or another beyond what its own limits can undo) is not swept: the
  // result is the same, sooner. false: always sweep (the tests compare).
  bool skip_proven_infeasible = true;
  void validate() const;  // throws std::invalid_argument naming the field
};

struct PlanarFilterResult {
  std::vector<Point2> velocities;  // in/s, per robot
  std::vector<bool> modified;      // changed from the desired velocity
  bool stopped = false;            // fallback: everyone commanded to stop
  std::string reason;              // why it stopped (empty otherwise)
  int sweeps = 0;                  // solver passes made (0: proven infeasible without solving)
};

struct UnicycleFilterResult {
  std::vector<Velocity> commands;
  std::vector<bool> modified;
  bool stopped = false;
  std::string reason;
  int sweeps = 0;  // as in PlanarFilterResult
};

class SafetyFilter {
 public:
  explicit SafetyFilter(SafetyFilterConfig config);
  // positions/desired velocities in inches and in/s; sizes must match
  // (std::invalid_argument otherwise, or on non-finite input).
  // `current` (optional, else empty): the velocities the robots have now,
  // used to predict the poses over `latency_s`.
  PlanarFilterResult filter_planar(const std::vector<Point2>& positions, const std::vector<Point2>& desired,
                                   const std::vector<Point2>& current = {}) const;
  // Poses and desired (v, omega); returns filtered (v, omega).
  UnicycleFilterResult filter_unicycle(const std::vector<Pose2>& poses, const std::vector<Velocity>& desired,
                                       const std::vector<Velocity>& current = {}) const;
  const SafetyFilterConfig& config() const { return config_; }

 private:
  struct Solution;
  Solution solve(const std::vector<Point2>& points, const std::vector<Point2>& desired, double separation,
                 double wall_clearance, const std::vector<double>* headings) const;
  SafetyFilterConfig config_;
};

}  // namespace mint::agent::planning
