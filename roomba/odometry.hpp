#pragma once
// Dead reckoning from the robot's own sensors: SCI distance/angle packets
// (read-and-clear) or OI wheel encoders (16-bit counters that wrap),
// scaled by the odometry calibration and integrated into a pose.
#include <cstdint>

#include "mint/geometry.hpp"
#include "roomba/odometry_calibration.hpp"
#include "roomba/sensors.hpp"
#include "roomba/types.hpp"

namespace mint::roomba {

// Each wheel's travel since the start, after the calibration scales: the
// raw data of an odometry calibration.
struct WheelTravel {
  double left_mm = 0;
  double right_mm = 0;
};

class Odometry {
 public:
  // `wheelbase_mm`: the effective one (calibrated, else nominal).
  Odometry(Protocol protocol, double wheelbase_mm, double mm_per_count, const OdometryCalibration& calibration,
           const Pose2& start);

  // What one sample moved the robot (already integrated into pose()).
  struct Motion {
    double distance_mm = 0;
    double dtheta_rad = 0;  // counter-clockwise
    double wheel_mm = 0;    // |left| + |right|: how much the wheels turned
  };
  Motion apply(const SensorFrame& frame);

  // After a handshake: the next sample only sets the encoder baseline.
  void restart_baseline();
  // Encoder counts from before are no reference any more (link restarted).
  void forget_encoders() { have_encoders_ = false; }

  const Pose2& pose() const { return pose_; }
  void reset(const Pose2& p) { pose_ = p; }
  const WheelTravel& wheel_travel() const { return travel_; }

 private:
  Protocol protocol_;
  double wheelbase_mm_;
  double mm_per_count_;
  OdometryCalibration calibration_;
  Pose2 pose_;
  WheelTravel travel_;
  bool have_encoders_ = false;
  bool baseline_ = true;  // the first sample only sets the baseline
  std::int32_t last_left_counts_ = 0, last_right_counts_ = 0;
};

}  // namespace mint::roomba
