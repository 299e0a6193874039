#include "roomba/odometry_calibration.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Dense>

#include "roomba/driver.hpp"

namespace mint::roomba {
namespace {

constexpr double kTwoPi = 2.0 * M_PI;
constexpr double kMinStraightMm = 20.0 * kMmPerInch;

void check_plausible(double value, double nominal, const char* what) {
  if (!std::isfinite(value) || std::fabs(value / nominal - 1.0) > 0.10)
    throw std::invalid_argument(std::string("odometry calibration: implausible ") + what + " " + std::to_string(value) +
                                " (nominal " + std::to_string(nominal) + "): check the calibration runs");
}

}  // namespace

double CalibrationRun::true_turn_rad(double odometry_turn_rad) const {
  const double seen = wrap_angle(reference_end.theta - reference_start.theta);
  // The branch of seen + 2 pi k nearest to what odometry counted.
  return seen + kTwoPi * std::round((odometry_turn_rad - seen) / kTwoPi);
}

OdometryCalibration estimate_odometry_calibration(const CalibrationRun& straight, const CalibrationRun& spin,
                                                  double nominal_wheelbase_mm) {
  const double straight_mm = (straight.left_mm + straight.right_mm) / 2.0;
  if (std::fabs(straight_mm) < kMinStraightMm)
    throw std::invalid_argument("odometry calibration: the straight run must be at least 20 in (odometry measured " +
                                std::to_string(straight_mm / kMmPerInch) + " in)");
  const double spin_turn = (spin.right_mm - spin.left_mm) / nominal_wheelbase_mm;
  if (std::fabs(spin_turn) < kTwoPi * 0.99)
    throw std::invalid_argument("odometry calibration: the spin must turn at least once (odometry measured " +
                                std::to_string(spin_turn * 180.0 / M_PI) + " deg)");

  // Straight run: the heading drift, and the travel. Worn tyres bend the
  // path into an arc of that drift; its length is the chord times h / sin h
  // (h = half the drift), signed by the direction along the start heading.
  const double drift = straight.true_turn_rad((straight.right_mm - straight.left_mm) / nominal_wheelbase_mm);
  const double dx = straight.reference_end.x - straight.reference_start.x;
  const double dy = straight.reference_end.y - straight.reference_start.y;
  const double along = dx * std::cos(straight.reference_start.theta) + dy * std::sin(straight.reference_start.theta);
  const double half = drift / 2.0;
  const double arc_per_chord = std::fabs(half) < 1e-9 ? 1.0 : half / std::sin(half);
  const double forward_mm = kMmPerInch * std::copysign(std::hypot(dx, dy) * arc_per_chord, along);
  const double turn = spin.true_turn_rad(spin_turn);

  // Unknowns (left_scale, right_scale, wheelbase):
  //   L1 sl + R1 sr            = 2 F      (straight: forward travel)
  //  -L1 sl + R1 sr - drift w  = 0        (straight: heading change)
  //  -L2 sl + R2 sr - turn w   = 0        (spin: rotation)
  Eigen::Matrix3d a;
  a << straight.left_mm, straight.right_mm, 0.0,     //
      -straight.left_mm, straight.right_mm, -drift,  //
      -spin.left_mm, spin.right_mm, -turn;
  const Eigen::Vector3d b(2.0 * forward_mm, 0.0, 0.0);
  const Eigen::FullPivLU<Eigen::Matrix3d> lu(a);
  if (lu.rank() < 3) throw std::invalid_argument("odometry calibration: the runs do not determine the calibration");
  const Eigen::Vector3d x = lu.solve(b);

  OdometryCalibration c;
  c.left_scale = x[0];
  c.right_scale = x[1];
  c.wheelbase_mm = x[2];
  check_plausible(c.left_scale, 1.0, "left wheel scale");
  check_plausible(c.right_scale, 1.0, "right wheel scale");
  check_plausible(c.wheelbase_mm, nominal_wheelbase_mm, "wheelbase");
  return c;
}

OdometryCalibration calibrate_odometry(Driver& driver, const std::function<Pose2()>& reference,
                                       const std::function<void()>& run_until_idle, const CalibrationMoves& moves) {
  if (!driver.config().odometry.is_nominal())
    throw std::invalid_argument("odometry calibration: the driver must run with nominal odometry");
  auto record = [&](const char* what, const std::function<void()>& enqueue) {
    CalibrationRun run;
    const Driver::WheelTravel before = driver.wheel_travel();
    run.reference_start = reference();
    enqueue();
    run_until_idle();
    if (driver.state() != DriverState::Idle || driver.pending_steps() > 0)
      throw std::runtime_error(std::string("odometry calibration: the ") + what + " run did not complete (driver " +
                               to_string(driver.state()) + (driver.failure_reason().empty() ? "" : ": ") +
                               driver.failure_reason() + ")");
    run.reference_end = reference();
    const Driver::WheelTravel after = driver.wheel_travel();
    run.left_mm = after.left_mm - before.left_mm;
    run.right_mm = after.right_mm - before.right_mm;
    return run;
  };
  const CalibrationRun straight =
      record("straight", [&] { driver.enqueue_translate(moves.straight_in, moves.speed_mm_s); });
  const CalibrationRun spin =
      record("spin", [&] { driver.enqueue_rotate(moves.spin_turns * kTwoPi, moves.speed_mm_s); });
  return estimate_odometry_calibration(straight, spin, geometry_of(driver.config().protocol).wheelbase_mm);
}

}  // namespace mint::roomba
