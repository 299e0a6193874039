#pragma once
// What a roomba::Driver is told: protocol, mode, timeouts, ramps and
// tolerances. Shared by the driver and its parts (sensor link, step
// controller), so each can be read without the others.
#include "mint/geometry.hpp"
#include "roomba/odometry_calibration.hpp"
#include "roomba/robot_port.hpp"
#include "roomba/types.hpp"

namespace mint::roomba {

struct DriverConfig {
  Protocol protocol = Protocol::Sci;
  bool full_mode = false;  // safe mode (the robot stops itself on cliffs and wheel drops) unless set
  // OI only: odometry from a sensor stream (a frame every 15 ms) instead of
  // one QUERY_LIST per poll period.
  bool oi_stream = false;
  Pose2 initial_pose;            // odometry starts here (arena inches / radians)
  OdometryCalibration odometry;  // tyre wear measured against the camera (nominal: none)

  double poll_period_s = 0.025;       // one sensor request and control update per period
  double reply_timeout_s = 0.1;       // robot silent this long: failure
  double write_timeout_s = 0.1;       // bytes the link would not take for this long: failure
  double controller_timeout_s = 0.5;  // poll() gap while moving: stop and failure
  // A robot lost with its link still open (silent, garbled replies) may have
  // missed the stop sent on failing: poll() sends it again this often.
  double stop_retry_period_s = 0.25;
  // > 0: a drive command expires unless the control loop renews it within
  // this (Driver::renew_lease); the robot is then stopped. 0: never (virtual
  // time, where a hung loop stops the clock too).
  double command_lease_s = 0;
  double mode_command_gap_s = 0.05;  // between START / CONTROL / SAFE / FULL (spec: >= 20 ms)
  int max_corrupt_replies = 3;       // bad or short replies in a row before the link counts as broken

  double accel_mm_s2 = 150.0;                 // ramp up: below the wheels' grip, so no start slip
  double decel_mm_s2 = 250.0;                 // ramp down near the target
  double min_speed_mm_s = kMinDriveSpeedMmS;  // slowest commanded speed (the robot ignores |v| <= 10)
  double max_speed_mm_s = 500.0;
  double position_tolerance_in = 0.04;
  double angle_tolerance_rad = 0.003;    // SCI: at least 0.6 of its angle resolution (0.0047 rad)
  double max_turn_rate_rad_s = 0.35;     // steering authority while translating
  double heading_gain_per_s = 2.0;       // heading error -> turn rate
  double cross_track_gain_per_in = 0.3;  // lateral offset -> heading correction (rad per inch, atan-limited)
  double settle_timeout_s = 0.3;         // after a stop: wait this long at most for the wheels to stand still
};

}  // namespace mint::roomba
