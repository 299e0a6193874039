// Odometry calibration: the solver recovers known wheel scales and
// wheelbase exactly from synthetic runs, refuses runs that cannot determine
// them, and, run on a virtual Roomba with worn tyres, removes most of the
// placement error the encoders cannot see.
#include <cppunit/extensions/HelperMacros.h>

#include <cmath>
#include <stdexcept>

#include "roomba/lockstep.hpp"
#include "roomba/odometry_calibration.hpp"

using namespace mint;
using namespace mint::roomba;

namespace {

constexpr double kWheelbase = 258.0;

// What a robot with these true parameters shows: encoder travel (l, r) and
// the true pose change, for a straight run and a spin.
CalibrationRun synthetic_run(double l, double r, double left_scale, double right_scale, double wheelbase,
                             const Pose2& start) {
  const double tl = l * left_scale, tr = r * right_scale;
  const double forward_in = (tl + tr) / 2.0 / kMmPerInch;
  const double turn = (tr - tl) / wheelbase;
  CalibrationRun run;
  run.left_mm = l;
  run.right_mm = r;
  run.reference_start = start;
  // An arc: its chord leaves at the mid heading and is shorter by sin(h) / h.
  const double h = turn / 2.0, mid = start.theta + h;
  const double chord_in = std::fabs(h) < 1e-12 ? forward_in : forward_in * std::sin(h) / h;
  run.reference_end = {start.x + chord_in * std::cos(mid), start.y + chord_in * std::sin(mid),
                       wrap_angle(start.theta + turn)};
  return run;
}

// Ends a 40 in move at 200 mm/s; returns the true distance from the target.
double placement_error(const OdometryCalibration& odometry, unsigned seed) {
  VirtualClock clock;
  VirtualRoombaConfig robot;
  robot.seed = seed;
  robot.start = {20, 20, 0.0};
  robot.noise.wheel_diameter_sigma = 0.006;  // badly worn: 3x the default
  robot.noise.wheelbase_sigma = 0.01;
  DriverConfig driver;
  driver.protocol = Protocol::Oi;
  driver.initial_pose = robot.start;
  driver.odometry = odometry;
  VirtualRobotLink link(clock, robot, driver);
  link.advance_to(0.3);
  link.driver().enqueue_translate(40.0, 200.0);
  for (double t = 0.35; t < 20 && link.driver().pending_steps() > 0; t += 0.05) link.advance_to(t);
  link.advance_to(clock.now() + 0.5);
  return distance(link.robot().true_pose(), Pose2{60, 20, 0});
}

OdometryCalibration calibrate_on_virtual_roomba(unsigned seed) {
  VirtualClock clock;
  VirtualRoombaConfig robot;
  robot.seed = seed;
  robot.start = {20, 20, 0.0};
  robot.noise.wheel_diameter_sigma = 0.006;
  robot.noise.wheelbase_sigma = 0.01;
  DriverConfig driver;
  driver.protocol = Protocol::Oi;
  driver.initial_pose = robot.start;
  VirtualRobotLink link(clock, robot, driver);
  link.advance_to(0.3);
  return calibrate_odometry(
      link.driver(), [&] { return link.robot().true_pose(); },
      [&] {
        for (double t = clock.now(); t < 60 && link.driver().pending_steps() > 0; t += 0.05) link.advance_to(t);
        link.advance_to(clock.now() + 0.5);
      });
}

}  // namespace

class OdometryCalibrationTest : public CppUnit::TestFixture {
  CPPUNIT_TEST_SUITE(OdometryCalibrationTest);
  CPPUNIT_TEST(recovers_known_scales_and_wheelbase);
  CPPUNIT_TEST(refuses_runs_that_cannot_determine_it);
  CPPUNIT_TEST(driver_rejects_implausible_calibration);
  CPPUNIT_TEST(removes_the_error_encoders_cannot_see);
  CPPUNIT_TEST_SUITE_END();

 public:
  void recovers_known_scales_and_wheelbase() {
    const double sl = 0.994, sr = 1.003, wb = 262.5;
    const CalibrationRun straight = synthetic_run(1524.0, 1524.0, sl, sr, wb, {10, 10, 0.4});
    // Two turns: the reference sees the end heading only modulo a turn.
    const double a = 2.0 * 2.0 * M_PI * kWheelbase / 2.0;
    const CalibrationRun spin = synthetic_run(-a, a, sl, sr, wb, {40, 30, -1.0});
    const OdometryCalibration c = estimate_odometry_calibration(straight, spin, kWheelbase);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(sl, c.left_scale, 1e-9);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(sr, c.right_scale, 1e-9);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(wb, c.wheelbase_mm, 1e-6);
  }

  void refuses_runs_that_cannot_determine_it() {
    const double a = 2.0 * M_PI * kWheelbase / 2.0;
    const CalibrationRun spin = synthetic_run(-a, a, 1, 1, kWheelbase, {});
    const CalibrationRun short_straight = synthetic_run(250, 250, 1, 1, kWheelbase, {});
    CPPUNIT_ASSERT_THROW(estimate_odometry_calibration(short_straight, spin, kWheelbase), std::invalid_argument);
    const CalibrationRun straight = synthetic_run(1500, 1500, 1, 1, kWheelbase, {});
    const CalibrationRun half_spin = synthetic_run(-a / 2, a / 2, 1, 1, kWheelbase, {});
    CPPUNIT_ASSERT_THROW(estimate_odometry_calibration(straight, half_spin, kWheelbase), std::invalid_argument);
    // A reference that saw the robot go half as far: a 2x scale is no tyre wear.
    CalibrationRun slipped = straight;
    slipped.reference_end.x = slipped.reference_start.x + 1500 / kMmPerInch / 2;
    CPPUNIT_ASSERT_THROW(estimate_odometry_calibration(slipped, spin, kWheelbase), std::invalid_argument);
  }

  void driver_rejects_implausible_calibration() {
    VirtualClock clock;
    DriverConfig driver;
    driver.odometry.left_scale = 1.5;
    CPPUNIT_ASSERT_THROW(VirtualRobotLink(clock, VirtualRoombaConfig{}, driver), std::invalid_argument);
    driver.odometry = {};
    driver.odometry.wheelbase_mm = 100.0;
    CPPUNIT_ASSERT_THROW(VirtualRobotLink(clock, VirtualRoombaConfig{}, driver), std::invalid_argument);
  }

  void removes_the_error_encoders_cannot_see() {
    for (unsigned seed : {3u, 11u}) {
      const OdometryCalibration c = calibrate_on_virtual_roomba(seed);
      const double before = placement_error({}, seed), after = placement_error(c, seed);
      CPPUNIT_ASSERT_MESSAGE("seed " + std::to_string(seed) + ": uncalibrated " + std::to_string(before) +
                                 " in, calibrated " + std::to_string(after) + " in",
                             after < 0.15 && after < before / 2);
    }
  }
};

CPPUNIT_TEST_SUITE_REGISTRATION(OdometryCalibrationTest);
