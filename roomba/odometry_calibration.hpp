#pragma once
// Odometry calibration (after Borenstein's UMBmark): what the encoders
// cannot see. Worn tyres make each wheel's effective diameter differ from
// the nominal one the firmware counts with, and the effective wheelbase
// from the nominal one; on a straight move that is a heading drift, on a
// turn an angle error. No amount of closed-loop control on odometry removes
// them, so they are measured once against an outside reference (the
// overhead camera) and the driver applies them to every sample.
#include <functional>

#include "mint/geometry.hpp"
#include "testbed/robot_model.hpp"

namespace mint::roomba {

// The testbed file's type (left_scale, right_scale, wheelbase_mm): measured here.
using testbed::OdometryCalibration;

// One calibration run: what the (uncalibrated) odometry measured, and where
// the outside reference saw the robot before and after.
struct CalibrationRun {
  double left_mm = 0;  // encoder travel of each wheel over the run (signed)
  double right_mm = 0;
  Pose2 reference_start;  // arena inches / radians, from the camera
  Pose2 reference_end;
  // The true heading change, unwrapped: the reference sees the end heading
  // only modulo a full turn, so a spin of several turns needs the number of
  // whole turns odometry counted to pick the right branch.
  double true_turn_rad(double odometry_turn_rad) const;
};

// Solves the three unknowns (left and right scale, wheelbase) from a
// straight run (forward distance and heading drift) and an in-place spin of
// at least one turn (true rotation). Linear in (left_scale, right_scale,
// wheelbase): 3 equations, 3 unknowns. Throws std::invalid_argument when
// the runs cannot determine them (a straight run shorter than 20 in, a spin
// under one turn, or a degenerate system), or the result is implausible
// (a scale off by more than 10 %, a wheelbase off by more than 10 %).
OdometryCalibration estimate_odometry_calibration(const CalibrationRun& straight, const CalibrationRun& spin,
                                                  double nominal_wheelbase_mm);

class Driver;

struct CalibrationMoves {
  double straight_in = 60.0;  // forward, then
  double spin_turns = 2.0;    // counter-clockwise in place
  double speed_mm_s = 100.0;  // gentle: no slip to mistake for tyre wear
};

// The calibration procedure on a robot that stands idle with room ahead:
// drives the two runs with `driver` (whose own calibration is ignored: it
// should be nominal), reading the outside reference (the camera) before
// and after each; `run_until_idle` lets time pass until the driver has no
// step left. Throws like estimate_odometry_calibration, or
// std::runtime_error if a run did not complete.
OdometryCalibration calibrate_odometry(Driver& driver, const std::function<Pose2()>& reference,
                                       const std::function<void()>& run_until_idle, const CalibrationMoves& moves = {});

}  // namespace mint::roomba
