// The pure step controller (roomba/step_controller.hpp) on its own: pose,
// goal and last command in, wheel speeds out. Closing the loop on an ideal
// unicycle, a translation and a rotation end within tolerance without
// overshooting, starts ramp at accel_mm_s2, a reversal brakes before it
// reverses, a ramped stop keeps the steering ratio, and a robot off its
// line steers back toward it.
#include <cppunit/extensions/HelperMacros.h>

#include <cmath>

#include "roomba/step_controller.hpp"
#include "roomba/types.hpp"

using namespace mint;
using namespace mint::roomba;

namespace {

constexpr double kWheelbase = 258.0;

StepGoal translate_goal(const Pose2& from, double inches, double speed) {
  StepGoal g;
  g.amount = inches;
  g.speed_mm_s = speed;
  g.goal = {from.x + inches * std::cos(from.theta), from.y + inches * std::sin(from.theta), from.theta};
  return g;
}

// An exact robot executing wheel speeds for dt.
void move(Pose2& p, const WheelCommand& c, double dt, StepGoal* turn) {
  const double d_mm = (c.left_mm_s + c.right_mm_s) / 2.0 * dt;
  const double dtheta = (c.right_mm_s - c.left_mm_s) / kWheelbase * dt;
  p.x += d_mm * std::cos(p.theta + dtheta / 2) / kMmPerInch;
  p.y += d_mm * std::sin(p.theta + dtheta / 2) / kMmPerInch;
  p.theta = wrap_angle(p.theta + dtheta);
  if (turn) turn->remaining_turn -= dtheta;
}

WheelState state_of(const WheelCommand& c) { return {c.ramp_mm_s, c.left_mm_s, c.right_mm_s}; }

}  // namespace

class StepControllerTest : public CppUnit::TestFixture {
  CPPUNIT_TEST_SUITE(StepControllerTest);
  CPPUNIT_TEST(translation_ends_on_target_with_a_ramped_start);
  CPPUNIT_TEST(rotation_ends_within_tolerance);
  CPPUNIT_TEST(reversal_brakes_first);
  CPPUNIT_TEST(ramped_stop_keeps_the_steering_ratio);
  CPPUNIT_TEST(off_the_line_steers_back);
  CPPUNIT_TEST_SUITE_END();

  DriverConfig config_;
  StepController controller_{config_, kWheelbase, config_.angle_tolerance_rad};

 public:
  void translation_ends_on_target_with_a_ramped_start() {
    Pose2 p{10, 10, 0.3};
    const StepGoal g = translate_goal(p, 30, 200);
    const double dt = config_.poll_period_s;
    WheelState last;
    WheelCommand first = controller_.toward_goal(g, p, last, 200, dt);
    // From standstill: min speed or accel * dt, whichever is larger, never the step's 200.
    CPPUNIT_ASSERT_DOUBLES_EQUAL(std::max(config_.min_speed_mm_s, config_.accel_mm_s2 * dt), first.ramp_mm_s, 1e-9);
    int updates = 0;
    double fastest = 0;
    for (WheelCommand c = first; !c.settle && updates < 2000; ++updates) {
      move(p, c, dt, nullptr);
      last = state_of(c);
      fastest = std::max(fastest, std::abs(c.ramp_mm_s));
      c = controller_.toward_goal(g, p, last, 200, dt);
    }
    CPPUNIT_ASSERT(updates < 2000);
    CPPUNIT_ASSERT(fastest <= 200 + 1e-9);
    CPPUNIT_ASSERT(fastest > 190);  // reached cruising speed on a 30 in run
    double lateral = 0;
    const double left = controller_.residual(g, p, &lateral);
    CPPUNIT_ASSERT(std::abs(left) < 0.1);  // within half a period's travel of the target
    CPPUNIT_ASSERT(std::abs(lateral) < 0.01);
  }

  void rotation_ends_within_tolerance() {
    Pose2 p{0, 0, 0};
    StepGoal g;
    g.rotate = true;
    g.amount = 3.5;  // beyond half a turn: the whole amount
    g.speed_mm_s = 100;
    g.goal = {0, 0, wrap_angle(3.5)};
    g.remaining_turn = 3.5;
    const double dt = config_.poll_period_s;
    WheelState last;
    int updates = 0;
    for (WheelCommand c = controller_.toward_goal(g, p, last, 100, dt); !c.settle && updates < 2000; ++updates) {
      CPPUNIT_ASSERT_DOUBLES_EQUAL(-c.left_mm_s, c.right_mm_s, 1e-9);  // in place
      move(p, c, dt, &g);
      last = state_of(c);
      c = controller_.toward_goal(g, p, last, 100, dt);
    }
    CPPUNIT_ASSERT(updates < 2000);
    CPPUNIT_ASSERT(std::abs(g.remaining_turn) < 0.02);
  }

  void reversal_brakes_first() {
    const Pose2 p{0, 0, 0};
    const StepGoal g = translate_goal(p, -10, 200);  // backwards, robot driving forwards at 200
    const WheelState last{200, 200, 200};
    const WheelCommand c = controller_.toward_goal(g, p, last, 200, 0.025);
    CPPUNIT_ASSERT(!c.settle);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(200 - config_.decel_mm_s2 * 0.025, c.ramp_mm_s, 1e-9);  // still forwards, slower
    CPPUNIT_ASSERT(c.left_mm_s > 0 && c.right_mm_s > 0);
  }

  void ramped_stop_keeps_the_steering_ratio() {
    const WheelState last{150, 140, 160};
    const WheelCommand c = controller_.ramped_stop(last, 200, 0.1);
    const double scale = (150 - config_.decel_mm_s2 * 0.1) / 150;
    CPPUNIT_ASSERT_DOUBLES_EQUAL(140 * scale, c.left_mm_s, 1e-9);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(160 * scale, c.right_mm_s, 1e-9);
    CPPUNIT_ASSERT(controller_.ramped_stop({15, 15, 15}, 200, 0.1).settle);  // below the slowest speed: stop
  }

  void off_the_line_steers_back() {
    const StepGoal g = translate_goal({0, 0, 0}, 40, 200);
    const Pose2 left_of_line{5, 2, 0};  // 2 in left of the line, heading along it
    const WheelCommand c = controller_.toward_goal(g, left_of_line, {200, 200, 200}, 200, 0.025);
    CPPUNIT_ASSERT(c.right_mm_s < c.left_mm_s);  // turning right, back toward the line
  }
};

CPPUNIT_TEST_SUITE_REGISTRATION(StepControllerTest);
