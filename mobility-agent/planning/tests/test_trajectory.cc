// Time parameterization: speed/accel limits, ramp shape, turn-then-drive
// steps, pauses, and that commanded velocities reproduce the planned poses.
#include <cppunit/extensions/HelperMacros.h>

#include <cmath>
#include <stdexcept>

#include "mobility-agent/planning/tests/planning_test_support.hpp"
#include "mobility-agent/planning/trajectory.hpp"

using namespace mint;
using namespace mint::agent::planning;
using namespace mint::agent::planning::testing;

namespace {

MotionLimits limits() {
  MotionLimits m;
  m.accel_mm_s2 = 150.0;
  m.decel_mm_s2 = 250.0;
  m.max_speed_mm_s = 200.0;
  m.rotate_speed_mm_s = 100.0;
  return m;
}

}  // namespace

class TrajectoryTest : public CppUnit::TestFixture {
  CPPUNIT_TEST_SUITE(TrajectoryTest);
  CPPUNIT_TEST(trapezoid_respects_speed_and_accel_and_ramps_linearly);
  CPPUNIT_TEST(short_move_is_a_triangle_below_max_speed);
  CPPUNIT_TEST(segments_become_turn_then_drive);
  CPPUNIT_TEST(commanded_velocities_reproduce_the_planned_poses);
  CPPUNIT_TEST(pause_inside_a_segment_stops_there);
  CPPUNIT_TEST(arc_and_time_lookups_agree);
  CPPUNIT_TEST(bad_limits_are_rejected_by_name);
  CPPUNIT_TEST_SUITE_END();

 public:
  void trapezoid_respects_speed_and_accel_and_ramps_linearly() {
    const double vmax = 200.0 / kMmPerInch, accel = 150.0 / kMmPerInch, decel = 250.0 / kMmPerInch;
    const SpeedProfile p = SpeedProfile::make(50.0, vmax, accel, decel);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(vmax, p.peak, 1e-12);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(vmax / accel, p.up_s, 1e-12);    // gentle start: 1.33 s
    CPPUNIT_ASSERT_DOUBLES_EQUAL(vmax / decel, p.down_s, 1e-12);  // firmer stop: 0.8 s
    CPPUNIT_ASSERT(p.cruise_s > 0.0);
    const double dt = 1e-3;
    double prev_v = 0.0, prev_s = 0.0;
    for (double t = dt; t <= p.duration() + dt; t += dt) {
      const double v = p.speed_at(t), s = p.position_at(t);
      CPPUNIT_ASSERT(v <= vmax + 1e-12);
      if (v >= prev_v) {
        CPPUNIT_ASSERT(v - prev_v <= accel * dt + 1e-9);  // ramp up no faster than accel
      } else {
        CPPUNIT_ASSERT(prev_v - v <= decel * dt + 1e-9);  // ramp down no faster than decel
      }
      CPPUNIT_ASSERT(s + 1e-12 >= prev_s);                                            // never backwards
      CPPUNIT_ASSERT(std::abs((s - prev_s) / dt - 0.5 * (v + prev_v)) < decel * dt);  // position integrates speed
      prev_v = v;
      prev_s = s;
    }
    // Ramp shape: linear up, flat, linear down.
    CPPUNIT_ASSERT_DOUBLES_EQUAL(0.5 * vmax, p.speed_at(0.5 * p.up_s), 1e-9);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(0.25 * vmax, p.speed_at(0.25 * p.up_s), 1e-9);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(vmax, p.speed_at(p.up_s + 0.5 * p.cruise_s), 1e-12);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(0.5 * vmax, p.speed_at(p.duration() - 0.5 * p.down_s), 1e-9);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(50.0, p.position_at(p.duration()), 1e-12);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(0.0, p.speed_at(p.duration()), 1e-12);
  }

  void short_move_is_a_triangle_below_max_speed() {
    const double vmax = 200.0 / kMmPerInch, accel = 150.0 / kMmPerInch, decel = 250.0 / kMmPerInch;
    const SpeedProfile p = SpeedProfile::make(2.0, vmax, accel, decel);
    CPPUNIT_ASSERT(p.peak < vmax);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(0.0, p.cruise_s, 1e-12);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(2.0, p.position_at(p.duration()), 1e-12);
    // Peak reached where the ramp-up and ramp-down distances add up to the move.
    CPPUNIT_ASSERT_DOUBLES_EQUAL(2.0, 0.5 * p.peak * p.peak * (1.0 / accel + 1.0 / decel), 1e-12);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(p.peak, p.speed_at(p.up_s), 1e-9);
  }

  void segments_become_turn_then_drive() {
    Route r;
    r.waypoints = {{10, 10}, {40, 10}, {40, 50}};
    const Trajectory t = Trajectory::from_route({10, 10, kPi / 2}, r, limits(), 5.0);
    const auto& s = t.steps();
    CPPUNIT_ASSERT_EQUAL(size_t{4}, s.size());
    CPPUNIT_ASSERT(s[0].kind == StepKind::rotate);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(-kPi / 2, s[0].amount, 1e-12);  // clockwise to face +x
    CPPUNIT_ASSERT(s[1].kind == StepKind::translate);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(30.0, s[1].amount, 1e-12);
    CPPUNIT_ASSERT(s[2].kind == StepKind::rotate);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(kPi / 2, s[2].amount, 1e-12);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(40.0, s[3].amount, 1e-12);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(5.0, s[0].t_start_s, 1e-12);
    for (size_t i = 1; i < s.size(); ++i) CPPUNIT_ASSERT_DOUBLES_EQUAL(s[i - 1].t_end_s(), s[i].t_start_s, 1e-12);
    // Turn in place: wheels at most rotate_speed, so omega <= v_wheel / (wheelbase / 2).
    const double omega_max = (100.0 / kMmPerInch) / (0.5 * 258.0 / kMmPerInch);
    for (double tt = 5.0; tt < t.end_s(); tt += 0.01) {
      const Velocity v = t.command_at(tt);
      CPPUNIT_ASSERT(std::abs(v.omega_rad_s) <= omega_max + 1e-9);
      CPPUNIT_ASSERT(v.v_in_s <= 200.0 / kMmPerInch + 1e-9);
      CPPUNIT_ASSERT(v.omega_rad_s == 0.0 || v.v_in_s == 0.0);  // never both at once
    }
    const Pose2 end = t.pose_at(t.end_s() + 10.0);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(40.0, end.x, 1e-9);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(50.0, end.y, 1e-9);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(kPi / 2, end.theta, 1e-9);
    const Pose2 before = t.pose_at(0.0);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(kPi / 2, before.theta, 1e-12);
  }

  void commanded_velocities_reproduce_the_planned_poses() {
    Route r;
    r.waypoints = {{20, 20}, {60, 35}, {90, 90}, {30, 100}};
    const Trajectory t = Trajectory::from_route({20, 20, 2.0}, r, limits(), 0.0);
    const SimResult sim = simulate({&t}, {{20, 20, 2.0}}, 0.0, t.end_s() + 0.1, 144, 120, 0.001);
    CPPUNIT_ASSERT(sim.max_pose_divergence < 0.05);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(30.0, sim.final_poses[0].x, 0.05);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(100.0, sim.final_poses[0].y, 0.05);
  }

  void pause_inside_a_segment_stops_there() {
    Route r;
    r.waypoints = {{10, 10}, {70, 10}};
    r.pauses = {{25.0, 3.0, "yield to robot r1", "r1", 12.0}};
    const Trajectory t = Trajectory::from_route({10, 10, 0.0}, r, limits(), 0.0);
    const auto& s = t.steps();
    CPPUNIT_ASSERT_EQUAL(size_t{3}, s.size());
    CPPUNIT_ASSERT(s[0].kind == StepKind::translate);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(25.0, s[0].amount, 1e-9);
    CPPUNIT_ASSERT(s[1].kind == StepKind::wait);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(3.0, s[1].duration_s, 1e-12);
    CPPUNIT_ASSERT_EQUAL(std::string("yield to robot r1"), s[1].reason);
    CPPUNIT_ASSERT_EQUAL(std::string("r1"), s[1].yield_to);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(12.0, s[1].until_other_arc_in, 1e-12);
    CPPUNIT_ASSERT_EQUAL(0, s[1].pause_index);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(35.0, s[1].from.x, 1e-9);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(35.0, s[2].amount, 1e-9);
    const double mid_wait = s[1].t_start_s + 1.5;
    CPPUNIT_ASSERT_DOUBLES_EQUAL(35.0, t.pose_at(mid_wait).x, 1e-9);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(0.0, t.command_at(mid_wait).v_in_s, 1e-12);
    // A pause at the start is a wait before anything moves.
    r.pauses = {{0.0, 2.0, "let r0 go first", "", 0.0}};
    const Trajectory w = Trajectory::from_route({10, 10, 1.0}, r, limits(), 0.0);
    CPPUNIT_ASSERT(w.steps()[0].kind == StepKind::wait);
    CPPUNIT_ASSERT(w.steps()[1].kind == StepKind::rotate);
  }

  void arc_and_time_lookups_agree() {
    Route r;
    r.waypoints = {{10, 10}, {50, 10}, {50, 40}};
    const Trajectory t = Trajectory::from_route({10, 10, 0.0}, r, limits(), 1.0);
    for (double s : {0.5, 10.0, 39.9, 40.0, 55.0, 69.9}) {
      const double when = t.time_at_arc(s);
      CPPUNIT_ASSERT_DOUBLES_EQUAL(s, t.arc_at(when), 1e-6);
      const Point2 at = r.point_at_arc(s);
      CPPUNIT_ASSERT(distance(at, {t.pose_at(when).x, t.pose_at(when).y}) < 1e-5);
    }
    CPPUNIT_ASSERT_DOUBLES_EQUAL(70.0, t.arc_at(t.end_s()), 1e-9);
  }

  void bad_limits_are_rejected_by_name() {
    MotionLimits m = limits();
    m.accel_mm_s2 = 0.0;
    try {
      m.validate();
      CPPUNIT_FAIL("zero acceleration accepted");
    } catch (const std::invalid_argument& e) {
      CPPUNIT_ASSERT(std::string(e.what()).find("accel_mm_s2") != std::string::npos);
    }
    Route r;
    CPPUNIT_ASSERT_THROW(Trajectory::from_route({}, r, limits(), 0.0), std::invalid_argument);
  }
};

CPPUNIT_TEST_SUITE_REGISTRATION(TrajectoryTest);
