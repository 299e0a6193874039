#include "mobility-agent/planning/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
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
  t.compute_bounds();
  return t;
}

namespace {

// Turns a route into timed steps: at each waypoint the pauses due there, a
// turn in place towards the next one, then the drive (split where a pause
// falls inside the segment). Speeds in inches: in/s and in/s^2.
class StepSequence {
 public:
  StepSequence(const Pose2& pose, double t_start_s, const MotionLimits& limits, const std::vector<Pause>& pauses)
      : pose_(pose),
        t_(t_start_s),
        accel_(limits.accel_mm_s2 / kMmPerInch),
        decel_(limits.decel_mm_s2 / kMmPerInch),
        vmax_(limits.max_speed_mm_s / kMmPerInch),
        vrot_(limits.rotate_speed_mm_s / kMmPerInch),
        half_base_(0.5 * limits.wheelbase_mm / kMmPerInch) {
    // By arc length; equal arcs keep the route's order.
    for (size_t i = 0; i < pauses.size(); ++i) pauses_.push_back({pauses[i], static_cast<int>(i)});
    std::stable_sort(pauses_.begin(), pauses_.end(),
                     [](const auto& a, const auto& b) { return a.first.at_arc_in < b.first.at_arc_in; });
  }

  // At most a turn and a drive per segment, and each pause splits a drive once.
  void reserve(size_t segments) {
    steps_.reserve(2 * segments + 2 * pauses_.size());
    arc_before_.reserve(steps_.capacity());
  }

  void follow_segment(const Point2& a, const Point2& b) {
    const double seg = distance(a, b);
    // Pauses at (or before) this waypoint come before turning towards the next.
    while (next_pause_ < pauses_.size() && pauses_[next_pause_].first.at_arc_in <= arc_ + kMinDistance)
      wait_here(pauses_[next_pause_++]);
    if (seg <= kMinDistance) return;
    const double heading = std::atan2(b.y - a.y, b.x - a.x);
    rotate(wrap_angle(heading - pose_.theta));
    pose_.theta = heading;
    const double seg_end = arc_ + seg;
    // A pause inside the segment splits the drive: stop there, wait, go on.
    while (next_pause_ < pauses_.size() && pauses_[next_pause_].first.at_arc_in < seg_end - kMinDistance) {
      drive(pauses_[next_pause_].first.at_arc_in - arc_);
      wait_here(pauses_[next_pause_++]);
    }
    drive(seg_end - arc_);
    // Snap to the waypoint so rounding does not accumulate along the route.
    pose_.x = b.x;
    pose_.y = b.y;
    if (!steps_.empty() && steps_.back().kind == StepKind::translate) steps_.back().to = pose_;
  }

  // The pauses beyond the route's end (at its last waypoint).
  void remaining_pauses() {
    while (next_pause_ < pauses_.size()) wait_here(pauses_[next_pause_++]);
  }

  std::vector<Step>& steps() { return steps_; }
  std::vector<double>& arc_before() { return arc_before_; }
  const Pose2& pose() const { return pose_; }
  double time_s() const { return t_; }

 private:
  void push(Step s) {
    s.t_start_s = t_;
    t_ += s.duration_s;
    arc_before_.push_back(arc_);
    if (s.kind == StepKind::translate) arc_ += s.amount;
    steps_.push_back(std::move(s));
  }

  void wait_here(const std::pair<Pause, int>& indexed) {
    const Pause& p = indexed.first;
    if (p.duration_s <= 0.0) return;
    Step s;
    s.kind = StepKind::wait;
    s.duration_s = p.duration_s;
    s.from = s.to = pose_;
    s.reason = p.reason;
    s.yield_to = p.yield_to;
    s.until_other_arc_in = p.until_other_arc_in;
    s.pause_index = indexed.second;
    push(std::move(s));
  }

  void rotate(double turn) {
    if (!(std::abs(turn) > kMinRotation)) return;  // skips tiny turns (and NaN)
    Step s;
    s.kind = StepKind::rotate;
    s.amount = turn;
    s.profile = SpeedProfile::make(std::abs(turn) * half_base_, vrot_, accel_, decel_);
    s.duration_s = s.profile.duration();
    s.from = pose_;
    pose_.theta = wrap_angle(pose_.theta + turn);
    s.to = pose_;
    push(std::move(s));
  }

  void drive(double length) {
    if (length <= kMinDistance) return;
    Step s;
    s.kind = StepKind::translate;
    s.amount = length;
    s.profile = SpeedProfile::make(length, vmax_, accel_, decel_);
    s.duration_s = s.profile.duration();
    s.from = pose_;
    pose_.x += length * std::cos(pose_.theta);
    pose_.y += length * std::sin(pose_.theta);
    s.to = pose_;
    push(std::move(s));
  }

  Pose2 pose_;
  double t_;
  double arc_ = 0.0;
  const double accel_, decel_, vmax_, vrot_, half_base_;
  std::vector<std::pair<Pause, int>> pauses_;  // sorted, with their index in the route
  size_t next_pause_ = 0;
  std::vector<Step> steps_;
  std::vector<double> arc_before_;
};

}  // namespace

Trajectory Trajectory::from_route(const Pose2& start, const Route& route, const MotionLimits& limits,
                                  double t_start_s) {
  limits.validate();
  if (route.waypoints.empty()) throw std::invalid_argument("route has no waypoints");
  StepSequence seq({route.waypoints.front().x, route.waypoints.front().y, start.theta}, t_start_s, limits,
                   route.pauses);
  seq.reserve(route.waypoints.size());
  for (size_t i = 1; i < route.waypoints.size(); ++i) seq.follow_segment(route.waypoints[i - 1], route.waypoints[i]);
  seq.remaining_pauses();

  Trajectory traj;
  traj.start_ = start;
  traj.t_start_ = t_start_s;
  traj.max_speed_in_s_ = std::max(limits.max_speed_mm_s / kMmPerInch, limits.rotate_speed_mm_s / kMmPerInch);
  traj.steps_ = std::move(seq.steps());
  traj.arc_before_ = std::move(seq.arc_before());
  traj.final_ = seq.pose();
  traj.t_end_ = seq.time_s();
  traj.step_start_.reserve(traj.steps_.size());
  for (const Step& s : traj.steps_) traj.step_start_.push_back(s.t_start_s);
  traj.compute_bounds();
  return traj;
}

void Trajectory::compute_bounds() {
  bounds_ = {final_.x, final_.y, final_.x, final_.y};
  auto add = [this](const Pose2& p) {
    bounds_.min_x = std::min(bounds_.min_x, p.x);
    bounds_.min_y = std::min(bounds_.min_y, p.y);
    bounds_.max_x = std::max(bounds_.max_x, p.x);
    bounds_.max_y = std::max(bounds_.max_y, p.y);
  };
  // A step's poses lie between its ends (up to rounding, which the checks allow for).
  for (const Step& s : steps_) {
    add(s.from);
    add(s.to);
  }
}

const Step* Trajectory::step_at(double t_s) const {
  // Last step starting at or before t.
  auto it = std::upper_bound(step_start_.begin(), step_start_.end(), t_s);
  if (it == step_start_.begin()) return nullptr;
  return &steps_[static_cast<size_t>(it - step_start_.begin()) - 1];
}

Pose2 Trajectory::pose_in(const Step& s, double t_s) {
  const double local = t_s - s.t_start_s;
  switch (s.kind) {
    case StepKind::wait:
      return s.from;
    case StepKind::rotate: {
      const double frac = s.profile.position_at(local) / s.profile.distance;
      return {s.from.x, s.from.y, wrap_angle(s.from.theta + frac * s.amount)};
    }
    case StepKind::translate: {
      const double frac = s.profile.position_at(local) / s.profile.distance;
      return {s.from.x + frac * (s.to.x - s.from.x), s.from.y + frac * (s.to.y - s.from.y), s.to.theta};
    }
  }
  return s.from;
}

Pose2 Trajectory::pose_at(double t_s) const {
  if (steps_.empty() || t_s <= t_start_) return steps_.empty() ? final_ : steps_.front().from;
  if (t_s >= t_end_) return final_;
  const Step* s = step_at(t_s);
  if (!s) return steps_.front().from;
  return pose_in(*s, t_s);
}

const Step* Trajectory::Cursor::step_for(double t_s) {
  const std::vector<Step>& steps = traj_.steps_;
  if (steps.empty() || t_s <= traj_.t_start_ || t_s >= traj_.t_end_) return nullptr;
  // The last step starting at or before t, as step_at finds it.
  const std::vector<double>& start = traj_.step_start_;
  while (step_ + 1 < start.size() && start[step_ + 1] <= t_s) ++step_;
  return start[step_] > t_s ? nullptr : &steps[step_];  // nullptr only before the first step
}

Pose2 Trajectory::Cursor::pose_at(double t_s) {
  if (const Step* s = step_for(t_s)) return pose_in(*s, t_s);
  return t_s >= traj_.t_end_ || traj_.steps_.empty() ? traj_.final_ : traj_.steps_.front().from;
}

Point2 Trajectory::Cursor::position_at(double t_s) {
  constexpr double kMoving = -std::numeric_limits<double>::infinity();
  const Step* s = step_for(t_s);
  if (!s) {
    if (t_s >= traj_.t_end_ || traj_.steps_.empty()) {
      fixed_until_ = t_s >= traj_.t_end_ ? std::numeric_limits<double>::infinity() : traj_.t_start_;
      return {traj_.final_.x, traj_.final_.y};
    }
    fixed_until_ = traj_.t_start_;  // pose_at switches to the first step's poses after the start
    return {traj_.steps_.front().from.x, traj_.steps_.front().from.y};
  }
  if (s->kind != StepKind::translate) {
    // Turning or waiting: in place until the next step (or the end, where final_ takes over).
    fixed_until_ = step_ + 1 < traj_.step_start_.size() ? traj_.step_start_[step_ + 1] : traj_.t_end_;
    return {s->from.x, s->from.y};
  }
  fixed_until_ = kMoving;
  const double frac = s->profile.position_at(t_s - s->t_start_s) / s->profile.distance;
  return {s->from.x + frac * (s->to.x - s->from.x), s->from.y + frac * (s->to.y - s->from.y)};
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
