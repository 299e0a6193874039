#include "roomba/odometry.hpp"

#include <cmath>
#include <cstdlib>

#include "roomba/packets.hpp"

namespace mint::roomba {

Odometry::Odometry(Protocol protocol, double wheelbase_mm, double mm_per_count, const OdometryCalibration& calibration,
                   const Pose2& start)
    : protocol_(protocol),
      wheelbase_mm_(wheelbase_mm),
      mm_per_count_(mm_per_count),
      calibration_(calibration),
      pose_(start) {}

void Odometry::restart_baseline() {
  have_encoders_ = false;
  baseline_ = true;
}

Odometry::Motion Odometry::apply(const SensorFrame& frame) {
  double left_mm = 0, right_mm = 0;
  if (protocol_ == Protocol::Sci) {
    const double distance = frame.get_or(pkt::kDistance, 0);
    const double angle = frame.get_or(pkt::kAngle, 0);  // (R - L) / 2 in mm
    left_mm = distance - angle;
    right_mm = distance + angle;
  } else {
    const std::int32_t l = frame.get_or(pkt::kLeftEncoder, 0), r = frame.get_or(pkt::kRightEncoder, 0);
    if (have_encoders_) {  // counts wrap at 16 bits
      left_mm = static_cast<std::int16_t>(static_cast<std::uint16_t>(l - last_left_counts_)) * mm_per_count_;
      right_mm = static_cast<std::int16_t>(static_cast<std::uint16_t>(r - last_right_counts_)) * mm_per_count_;
    }
    last_left_counts_ = l;
    last_right_counts_ = r;
    have_encoders_ = true;
  }
  if (baseline_) {
    baseline_ = false;
    left_mm = right_mm = 0;
  }
  left_mm *= calibration_.left_scale;
  right_mm *= calibration_.right_scale;
  travel_.left_mm += left_mm;
  travel_.right_mm += right_mm;

  Motion m;
  m.wheel_mm = std::abs(left_mm) + std::abs(right_mm);
  m.distance_mm = (left_mm + right_mm) / 2.0;
  m.dtheta_rad = (right_mm - left_mm) / wheelbase_mm_;
  const double mid = pose_.theta + m.dtheta_rad / 2.0;
  pose_.x += m.distance_mm * std::cos(mid) / kMmPerInch;
  pose_.y += m.distance_mm * std::sin(mid) / kMmPerInch;
  pose_.theta = wrap_angle(pose_.theta + m.dtheta_rad);
  return m;
}

}  // namespace mint::roomba
