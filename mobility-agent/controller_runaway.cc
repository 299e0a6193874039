// The controller's robots out of control (issue 11 item 2): a driver that
// lost its robot (serial link gone, noded silent) leaves it driving, maybe,
// on its last command. Such a robot is an obstacle of growing uncertainty:
// where the camera last saw it, widened by the distance its last speed
// covers since then, and stretched along its heading over the next
// kRunawayHorizonS (up to the wall that would stop it). Robots in that zone
// move aside out of it; robots heading into it are halted; the camera keeps
// tracking it (its pose and speed update the zone). When its link comes back
// it rejoins once a full scan has found it again: not an ROI around where it
// was, since it may have been carried while unplugged, and not its driver's
// odometry, which restarted with the link.
#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "mobility-agent/controller.hpp"
#include "mobility-agent/controller_detail.hpp"
#include "testbed/robot_model.hpp"

namespace mint::agent {

namespace {

using detail::at;
using detail::fmt;

constexpr double kRunawayHorizonS = 8.0;   // how far ahead along its heading the zone reaches
constexpr double kMovingSpeedInS = 0.3;    // slower: it stands (tracking noise)
constexpr double kAsideClearanceIn = 3.0;  // beyond the zone's edge, where an evading robot goes
constexpr double kEvadeSpeedMmS = 300.0;   // getting out of the way is urgent
constexpr double kAsideLeadS = 2.0;        // an unseen runaway's zone grows while the other gets out of it
constexpr int kMaxAsideTries = 6;          // joint plans tried per cycle for one robot getting out of the way
constexpr double kHalfWheelBaseMm = testbed::nominal_wheelbase_mm(testbed::Protocol::Sci) / 2.0;

double segment_distance(const Point2& p, const Point2& a, const Point2& b, Point2* foot = nullptr) {
  const double vx = b.x - a.x, vy = b.y - a.y;
  const double len2 = vx * vx + vy * vy;
  const double u = len2 > 1e-12 ? std::clamp(((p.x - a.x) * vx + (p.y - a.y) * vy) / len2, 0.0, 1.0) : 0.0;
  const Point2 f{a.x + u * vx, a.y + u * vy};
  if (foot) *foot = f;
  return std::hypot(p.x - f.x, p.y - f.y);
}

}  // namespace

Controller::RunawayZone Controller::runaway_zone(const Robot& r, double t_s) const {
  RunawayZone z;
  const Pose2 seen = r.pose ? r.pose->pose : current_pose(r);
  const double seen_at = r.pose ? std::max(r.pose->t_s, r.lost_control_s) : r.lost_control_s;
  const double v = r.runaway_speed_in_s;
  z.from = {seen.x, seen.y};
  z.to = z.from;
  z.uncertainty_in = std::min(v * std::max(0.0, t_s - seen_at), std::hypot(testbed_.width_in, testbed_.height_in));
  if (v > kMovingSpeedInS) {
    // Along its travel (the camera's velocity, else its heading), until the wall stops it.
    const double speed_seen = std::hypot(r.velocity_in_s.x, r.velocity_in_s.y);
    const double dir = speed_seen > kMovingSpeedInS ? std::atan2(r.velocity_in_s.y, r.velocity_in_s.x) : seen.theta;
    const double ux = std::cos(dir), uy = std::sin(dir);
    const double rad = r.controlled.config.radius_in;
    double reach = v * kRunawayHorizonS;
    if (ux > 1e-9) reach = std::min(reach, (testbed_.width_in - rad - seen.x) / ux);
    if (ux < -1e-9) reach = std::min(reach, (rad - seen.x) / ux);
    if (uy > 1e-9) reach = std::min(reach, (testbed_.height_in - rad - seen.y) / uy);
    if (uy < -1e-9) reach = std::min(reach, (rad - seen.y) / uy);
    reach = std::max(0.0, reach);
    z.to = {seen.x + ux * reach, seen.y + uy * reach};
  }
  z.half_width_in = config_.collision_threshold_in + config_.margin_in + z.uncertainty_in;
  return z;
}

double Controller::RunawayZone::distance_to(const Point2& p) const { return segment_distance(p, from, to); }

void Controller::read_driver_events(Robot& r, double t_s, StepReport& report) {
  const std::string& id = r.controlled.config.id;
  for (const roomba::DriverEvent& e : r.controlled.driver->drain_driver_events()) {
    if (e.kind == roomba::DriverEvent::Kind::LinkLost) {
      if (r.out_of_control()) continue;
      r.control = Robot::Control::Runaway;
      r.lost_control_s = t_s;
      r.runaway_speed_in_s = std::hypot(r.velocity_in_s.x, r.velocity_in_s.y);
      const Pose2 p = current_pose(r);
      report.events.push_back({t_s, id, EventKind::Fault,
                               "out of control (" + e.detail + "): may still be moving, last seen at " +
                                   at({p.x, p.y}) + " at " + fmt(r.runaway_speed_in_s, 1) +
                                   " in/s; the others keep clear of it"});
      // Its move cannot go on (feed() would wait while it is halted or unseen).
      if (r.move) finish(r, t_s, {MoveEnd::RobotFailed, e.detail + " (out of control, may still be moving)"}, report);
    } else if (e.kind == roomba::DriverEvent::Kind::LinkRestored && r.out_of_control()) {
      r.control = Robot::Control::Rejoining;
      r.link_back_s = t_s;
      report.events.push_back({t_s, id, EventKind::Found,
                               "link back (" + e.detail + "): the robot stands; it rejoins once a full scan finds it"});
    } else if (e.kind == roomba::DriverEvent::Kind::WatchdogStop) {
      report.events.push_back({t_s, id, EventKind::Fault, "watchdog stop: " + e.detail});
    }
  }
}

// observe(): a measured pose of a robot out of control updates its zone
// (the camera's speed replaces the last commanded one) and, once its link
// is back and a full scan (predictions() asks for one) found it, lets it rejoin.
void Controller::track_runaway(Robot& r, const tracker::RobotTrack& track, double t_s, StepReport& report) {
  if (!r.out_of_control() || !r.pose) return;
  r.runaway_speed_in_s = std::hypot(r.velocity_in_s.x, r.velocity_in_s.y);
  if (r.control != Robot::Control::Rejoining || !track.full_scan || r.pose->t_s < r.link_back_s) return;
  r.control = Robot::Control::InHand;
  // The pose before the loss says nothing about its speed now: it stands.
  r.velocity_in_s = {};
  report.events.push_back({t_s, r.controlled.config.id, EventKind::Resume,
                           "rejoined: link back and found by a full scan at " + at({r.pose->pose.x, r.pose->pose.y}) +
                               "; takes moves again"});
}

void Controller::keep_clear_of_runaways(double t_s, StepReport& report) {
  runaway_halt_.assign(robots_.size(), std::string());
  for (const Robot& b : robots_) {
    if (!b.out_of_control()) continue;
    const RunawayZone z = runaway_zone(b, t_s);
    // Seen standing (stopped against a wall, say): a parked robot to the
    // planner and the separation checks, until the camera sees it move again.
    if (std::hypot(z.to.x - z.from.x, z.to.y - z.from.y) < 1e-9 && z.uncertainty_in < 1.0) continue;
    const std::string& bid = b.controlled.config.id;
    for (size_t i = 0; i < robots_.size(); ++i) {
      Robot& a = robots_[i];
      if (&a == &b || a.out_of_control() || a.controlled.driver->state() == roomba::DriverState::Failed) continue;
      const Pose2 here = current_pose(a);
      const Point2 pa{here.x, here.y};
      if (z.distance_to(pa) < z.half_width_in) {
        evade(a, b, z, t_s, report);
        continue;
      }
      if (!a.move || a.move->request.id == 0) continue;
      const double h = config_.halt_horizon_s;
      const Point2 ahead{pa.x + a.velocity_in_s.x * h, pa.y + a.velocity_in_s.y * h};
      if (z.distance_to(ahead) < z.half_width_in + 1.0)
        runaway_halt_[i] = "heading into the way of robot " + bid + " (out of control, may still be moving)";
    }
  }
}

// Points clear of the zone `a` could go to: square to the zone's axis on
// either side (at the reach, and a collision threshold farther, for when
// another robot stands or is bound there), behind the runaway, and
// straight ahead of `a` (no turn first). Quickest first: the turn at the
// rotate speed plus the distance at the evade speed.
std::vector<Point2> Controller::aside_candidates(const Robot& a, const Robot& b, const RunawayZone& z) const {
  const Pose2 here = current_pose(a);
  const Point2 pa{here.x, here.y};
  Point2 foot;
  const double d = segment_distance(pa, z.from, z.to, &foot);
  const double len = std::hypot(z.to.x - z.from.x, z.to.y - z.from.y);
  // Along the axis (for a standing runaway: from it towards `a`, else anything).
  double ux = len > 1e-9 ? (z.to.x - z.from.x) / len : 1.0, uy = len > 1e-9 ? (z.to.y - z.from.y) / len : 0.0;
  if (len <= 1e-9 && d > 0.5) ux = (pa.x - z.from.x) / d, uy = (pa.y - z.from.y) / d;
  double nx = -uy, ny = ux;  // away from the axis
  if (d > 0.5 && len > 1e-9) nx = (pa.x - foot.x) / d, ny = (pa.y - foot.y) / d;
  const double reach =
      z.half_width_in + kAsideClearanceIn + (z.uncertainty_in > 0 ? b.runaway_speed_in_s * kAsideLeadS : 0.0);
  std::vector<Point2> raw;
  for (const double extra : {0.0, config_.collision_threshold_in})
    for (const double side : {1.0, -1.0})
      raw.push_back({foot.x + side * nx * (reach + extra), foot.y + side * ny * (reach + extra)});
  raw.push_back({z.from.x - ux * reach, z.from.y - uy * reach});
  for (const double k : {0.5, 1.0, 1.5})
    raw.push_back({pa.x + std::cos(here.theta) * k * reach, pa.y + std::sin(here.theta) * k * reach});
  const double lo = a.controlled.config.radius_in + config_.margin_in;
  const double omega = config_.rotate_speed_mm_s / kHalfWheelBaseMm;  // rad/s turning in place
  const double v = std::min(kEvadeSpeedMmS, a.controlled.config.max_speed_mm_s) / kMmPerInch;
  std::vector<std::pair<double, Point2>> timed;
  for (Point2 c : raw) {
    c.x = std::clamp(c.x, lo, testbed_.width_in - lo);
    c.y = std::clamp(c.y, lo, testbed_.height_in - lo);
    if (z.distance_to(c) < z.half_width_in) continue;
    const double dist = std::hypot(c.x - pa.x, c.y - pa.y);
    const double turn = std::fabs(wrap_angle(std::atan2(c.y - pa.y, c.x - pa.x) - here.theta));
    const bool dup = std::any_of(timed.begin(), timed.end(), [&](const auto& e) {
      return std::hypot(e.second.x - c.x, e.second.y - c.y) < 2.0;
    });
    if (!dup) timed.push_back({turn / omega + dist / v, c});
  }
  std::sort(timed.begin(), timed.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
  std::vector<Point2> out;
  for (const auto& e : timed) out.push_back(e.second);
  return out;
}

// `a` stands (or drives) where the runaway `b` may come: it moves aside to
// the quickest point clear of the zone that a joint plan allows.
void Controller::evade(Robot& a, const Robot& b, const RunawayZone& z, double t_s, StepReport& report) {
  const std::string& aid = a.controlled.config.id;
  const std::string& bid = b.controlled.config.id;
  // On its way out (not halted, not left out of a joint plan since): let it go on.
  if (a.move && a.move->request.id == 0 && !a.halted && !a.move->stale &&
      z.distance_to(a.move->request.target) >= z.half_width_in)
    return;
  const std::string why = "in the way of robot " + bid + " (out of control, may still be moving)";
  const std::vector<Point2> candidates = aside_candidates(a, b, z);
  int tries = 0;
  for (const Point2& target : candidates) {
    if (++tries > kMaxAsideTries) break;
    const MoveRequest aside{0, aid, target, std::min(kEvadeSpeedMmS, a.controlled.config.max_speed_mm_s), t_s};
    planning::MultiRobotPlan plan = plan_jointly(a, aside, target, t_s);
    const planning::RobotSchedule* mine = plan.find(aid);
    if (!mine || !mine->ok) continue;
    if (a.move && a.move->request.id > 0) finish(a, t_s, {MoveEnd::KeptClear, why}, report);
    a.halted = false;
    commit(a, aside, plan, target, t_s, report);
    a.move->evading = true;
    report.events.push_back({t_s, aid, EventKind::Plan, "moves aside to " + at(target) + ": " + why});
    return;
  }
  for (size_t i = 0; i < robots_.size(); ++i)
    if (&robots_[i] == &a) runaway_halt_[i] = why + "; nowhere to move aside to";
}

}  // namespace mint::agent
