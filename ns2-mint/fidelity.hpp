#pragma once
// How far a replayed scenario's real trajectories were from the intended
// ones (mint-replay): per node, the distance between the tracked position
// and where the scenario puts the node at the same time (mean and max over
// time, simulation metres), how late each waypoint was reached, and the
// share of the scenario the node spent late (more than a robot diameter off
// its intended position) or blocked (its move ended blocked, until its next
// move). Intended trajectories follow setdest's semantics: a leg starts at
// its time from wherever the node is meant to be then, at its speed, and a
// node rests between legs.
#include <array>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "mint/geometry.hpp"
#include "mint/reports.hpp"

namespace mint::ns2 {

struct NodeFidelity {
  int node = 0;
  double observed_s = 0.0;  // time covered by the figures below
  double mean_m = 0.0, max_m = 0.0;
  int waypoints = 0;  // replayed legs whose outcome is known
  double mean_late_s = 0.0, max_late_s = 0.0;
  int slow_legs = 0;  // driven at the robot's minimum speed, then waited
  int blocked_legs = 0;
  double late_share = 0.0, blocked_share = 0.0;
};

class Fidelity {
 public:
  // late_m: distance beyond which a node counts as late (a robot diameter).
  explicit Fidelity(double late_m) : late_m_(late_m) {}

  bool empty() const { return nodes_.empty(); }
  void set_initial(int node, double t_s, const Point2& sim_m);
  // A leg of the scenario from time t_s towards target at speed (m/s).
  void add_leg(int node, double t_s, const Point2& target_m, double speed_m_s, bool slow);
  // A request that carries a replayed leg: its outcome is due at due_s.
  void expect(long request_id, int node, double due_s);
  // The node's tracked position at t_s; the figures integrate between calls.
  void observe(int node, double t_s, const Point2& sim_m);
  // Returns when the outcome was due, for a request that carries a leg.
  std::optional<double> outcome(long request_id, double t_s, agent::MoveEnd how);
  // Requests carrying a leg whose outcome has not come: {id, node}, by id.
  std::vector<std::pair<long, int>> open_requests() const;
  // The testbed refused the node's leg (a conflict with other robots): blocked
  // until its next move.
  void refused(int node, double t_s);
  // A new request for the node ends a blocked interval.
  void request(int node, double t_s);

  // The intended trajectory's corners: {t_s, x_m, y_m} in time order.
  std::vector<std::array<double, 3>> plan(int node) const;
  // Where the scenario puts the node at t_s.
  Point2 intended(int node, double t_s) const;
  // The figures up to end_s (observations are held until then).
  std::vector<NodeFidelity> summary(double end_s) const;

 private:
  struct Waypoint {
    double t_s;
    Point2 p;
  };
  struct Track {
    std::vector<Waypoint> plan;
    bool seen = false;
    double last_t_s = 0.0;
    Point2 last_p;
    double integral_m_s = 0.0, max_m = 0.0, late_s = 0.0, observed_s = 0.0;
    double blocked_since_s = -1.0, blocked_s = 0.0;
    std::vector<double> lateness_s;
    int slow_legs = 0, blocked_legs = 0;
  };
  struct Expected {
    int node;
    double due_s;
  };
  static Point2 position_on(const std::vector<Waypoint>& plan, double t_s);  // plan not empty
  // Integrates the held position from the track's last time to t_s.
  void integrate(Track& track, double t_s) const;

  double late_m_;
  std::map<int, Track> nodes_;
  std::map<long, Expected> expected_;
};

}  // namespace mint::ns2
