#include "ns2-mint/fidelity.hpp"

#include <algorithm>
#include <cmath>

namespace mint::ns2 {
namespace {

// Integration step over held positions: fine enough for a leg's timing,
// cheap enough for hours of scenario.
constexpr double kStepS = 0.05;

Point2 lerp(const Point2& a, const Point2& b, double f) { return {a.x + (b.x - a.x) * f, a.y + (b.y - a.y) * f}; }

}  // namespace

void Fidelity::set_initial(int node, double t_s, const Point2& sim_m) {
  Track& track = nodes_[node];
  track.plan = {{t_s, sim_m}};
}

Point2 Fidelity::intended(int node, double t_s) const {
  auto it = nodes_.find(node);
  if (it == nodes_.end() || it->second.plan.empty()) return {};
  return position_on(it->second.plan, t_s);
}

std::vector<std::array<double, 3>> Fidelity::plan(int node) const {
  std::vector<std::array<double, 3>> out;
  auto it = nodes_.find(node);
  if (it != nodes_.end())
    for (const auto& w : it->second.plan) out.push_back({w.t_s, w.p.x, w.p.y});
  return out;
}

Point2 Fidelity::position_on(const std::vector<Waypoint>& plan, double t_s) {
  if (t_s <= plan.front().t_s) return plan.front().p;
  for (size_t i = 1; i < plan.size(); ++i) {
    if (t_s < plan[i].t_s) {
      const double span = plan[i].t_s - plan[i - 1].t_s;
      return span > 0 ? lerp(plan[i - 1].p, plan[i].p, (t_s - plan[i - 1].t_s) / span) : plan[i].p;
    }
  }
  return plan.back().p;
}

void Fidelity::add_leg(int node, double t_s, const Point2& target_m, double speed_m_s, bool slow) {
  Track& track = nodes_[node];
  if (slow) ++track.slow_legs;
  if (track.plan.empty()) {  // no initial position: the leg starts at its target
    track.plan.push_back({t_s, target_m});
    return;
  }
  // setdest: a new leg starts from where the node is meant to be at t_s,
  // cutting short a leg still under way.
  const Point2 from = intended(node, t_s);
  while (!track.plan.empty() && track.plan.back().t_s > t_s) track.plan.pop_back();
  track.plan.push_back({t_s, from});
  const double d = distance(from, target_m);
  if (d > 0 && speed_m_s > 0) track.plan.push_back({t_s + d / speed_m_s, target_m});
}

void Fidelity::expect(long request_id, int node, double due_s) { expected_[request_id] = {node, due_s}; }

void Fidelity::integrate(Track& track, double t_s) const {
  if (!track.seen || t_s <= track.last_t_s) return;
  double t = track.last_t_s;
  while (t < t_s) {
    const double dt = std::min(kStepS, t_s - t);
    // The distance at the middle of the step, the position held.
    const Point2 want = track.plan.empty() ? track.last_p : position_on(track.plan, t + dt / 2);
    const double d = distance(want, track.last_p);
    track.integral_m_s += d * dt;
    track.max_m = std::max(track.max_m, d);
    if (d > late_m_) track.late_s += dt;
    track.observed_s += dt;
    t += dt;
  }
  track.last_t_s = t_s;
}

void Fidelity::observe(int node, double t_s, const Point2& sim_m) {
  auto it = nodes_.find(node);
  if (it == nodes_.end()) return;  // not a replayed node
  Track& track = it->second;
  if (!track.seen) {
    track.seen = true;
    track.last_t_s = t_s;
  }
  integrate(track, t_s);
  track.last_p = sim_m;
}

std::optional<double> Fidelity::outcome(long request_id, double t_s, agent::MoveEnd how) {
  auto it = expected_.find(request_id);
  if (it == expected_.end()) return std::nullopt;
  const double due = it->second.due_s;
  Track& track = nodes_[it->second.node];
  if (how == agent::MoveEnd::Arrived) track.lateness_s.push_back(std::max(0.0, t_s - it->second.due_s));
  if (how == agent::MoveEnd::Blocked) {
    ++track.blocked_legs;
    track.blocked_since_s = t_s;
  }
  expected_.erase(it);
  return due;
}

std::vector<std::pair<long, int>> Fidelity::open_requests() const {
  std::vector<std::pair<long, int>> out;
  for (const auto& [id, e] : expected_) out.push_back({id, e.node});
  return out;
}

void Fidelity::refused(int node, double t_s) {
  Track& track = nodes_[node];
  ++track.blocked_legs;
  if (track.blocked_since_s < 0) track.blocked_since_s = t_s;
}

void Fidelity::request(int node, double t_s) {
  auto it = nodes_.find(node);
  if (it == nodes_.end() || it->second.blocked_since_s < 0) return;
  it->second.blocked_s += t_s - it->second.blocked_since_s;
  it->second.blocked_since_s = -1.0;
}

std::vector<NodeFidelity> Fidelity::summary(double end_s) const {
  std::vector<NodeFidelity> out;
  for (const auto& [node, held] : nodes_) {
    Track track = held;  // the summary integrates a copy up to end_s
    integrate(track, end_s);
    NodeFidelity f;
    f.node = node;
    f.observed_s = track.observed_s;
    f.mean_m = track.observed_s > 0 ? track.integral_m_s / track.observed_s : 0.0;
    f.max_m = track.max_m;
    f.waypoints = static_cast<int>(track.lateness_s.size());
    for (double late : track.lateness_s) {
      f.mean_late_s += late / f.waypoints;
      f.max_late_s = std::max(f.max_late_s, late);
    }
    f.slow_legs = track.slow_legs;
    f.blocked_legs = track.blocked_legs;
    double blocked = track.blocked_s;
    if (track.blocked_since_s >= 0 && end_s > track.blocked_since_s) blocked += end_s - track.blocked_since_s;
    if (track.observed_s > 0) {
      f.late_share = track.late_s / track.observed_s;
      f.blocked_share = std::min(1.0, blocked / track.observed_s);
    }
    out.push_back(f);
  }
  return out;
}

}  // namespace mint::ns2
