#include "mobility-agent/planning/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace mint::agent::planning {

namespace {
constexpr double kMinRotation = 1e-4;  // rad; smaller turns are skipped
constexpr double kMinDistance = 1e-6;  // in
}  // namespace

void MotionLimits::validate() const {
  auto positive = [](double v, const char* name) {
    if (!(v > 0.0) || !std::isfinite(v))
      throw std::invalid_argument(std::string("motion limit ") + name + " must be a positive number");
  };
  positive(accel_mm_s2, "accel_mm_s2");
  positive(decel_mm_s2, "decel_mm_s2");
  positive(max_speed_mm_s, "max_speed_mm_s");
  positive(rotate_speed_mm_s, "rotate_speed_mm_s");
  positive(wheelbase_mm, "wheelbase_mm");
}

const char* to_string(StepKind kind) {
  switch (kind) {
    case StepKind::rotate:
      return "rotate";
    case StepKind::translate:
      return "translate";
    case StepKind::wait:
      return "wait";
  }
  return "unknown";
}

SpeedProfile SpeedProfile::make(double distance, double max_speed, double accel, double decel) {
  SpeedProfile p;
  p.distance = distance;
  p.accel = accel;
  p.decel = decel;
  // Full trapezoid if both ramps fit, else a triangle peaking below max_speed.
  const double ramps = 0.5 * max_speed * max_speed * (1.0 / accel + 1.0 / decel);
  p.peak = ramps <= distance ? max_speed : std::sqrt(2.0 * distance * accel * decel / (accel + decel));
  p.up_s = p.peak / accel;
  p.down_s = p.peak / decel;
  p.cruise_s = ramps <= distance ? (distance - ramps) / max_speed : 0.0;
  return p;
}

double SpeedProfile::position_at(double t) const {
  if (t <= 0.0) return 0.0;
  if (t >= duration()) return distance;
  if (t < up_s) return 0.5 * accel * t * t;
  if (t < up_s + cruise_s) return 0.5 * peak * up_s + peak * (t - up_s);
  const double left = duration() - t;
  return distance - 0.5 * decel * left * left;
}

double SpeedProfile::speed_at(double t) const {
  if (t <= 0.0 || t >= duration()) return 0.0;
  if (t < up_s) return accel * t;
  if (t < up_s + cruise_s) return peak;
  return decel * (duration() - t);
}

double Route::length_in() const {
  double len = 0.0;
  for (size_t i = 1; i < waypoints.size(); ++i) len += distance(waypoints[i - 1], waypoints[i]);
  return len;
}

Point2 Route::point_at_arc(double s) const {
  if (waypoints.empty()) return {};
  for (size_t i = 1; i < waypoints.size(); ++i) {
    const double seg = distance(waypoints[i - 1], waypoints[i]);
    if (s <= seg && seg > 0.0) {
      const double f = std::max(0.0, s) / seg;
      return {waypoints[i - 1].x + f * (waypoints[i].x - waypoints[i - 1].x),
              waypoints[i - 1].y + f * (waypoints[i].y - waypoints[i - 1].y)};
    }
    s -= seg;
  }
  return waypoints.back();
}

Trajectory Trajectory::stationary(const Pose2& pose, double t_start_s) {
  Trajectory t;
  t.start_ = t.final_ = pose;
  t.t_start_ = t.t_end_ = t_start_s;
  return t;
}

Trajectory Trajectory::from_route(const Pose2& start, const Route& route, const MotionLimits& limits,
                                  double t_start_s) {
  limits.validate();
  if (route.waypoints.empty()) throw std::invalid_argument("route has no waypoints");
  const double accel = limits.accel_mm_s2 / kMmPerInch;
  const double decel = limits.decel_mm_s2 / kMmPerInch;
  const double vmax = limits.max_speed_mm_s / kMmPerInch;
  const double vrot = limits.rotate_speed_mm_s / kMmPerInch;
  const double half_base = 0.5 * limits.wheelbase_mm / kMmPerInch;

  Trajectory traj;
  traj.start_ = start;
  traj.t_start_ = t_start_s;
  traj.max_speed_in_s_ = std::max(vmax, vrot);
  Pose2 pose{route.waypoints.front().x, route.waypoints.front().y, start.theta};
  double t = t_start_s;
  double arc = 0.0;

  std::vector<std::pair<Pause, int>> pauses;
  for (size_t i = 0; i < route.pauses.size(); ++i) pauses.push_back({route.pauses[i], static_cast<int>(i)});
  std::stable_sort(pauses.begin(), pauses.end(),
                   [](const auto& a, const auto& b) { return a.first.at_arc_in < b.first.at_arc_in; });
  size_t next_pause = 0;

  auto push = [&traj, &t, &arc](Step s) {
    s.t_start_s = t;
    t += s.duration_s;
    traj.arc_before_.push_back(arc);
    if (s.kind == StepKind::translate) arc += s.amount;
    traj.steps_.push_back(std::move(s));
  };
  auto wait_here = [&](const std::pair<Pause, int>& indexed) {
    const Pause& p = indexed.first;
    if (p.duration_s <= 0.0) return;
    Step s;
    s.kind = StepKind::wait;
    s.duration_s = p.duration_s;
    s.from = s.to = pose;
    s.reason = p.reason;
    s.yield_to = p.yield_to;
    s.until_other_arc_in = p.until_other_arc_in;
    s.pause_index = indexed.second;
    push(std::move(s));
  };
  auto drive = [&](double length) {
    if (length <= kMinDistance) return;
    Step s;
    s.kind = StepKind::translate;
    s.amount = length;
    s.profile = SpeedProfile::make(length, vmax, accel, decel);
    s.duration_s = s.profile.duration();
    s.from = pose;
    pose.x += length * std::cos(pose.theta);
    pose.y += length * std::sin(pose.theta);
    s.to = pose;
    push(std::move(s));
  };

  for (size_t i = 1; i < route.waypoints.size(); ++i) {
    const Point2& a = route.waypoints[i - 1];
    const Point2& b = route.waypoints[i];
    const double seg = distance(a, b);
    // Pauses at (or before) this waypoint come before turning towards the next.
    while (next_pause < pauses.size() && pauses[next_pause].first.at_arc_in <= arc + kMinDistance)
      wait_here(pauses[next_pause++]);
    if (seg <= kMinDistance) continue;
    const double heading = std::atan2(b.y - a.y, b.x - a.x);
    const double turn = wrap_angle(heading - pose.theta);
    if (std::abs(turn) > kMinRotation) {
      Step s;
      s.kind = StepKind::rotate;
      s.amount = turn;
      s.profile = SpeedProfile::make(std::abs(turn) * half_base, vrot, accel, decel);
      s.duration_s = s.profile.duration();
      s.from = pose;
      pose.theta = wrap_angle(pose.theta + turn);
      s.to = pose;
      push(std::move(s));
    }
    pose.theta = heading;
    const double seg_end = arc + seg;
    // A pause inside the segment splits the drive: stop there, wait, go on.
    while (next_pause < pauses.size() && pauses[next_pause].first.at_arc_in < seg_end - kMinDistance) {
      drive(pauses[next_pause].first.at_arc_in - arc);
      wait_here(pauses[next_pause++]);
    }
    drive(seg_end - arc);
    // Snap to the waypoint so rounding does not accumulate along the route.
    pose.x = b.x;
    pose.y = b.y;
    if (!traj.steps_.empty() && traj.steps_.back().kind == StepKind::translate) traj.steps_.back().to = pose;
  }
  while (next_pause < pauses.size()) wait_here(pauses[next_pause++]);
  traj.final_ = pose;
  traj.t_end_ = t;
  return traj;
}

const Step* Trajectory::step_at(double t_s) const {
  // Last step starting at or before t.
  auto it =
      std::upper_bound(steps_.begin(), steps_.end(), t_s, [](double t, const Step& s) { return t < s.t_start_s; });
  if (it == steps_.begin()) return nullptr;
  return &*(it - 1);
}

Pose2 Trajectory::pose_at(double t_s) const {
  if (steps_.empty() || t_s <= t_start_) return steps_.empty() ? final_ : steps_.front().from;
  if (t_s >= t_end_) return final_;
  const Step* s = step_at(t_s);
  if (!s) return steps_.front().from;
  const double local = t_s - s->t_start_s;
  switch (s->kind) {
    case StepKind::wait:
      return s->from;
    case StepKind::rotate: {
      const double frac = s->profile.position_at(local) / s->profile.distance;
      return {s->from.x, s->from.y, wrap_angle(s->from.theta + frac * s->amount)};
    }
    case StepKind::translate: {
      const double frac = s->profile.position_at(local) / s->profile.distance;
      return {s->from.x + frac * (s->to.x - s->from.x), s->from.y + frac * (s->to.y - s->from.y), s->to.theta};
    }
  }
  return s->from;
}

Velocity Trajectory::command_at(double t_s) const {
  const Step* s = step_at(t_s);
  if (!s || t_s >= t_end_) return {};
  const double local = t_s - s->t_start_s;
  switch (s->kind) {
    case StepKind::wait:
      return {};
    case StepKind::rotate:
      // Wheel speed over half the wheelbase is the turn rate.
      return {0.0,
              (s->amount > 0 ? 1.0 : -1.0) * s->profile.speed_at(local) * std::abs(s->amount) / s->profile.distance};
    case StepKind::translate:
      return {s->profile.speed_at(local), 0.0};
  }
  return {};
}

double Trajectory::arc_at(double t_s) const {
  if (steps_.empty() || t_s <= t_start_) return 0.0;
  const Step* s = step_at(t_s);
  if (!s) return 0.0;
  const size_t idx = static_cast<size_t>(s - steps_.data());
  const double base = arc_before_[idx];
  if (s->kind != StepKind::translate) return base;
  return base + s->profile.position_at(t_s - s->t_start_s);
}

double Trajectory::time_at_arc(double s_in) const {
  for (size_t i = 0; i < steps_.size(); ++i) {
    const Step& s = steps_[i];
    if (s.kind != StepKind::translate) continue;
    if (arc_before_[i] + s.amount < s_in) continue;
    // Invert the profile by bisection (monotone in time).
    const double want = s_in - arc_before_[i];
    double lo = 0.0, hi = s.duration_s;
    for (int k = 0; k < 50; ++k) {
      const double mid = 0.5 * (lo + hi);
      (s.profile.position_at(mid) < want ? lo : hi) = mid;
    }
    return s.t_start_s + hi;
  }
  return t_end_;
}

}  // namespace mint::agent::planning
