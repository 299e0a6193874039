#pragma once
// The driver's step controller, pure: a step's goal, the odometry pose and
// the last wheel command in, the next wheel speeds out. No state, no I/O,
// no clock (the caller passes the time since the last update).
//
// Speed ramps up at accel_mm_s2 from standstill (no start slip) and down
// along sqrt(2 * decel * remaining) with a half-period look-ahead, never
// below min_speed_mm_s; a step ends ("settle") at the sample nearest its
// target; a reversal brakes first; a translation steers back onto its
// line (heading hold plus a cross-track term).
#include "mint/geometry.hpp"
#include "roomba/driver_config.hpp"

namespace mint::roomba {

// Where a started step should leave the robot.
struct StepGoal {
  bool rotate = false;
  double amount = 0;          // radians CCW / inches (negative: backwards)
  double speed_mm_s = 0;      // the step's own speed
  Pose2 goal;                 // absolute
  double remaining_turn = 0;  // rotate: radians still to turn (odometry)
};

// The wheel command of the previous update.
struct WheelState {
  double ramp_mm_s = 0;  // signed travel (translate) or wheel (rotate) speed of the ramp
  double left_mm_s = 0;  // as commanded (after the protocol's rounding)
  double right_mm_s = 0;
};

struct WheelCommand {
  bool settle = false;  // at the target (or stopped): wheels 0, let them come to rest
  double left_mm_s = 0;
  double right_mm_s = 0;
  double ramp_mm_s = 0;
};

class StepController {
 public:
  // `wheelbase_mm`: the effective one; `angle_tolerance_rad`: the
  // protocol's resolution taken into account.
  StepController(const DriverConfig& config, double wheelbase_mm, double angle_tolerance_rad);

  // Rotate: radians still to turn. Translate: inches still to go along the
  // step (negative = overshot); `lateral_in` (if given) the offset from the
  // line, left positive.
  double residual(const StepGoal& step, const Pose2& pose, double* lateral_in) const;
  double tolerance(const StepGoal& step) const;

  // One update toward the goal, speeds capped at `cap_mm_s` (> 0); `dt_s`
  // since the previous update.
  WheelCommand toward_goal(const StepGoal& step, const Pose2& pose, const WheelState& last, double cap_mm_s,
                           double dt_s) const;
  // One update of a ramped stop (pause, cancel), keeping the steering ratio.
  WheelCommand ramped_stop(const WheelState& last, double cap_mm_s, double dt_s) const;

 private:
  double profile(double remaining_mm, double direction, const WheelState& last, double cap, double dt) const;
  bool brake_for_reversal(double direction, const WheelState& last, double dt, WheelCommand& out) const;

  DriverConfig config_;
  double half_base_mm_;
  double angle_tolerance_;
};

}  // namespace mint::roomba
