// The per-cycle control: reading the drivers and the tracker, watching
// progress and separation, re-planning, the safety filter, and feeding each
// driver its next steps.
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "mobility-agent/controller.hpp"
#include "mobility-agent/controller_detail.hpp"
#include "testbed/robot_model.hpp"

namespace mint::agent {

using detail::at;
using detail::battery_text;
using detail::fmt;

namespace {

constexpr double kHalfWheelBaseMm = testbed::nominal_wheelbase_mm(testbed::Protocol::Sci) / 2.0;
constexpr double kMinRotateRad = 0.005;  // smaller heading changes are left to the translation's steering
// Closing speed that counts as driving at another robot: above the jitter of
// velocities differenced from tracked poses (a robot turning in place next
// to another must not halt itself), below any cruise speed (>= 10 mm/s).
constexpr double kClosingSpeedInS = 0.4;

// The outcome of a move whose driver failed: its hazard first, when it names one.
MoveReason driver_failure_reason(const std::string& why) {
  for (MoveEnd hazard : {MoveEnd::Cliff, MoveEnd::WheelDrop})
    if (why.find(move_end_name(hazard)) != std::string::npos) return {hazard, why};
  return {MoveEnd::RobotFailed, why};
}

}  // namespace

double Controller::route_progress_in(const std::string& id) const {
  const Robot* other = nullptr;
  for (const auto& r : robots_)
    if (r.controlled.config.id == id) other = &r;
  if (!other || !other->move) return HUGE_VAL;
  const Move& m = *other->move;
  const auto& steps = m.schedule.trajectory.steps();
  const Pose2 seen = current_pose(*other);
  double arc = 0.0;
  // Steps before next_step were sent to the driver; the last of them may
  // still be under way: its part is where the robot is along it.
  for (size_t i = 0; i < steps.size() && i < m.next_step; ++i) {
    const planning::Step& s = steps[i];
    if (s.kind != planning::StepKind::translate) continue;
    const double len = std::fabs(s.amount);
    if (i + 1 < m.next_step || len < 1e-9) {
      arc += len;
      continue;
    }
    const double ux = (s.to.x - s.from.x) / len, uy = (s.to.y - s.from.y) / len;
    arc += std::clamp((seen.x - s.from.x) * ux + (seen.y - s.from.y) * uy, 0.0, len);
  }
  return arc;
}

void Controller::feed(Robot& r, double now_s, StepReport& report) {
  if (!r.move || r.lost || r.halted) return;
  roomba::RobotPort& driver = *r.controlled.driver;
  if (driver.state() == roomba::DriverState::Failed) {
    finish(r, now_s, driver_failure_reason(driver.failure_reason()), report);
    return;
  }
  if (driver.state() != roomba::DriverState::Idle || driver.pending_steps() > 0) return;
  if (!r.pose) return;  // not seen yet: wait for the camera
  Move& m = *r.move;
  if (m.pause_until_s && *m.pause_until_s > now_s) return;

  const Pose2 here = r.pose->pose;
  const auto& steps = m.schedule.trajectory.steps();
  while (m.next_step < steps.size()) {
    const planning::Step& s = steps[m.next_step];
    if (s.kind == planning::StepKind::wait) {
      if (!m.pause_until_s) {
        m.pause_until_s = now_s + s.duration_s;
        report.events.push_back(
            {now_s, r.controlled.config.id, EventKind::Pause, fmt(s.duration_s) + " s: " + s.reason});
        return;
      }
      // The planned duration assumed the other robot keeps to its plan; it
      // is safe to go on only once the camera sees it past the conflict.
      if (!s.yield_to.empty() && route_progress_in(s.yield_to) < s.until_other_arc_in) return;
      m.pause_until_s.reset();
      ++m.next_step;
      report.events.push_back({now_s, r.controlled.config.id, EventKind::Resume,
                               s.yield_to.empty() ? "after the planned pause" : "robot " + s.yield_to + " has passed"});
      continue;
    }
    ++m.next_step;
    if (s.kind == planning::StepKind::rotate) continue;  // folded into the translation below
    // One segment, from where the camera sees the robot to the step's end.
    const Point2 target{s.to.x, s.to.y};
    const double d = std::hypot(target.x - here.x, target.y - here.y);
    const double turn = wrap_angle(std::atan2(target.y - here.y, target.x - here.x) - here.theta);
    if (std::fabs(turn) > kMinRotateRad) driver.enqueue_rotate(turn, config_.rotate_speed_mm_s);
    driver.enqueue_translate(d, m.request.speed_mm_s);
    report.events.push_back(
        {now_s, r.controlled.config.id, EventKind::Step,
         "rotate " + fmt(turn * 180.0 / kPi, 1) + " deg, translate " + fmt(d) + " in to " + at(target)});
    return;
  }

  if (m.blocked) return;  // at the nearest safe point: retry_blocked() tries again
  // Steps done: the camera decides whether the robot is there.
  const Point2 goal = m.request.target;
  const double err = std::hypot(goal.x - here.x, goal.y - here.y);
  if (err <= config_.arrival_tolerance_in || m.corrections >= config_.max_corrections) {
    finish(r, now_s, {MoveEnd::Arrived, ""}, report);
    return;
  }
  ++m.corrections;
  double turn = wrap_angle(std::atan2(goal.y - here.y, goal.x - here.x) - here.theta);
  double d = err;
  if (std::fabs(turn) > kPi / 2) {  // behind: back up rather than turn around
    turn = wrap_angle(turn - kPi);
    d = -err;
  }
  if (std::fabs(turn) > kMinRotateRad) driver.enqueue_rotate(turn, config_.rotate_speed_mm_s);
  driver.enqueue_translate(d, config_.correction_speed_mm_s);
  report.events.push_back(
      {now_s, r.controlled.config.id, EventKind::Correct,
       "camera sees the robot " + fmt(err, 3) + " in from its target; correction " + std::to_string(m.corrections)});
}

void Controller::observe(Robot& r, const tracker::RobotTrack& track, double t_s, StepReport& report) {
  const std::string& id = r.controlled.config.id;
  if (track.measured && !track.lost) {
    PoseReport p;
    p.robot = id;
    p.t_s = track.measured_at_s >= 0 ? track.measured_at_s : t_s;
    p.pose = track.pose;
    p.source = track.source;
    p.error_in = track.error_in;
    p.inliers = track.inliers;
    p.cameras = static_cast<int>(track.cameras.size());
    if (r.pose && p.t_s > r.pose->t_s) {
      const double dt = p.t_s - r.pose->t_s;
      r.velocity_in_s = {(p.pose.x - r.pose->pose.x) / dt, (p.pose.y - r.pose->pose.y) / dt};
      if (r.move) r.move->path_in += distance(p.pose, r.pose->pose);
    }
    if (r.move)
      r.move->closest_in = std::min(
          r.move->closest_in, std::hypot(p.pose.x - r.move->request.target.x, p.pose.y - r.move->request.target.y));
    r.pose = p;
    report.poses.push_back(p);
    r.controlled.driver->reset_pose(p.pose);  // the camera, not odometry, is the reference
    r.unseen_cycles = 0;
    r.seen_s = t_s;
    track_runaway(r, track, t_s, report);
    if (r.lost) {
      r.lost = false;
      report.events.push_back(
          {t_s, id, EventKind::Found, "tracked again with " + std::to_string(p.inliers) + " inliers"});
      if (!r.halted) r.controlled.driver->resume();
    }
    return;
  }
  const bool expected = r.move.has_value() || track.lost;
  if (!expected) {  // a static robot between rescans
    r.seen_s = t_s;
    return;
  }
  ++r.unseen_cycles;
  const double unseen_s = t_s - r.seen_s;
  // Counted in cycles and in time: one slow cycle (a wait for a full scan)
  // must not leave a robot driving blind.
  if (!r.lost && (r.unseen_cycles >= config_.lost_cycles || unseen_s >= config_.blind_pause_s)) {
    r.lost = true;
    r.velocity_in_s = {};
    r.controlled.driver->pause();
    report.events.push_back({t_s, id, EventKind::Lost,
                             "no pose for " + std::to_string(r.unseen_cycles) + " cycles, " + fmt(unseen_s) + " s (" +
                                 (track.reason.empty() ? "not found" : track.reason) + "): robot stopped"});
  }
  if (r.lost && r.move && unseen_s >= config_.lost_timeout_s)
    finish(r, t_s, {MoveEnd::Lost, "no pose for " + fmt(unseen_s, 1) + " s"}, report);
}

void Controller::read_driver(Robot& r, double t_s, StepReport& report) {
  read_driver_events(r, t_s, report);
  roomba::RobotPort& driver = *r.controlled.driver;
  for (const roomba::StepEvent& e : driver.drain_events()) {
    if (e.kind == roomba::StepEvent::Kind::Completed) r.progress_s = t_s;
    // The driver stops a translation on a bumper and cancels the rest; the
    // move cannot go on as planned (something is in the way).
    if (e.kind == roomba::StepEvent::Kind::Failed && r.move && driver.state() != roomba::DriverState::Failed &&
        e.reason.find("bumper") != std::string::npos)
      finish(r, t_s, {MoveEnd::Bump, e.reason}, report);
  }
  const auto battery = driver.battery();
  if (!battery || r.low_battery || battery->charge_mah >= config_.low_battery_fraction * battery->capacity_mah) return;
  r.low_battery = true;
  report.events.push_back({t_s, r.controlled.config.id, EventKind::Battery,
                           "battery low (" + battery_text(*battery) + ", below " +
                               fmt(100.0 * config_.low_battery_fraction, 0) +
                               " %): " + (r.move ? "finishes its move, then" : "it") + " takes no new move"});
}

void Controller::watch_progress(Robot& r, double t_s, StepReport& report) {
  const Pose2 here = current_pose(r);
  const roomba::RobotPort& driver = *r.controlled.driver;
  // Capped below a drivable speed by the safety filter: waiting for another robot.
  const bool driving = r.move && r.pose && !r.lost && !r.halted && !r.move->pause_until_s &&
                       driver.state() == roomba::DriverState::Moving &&
                       driver.speed_limit() >= roomba::kMinDriveSpeedMmS;
  const bool progressed = distance(here, r.progress_pose) > config_.stall_progress_in ||
                          std::fabs(wrap_angle(here.theta - r.progress_pose.theta)) > config_.stall_progress_rad;
  if (!driving || progressed) {
    r.progress_pose = here;
    r.progress_s = t_s;
    return;
  }
  if (t_s - r.progress_s < config_.stall_timeout_s) return;
  finish(r, t_s,
         {MoveEnd::NoProgress, "driven for " + fmt(t_s - r.progress_s, 1) + " s and still within " +
                                   fmt(config_.stall_progress_in) + " in of " +
                                   at({r.progress_pose.x, r.progress_pose.y})},
         report);
}

void Controller::replan(Robot& r, double t_s, const std::string& why, StepReport& report) {
  Move old = *r.move;
  report.events.push_back({t_s, r.controlled.config.id, EventKind::Replan, why});
  r.move.reset();
  r.controlled.driver->cancel_all();
  try {
    submit(old.request, t_s, report);
    r.move->path_in = old.path_in;
    r.move->corrections = old.corrections;
    r.move->closest_in = old.closest_in;
    if (old.blocked_since_s >= 0 && r.move->blocked_since_s < 0) {
      r.move->blocked_since_s = old.blocked_since_s;
      r.move->blocked_by = old.blocked_by;
    }
  } catch (const std::invalid_argument& e) {
    r.move = old;
    if (++r.move->failed_replans <= config_.max_failed_replans) {
      // Often passing: a robot halted next to another has no plan while that
      // one is still there, and does once it has moved on. Hold still (halted,
      // so the halt logic re-plans again after replan_after_halt_s) and
      // re-drive the interrupted segment when going on.
      if (r.move->next_step > 0 && !r.move->pause_until_s) --r.move->next_step;
      r.halted = true;
      r.halted_since_s = t_s;
      r.controlled.driver->pause();
      report.events.push_back({t_s, r.controlled.config.id, EventKind::Halt,
                               "cannot re-plan yet (" + std::to_string(r.move->failed_replans) + " of " +
                                   std::to_string(config_.max_failed_replans) + "): " + e.what()});
      return;
    }
    finish(r, t_s, {MoveEnd::CannotReplan, e.what()}, report);
  }
}

void Controller::monitor_separation(double t_s, StepReport& report) {
  const double h = config_.halt_horizon_s;
  // Where the robot would stand if halted now: the horizon, then half the
  // ramped stop's time at the current speed (its distance, v^2 / 2a).
  auto ahead = [&](const Robot& r) {
    const Pose2 p = current_pose(r);
    const double speed = std::hypot(r.velocity_in_s.x, r.velocity_in_s.y);
    const double t = h + 0.5 * speed * kMmPerInch / config_.halt_decel_mm_s2;
    return Point2{p.x + r.velocity_in_s.x * t, p.y + r.velocity_in_s.y * t};
  };
  std::vector<bool> must_halt(robots_.size(), false);
  std::vector<std::string> why(robots_.size());
  for (size_t i = 0; i < robots_.size(); ++i) {
    const Robot& a = robots_[i];
    if (!a.move || !a.pose) continue;
    // Leaving the arena?
    const Point2 pa = ahead(a);
    const double r = a.controlled.config.radius_in;
    if (pa.x < r || pa.y < r || pa.x > testbed_.width_in - r || pa.y > testbed_.height_in - r) {
      must_halt[i] = true;
      why[i] = "about to leave the arena at " + at(pa);
    }
    for (size_t j = 0; j < robots_.size(); ++j) {
      if (i == j || !robots_[j].pose) continue;
      const Robot& b = robots_[j];
      const Pose2 qa = current_pose(a), qb = current_pose(b);
      const double d_now = std::hypot(qa.x - qb.x, qa.y - qb.y);
      const Point2 pb = ahead(b);
      const double d_ahead = std::hypot(pa.x - pb.x, pa.y - pb.y);
      // a closes in on b by its own motion
      const double ux = (qb.x - qa.x) / std::max(d_now, 1e-9), uy = (qb.y - qa.y) / std::max(d_now, 1e-9);
      const double closing = a.velocity_in_s.x * ux + a.velocity_in_s.y * uy;
      if (std::min(d_now, d_ahead) < config_.collision_threshold_in && closing > kClosingSpeedInS) {
        must_halt[i] = true;
        why[i] = "predicted separation " + fmt(std::min(d_now, d_ahead)) + " in from robot " + b.controlled.config.id +
                 " (threshold " + fmt(config_.collision_threshold_in) + " in)";
      }
    }
    if (i < runaway_halt_.size() && !runaway_halt_[i].empty()) {
      must_halt[i] = true;
      why[i] = runaway_halt_[i];
    }
  }
  for (size_t i = 0; i < robots_.size(); ++i) {
    Robot& r = robots_[i];
    const std::string& id = r.controlled.config.id;
    if (must_halt[i] && !r.halted) {
      r.halted = true;
      r.halted_since_s = t_s;
      r.controlled.driver->pause();
      report.events.push_back({t_s, id, EventKind::Halt, why[i]});
    } else if (r.halted && !must_halt[i]) {
      // Clear when nobody is within the threshold any more.
      bool clear = true;
      for (size_t j = 0; j < robots_.size(); ++j) {
        if (i == j || !robots_[j].pose) continue;
        if (distance(current_pose(r), current_pose(robots_[j])) < config_.collision_threshold_in) clear = false;
      }
      const bool waited = t_s - r.halted_since_s > config_.replan_after_halt_s;
      // A stale schedule is re-planned at the re-plan pace too (its last try may just have failed).
      if ((clear && !(r.move && r.move->stale && !waited)) || waited) {
        r.halted = false;
        if (!r.move) continue;
        if (!clear || r.move->stale) {
          // Stuck, or its schedule is no longer part of the joint plan: plan
          // again from here around the others.
          replan(r, t_s, "halted for " + fmt(t_s - r.halted_since_s) + " s", report);
        } else {
          if (!r.lost) r.controlled.driver->resume();
          report.events.push_back({t_s, id, EventKind::Resume, "separation restored"});
        }
      }
    }
  }
}

void Controller::apply_safety_filter() {
  std::vector<Pose2> poses;
  std::vector<planning::Velocity> desired;
  for (const auto& r : robots_) {
    const Pose2 p = current_pose(r);
    poses.push_back(p);
    const double v = r.velocity_in_s.x * std::cos(p.theta) + r.velocity_in_s.y * std::sin(p.theta);
    desired.push_back({r.move ? v : 0.0, 0.0});
  }
  const auto result = safety_.filter_unicycle(poses, desired);
  for (size_t i = 0; i < robots_.size(); ++i) {
    roomba::RobotPort& driver = *robots_[i].controlled.driver;
    double limit = robots_[i].controlled.config.max_speed_mm_s;
    if (result.stopped && robots_[i].move) {
      limit = 0.0;
    } else if (result.modified[i] && robots_[i].move) {
      const auto& c = result.commands[i];
      limit = std::min(limit, std::fabs(c.v_in_s) * kMmPerInch + std::fabs(c.omega_rad_s) * kHalfWheelBaseMm);
    }
    if (std::fabs(driver.speed_limit() - limit) > 1e-9) driver.set_speed_limit(limit);
  }
}

void Controller::update(double t_s, const std::vector<tracker::RobotTrack>& tracks, StepReport& report) {
  for (auto& r : robots_) read_driver(r, t_s, report);
  for (const auto& track : tracks) {
    for (auto& r : robots_)
      if (r.controlled.config.id == track.robot_id) observe(r, track, t_s, report);
  }
  for (auto& r : robots_) watch_progress(r, t_s, report);
  for (auto& r : robots_) {
    if (!r.move || r.lost || r.halted || !r.pose) continue;
    // Off the plan? (only while translating: the plan's timing is not the robot's)
    const Move& m = *r.move;
    if (m.next_step > 0 && m.next_step <= m.schedule.trajectory.steps().size()) {
      const planning::Step& s = m.schedule.trajectory.steps()[m.next_step - 1];
      if (s.kind == planning::StepKind::translate) {
        // Distance of the robot from the segment it is driving.
        const double vx = s.to.x - s.from.x, vy = s.to.y - s.from.y;
        const double len2 = vx * vx + vy * vy;
        const Pose2 p = r.pose->pose;
        double u = len2 > 0 ? ((p.x - s.from.x) * vx + (p.y - s.from.y) * vy) / len2 : 0.0;
        u = std::clamp(u, 0.0, 1.0);
        const double off = std::hypot(p.x - (s.from.x + u * vx), p.y - (s.from.y + u * vy));
        if (off > config_.replan_deviation_in) replan(r, t_s, fmt(off) + " in off the planned segment", report);
      }
    }
  }
  keep_clear_of_runaways(t_s, report);
  monitor_separation(t_s, report);
  for (auto& r : robots_) retry_blocked(r, t_s, report);
  apply_safety_filter();
  for (auto& r : robots_) feed(r, t_s, report);
}

}  // namespace mint::agent
