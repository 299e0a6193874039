#include "roomba/step_controller.hpp"

#include <algorithm>
#include <cmath>

namespace mint::roomba {
namespace {

constexpr double kSteerMinRemainingMm = 25;  // no steering in the last inch (it would only wiggle)
constexpr double kMinSteerRadiusMm = 300;    // gentle curves only while translating

double sign_of(double v) { return v < 0 ? -1.0 : 1.0; }

WheelCommand settle() {
  WheelCommand c;
  c.settle = true;
  return c;
}

WheelCommand scaled(const WheelState& last, double scale, double ramp) {
  WheelCommand c;
  c.left_mm_s = last.left_mm_s * scale;
  c.right_mm_s = last.right_mm_s * scale;
  c.ramp_mm_s = ramp;
  return c;
}

}  // namespace

StepController::StepController(const DriverConfig& config, double wheelbase_mm, double angle_tolerance_rad)
    : config_(config), half_base_mm_(wheelbase_mm / 2.0), angle_tolerance_(angle_tolerance_rad) {}

double StepController::residual(const StepGoal& s, const Pose2& pose, double* lateral) const {
  if (s.rotate) {
    if (lateral) *lateral = 0;
    return s.remaining_turn;
  }
  const double ux = std::cos(s.goal.theta), uy = std::sin(s.goal.theta);
  const double dx = s.goal.x - pose.x, dy = s.goal.y - pose.y;
  if (lateral) *lateral = ux * (-dy) - uy * (-dx);  // cross(u, pose - goal): left positive
  return sign_of(s.amount) * (dx * ux + dy * uy);
}

double StepController::tolerance(const StepGoal& s) const {
  return s.rotate ? angle_tolerance_ : config_.position_tolerance_in;
}

// Speed along the remaining way: ramp down to stop at the target, ramp up
// gently from standstill, never below the speed the robot still obeys.
double StepController::profile(double remaining_mm, double direction, const WheelState& last, double cap,
                               double dt) const {
  const double lookahead = std::abs(last.ramp_mm_s) * config_.poll_period_s * 0.5;
  double v = std::sqrt(2.0 * config_.decel_mm_s2 * std::max(0.0, remaining_mm - lookahead));
  v = std::min(v, cap);
  const bool same_direction = last.ramp_mm_s * direction > 0;
  const double current = same_direction ? std::abs(last.ramp_mm_s) : 0.0;
  v = std::min(v, std::max(config_.min_speed_mm_s, current + config_.accel_mm_s2 * dt));
  if (v < config_.min_speed_mm_s) v = std::min(config_.min_speed_mm_s, cap);
  return v;
}

// Asked to go the other way while moving: slow down first, no slamming
// into reverse. True (and `out` set) while braking.
bool StepController::brake_for_reversal(double direction, const WheelState& last, double dt, WheelCommand& out) const {
  if (last.ramp_mm_s * direction >= 0 || std::abs(last.ramp_mm_s) <= config_.min_speed_mm_s) return false;
  const double v = std::abs(last.ramp_mm_s) - config_.decel_mm_s2 * dt;
  if (v < config_.min_speed_mm_s) {
    out = WheelCommand{};
    return true;
  }
  const double scale = v / std::abs(last.ramp_mm_s);
  out = scaled(last, scale, last.ramp_mm_s * scale);
  return true;
}

WheelCommand StepController::ramped_stop(const WheelState& last, double cap, double dt) const {
  const double v = std::max(0.0, std::abs(last.ramp_mm_s) - config_.decel_mm_s2 * dt);
  if (v < config_.min_speed_mm_s || cap <= 0) return settle();
  return scaled(last, v / std::abs(last.ramp_mm_s), sign_of(last.ramp_mm_s) * v);
}

WheelCommand StepController::toward_goal(const StepGoal& s, const Pose2& pose, const WheelState& last, double cap,
                                         double dt) const {
  // Stop at the sample nearest the target: within tolerance, or closer
  // than half of what the next period would cover.
  const double travel_next_mm = std::abs(last.ramp_mm_s) * config_.poll_period_s;
  WheelCommand c;
  if (s.rotate) {
    const double error = s.remaining_turn;
    if (std::abs(error) < std::max(angle_tolerance_, 0.5 * travel_next_mm / half_base_mm_)) return settle();
    const double direction = sign_of(error);
    if (brake_for_reversal(direction, last, dt, c)) return c;
    c.ramp_mm_s = direction * profile(std::abs(error) * half_base_mm_, direction, last, cap, dt);
    c.left_mm_s = -c.ramp_mm_s;
    c.right_mm_s = c.ramp_mm_s;
    return c;
  }
  double lateral = 0;
  const double remaining_in = residual(s, pose, &lateral);
  if (std::abs(remaining_in) * kMmPerInch < std::max(config_.position_tolerance_in * kMmPerInch, 0.5 * travel_next_mm))
    return settle();
  const double direction = sign_of(s.amount) * sign_of(remaining_in);  // +1: forward along the heading
  if (brake_for_reversal(direction, last, dt, c)) return c;
  const double remaining_mm = std::abs(remaining_in) * kMmPerInch;
  const double v = profile(remaining_mm, direction, last, cap, dt);
  c.ramp_mm_s = direction * v;
  double omega = 0;
  if (remaining_mm > kSteerMinRemainingMm && v > config_.min_speed_mm_s) {
    const double heading = s.goal.theta - direction * std::atan(config_.cross_track_gain_per_in * lateral);
    omega = config_.heading_gain_per_s * wrap_angle(heading - pose.theta);
    const double max_omega = std::min(config_.max_turn_rate_rad_s, v / kMinSteerRadiusMm);
    omega = std::clamp(omega, -max_omega, max_omega);
  }
  c.left_mm_s = c.ramp_mm_s - omega * half_base_mm_;
  c.right_mm_s = c.ramp_mm_s + omega * half_base_mm_;
  return c;
}

}  // namespace mint::roomba
