// The controller's closed-loop behaviour on the virtual testbed, judged by
// the true pose: two robots swapping places never touch, a robot the
// cameras lose stops and resumes when seen again, and a robot that drives
// into another's path (outside the controller's plans) makes it halt, and
// a -strict request whose joint plan leaves a moving robot without a
// schedule is refused (naming that robot) while the moving robot keeps going.
#include <cppunit/extensions/HelperMacros.h>

#include <cmath>

#include "mobility-agent/bench/nav_world.hpp"

using namespace mint;
using namespace mint::agent;
using namespace mint::agent::navbench;

namespace {

double distance_to(const Pose2& p, const Point2& q) { return std::hypot(p.x - q.x, p.y - q.y); }

}  // namespace

class ControllerTest : public CppUnit::TestFixture {
  CPPUNIT_TEST_SUITE(ControllerTest);
  CPPUNIT_TEST(swapping_robots_never_touch);
  CPPUNIT_TEST(lost_tracking_stops_and_resumes);
  CPPUNIT_TEST(robot_driven_into_the_path_causes_a_halt);
  CPPUNIT_TEST(request_that_would_strand_a_moving_robot_is_refused);
  CPPUNIT_TEST(a_paused_robot_waits_until_the_other_has_passed);
  CPPUNIT_TEST_SUITE_END();

 public:
  void swapping_robots_never_touch() {
    TestbedConfig cfg = make_testbed(72, 54, 1, 1);
    add_robot(cfg, {12, 27, 0});
    add_robot(cfg, {60, 27, kPi}, "oi");
    ClosedLoopTestbed tb(cfg);
    tb.submit({1, "r0", {60, 27}, 200.0, 0.0});
    tb.submit({2, "r1", {12, 27}, 200.0, 0.0});
    const RunStats s = run(tb, cfg, 60.0);
    CPPUNIT_ASSERT(!s.timed_out);
    CPPUNIT_ASSERT_EQUAL(0, s.collisions);
    CPPUNIT_ASSERT_MESSAGE(std::to_string(s.min_separation_in), s.min_separation_in >= kRobotDiameterIn);
    for (RequestId id : {1, 2}) {
      const MoveOutcome* o = outcome_of(s, id);
      CPPUNIT_ASSERT(o);
      CPPUNIT_ASSERT_MESSAGE(reason_text(o->reason), o->arrived);
    }
    CPPUNIT_ASSERT(distance_to(tb.true_pose("r0"), {60, 27}) < 0.5);
    CPPUNIT_ASSERT(distance_to(tb.true_pose("r1"), {12, 27}) < 0.5);
  }

  void lost_tracking_stops_and_resumes() {
    TestbedConfig cfg = make_testbed(72, 54, 1, 1);
    add_robot(cfg, {12, 14, 0});
    ClosedLoopTestbed tb(cfg);
    const Point2 goal{60, 40};
    tb.submit({1, "r0", goal, 150.0, 0.0});
    // Off the scene from 2 s to 5 s: by 3 s it must have stopped.
    Pose2 at_3s{}, at_5s{};
    const RunStats s = run(tb, cfg, 60.0, [&](double t) {
      if (std::fabs(t - 2.0) < 1e-6) tb.scene().set_robot_present("r0", false);
      if (std::fabs(t - 3.0) < 1e-6) at_3s = tb.true_pose("r0");
      if (std::fabs(t - 5.0) < 1e-6) {
        at_5s = tb.true_pose("r0");
        tb.scene().set_robot_present("r0", true);
      }
      return true;
    });
    CPPUNIT_ASSERT(has_event(s, "r0", "lost"));
    CPPUNIT_ASSERT(has_event(s, "r0", "found"));
    CPPUNIT_ASSERT_MESSAGE(std::to_string(distance(at_3s, at_5s)), distance(at_3s, at_5s) < 0.05);
    CPPUNIT_ASSERT(distance_to(at_5s, goal) > 5.0);  // stopped well short of the goal
    CPPUNIT_ASSERT(!s.timed_out);
    const MoveOutcome* o = outcome_of(s, 1);
    CPPUNIT_ASSERT(o);
    CPPUNIT_ASSERT_MESSAGE(reason_text(o->reason), o->arrived);
    CPPUNIT_ASSERT(distance_to(tb.true_pose("r0"), goal) < 0.3);
  }

  void robot_driven_into_the_path_causes_a_halt() {
    // r0 is planned across; r1 stands clear of its path when planned, then
    // is driven (directly through its driver, behind the controller's back)
    // into r0's way and stops there.
    TestbedConfig cfg = make_testbed(72, 54, 1, 1);
    add_robot(cfg, {10, 20, 0});
    add_robot(cfg, {40, 45, -kPi / 2}, "oi");
    ClosedLoopTestbed tb(cfg);
    const Point2 goal{62, 20};
    tb.submit({1, "r0", goal, 100.0, 0.0});
    const RunStats s = run(tb, cfg, 60.0, [&](double t) {
      if (std::fabs(t - 0.2) < 1e-6) tb.link("r1").driver().enqueue_translate(18.0, 200.0);
      return true;
    });
    CPPUNIT_ASSERT(has_event(s, "r0", "halt"));
    CPPUNIT_ASSERT_EQUAL(0, s.collisions);
    CPPUNIT_ASSERT(s.min_separation_in >= kRobotDiameterIn);
    CPPUNIT_ASSERT(!s.timed_out);
    const MoveOutcome* o = outcome_of(s, 1);
    CPPUNIT_ASSERT(o);
    CPPUNIT_ASSERT_MESSAGE(reason_text(o->reason), o->arrived);
    CPPUNIT_ASSERT(distance_to(tb.true_pose("r0"), goal) < 0.5);
  }

  void request_that_would_strand_a_moving_robot_is_refused() {
    // r0 goes to (60, 12); r1, issued at the same instant (equal standing),
    // asks for (60, 24), within the collision threshold of r0's target: only
    // one of them fits, and the joint plan keeps r1 (an equally good plan).
    // Accepting r1 would leave r0 driving its old schedule to a spot next to
    // r1's parking spot, which the new plan did not account for.
    TestbedConfig cfg = make_testbed(72, 54, 1, 1);
    add_robot(cfg, {12, 12, 0});
    add_robot(cfg, {12, 42, 0}, "oi");
    ClosedLoopTestbed tb(cfg);
    const Point2 goal0{60, 12};
    tb.submit({1, "r0", goal0, 200.0, 0.0});
    try {
      MoveRequest strict{2, "r1", {60, 24}, 200.0, 0.0};
      strict.strict = true;  // without it the move waits ("blocked"): test_blocked_moves
      tb.submit(strict);
      CPPUNIT_FAIL("r1's request was accepted although the joint plan drops r0");
    } catch (const std::invalid_argument& e) {
      const std::string why = e.what();
      CPPUNIT_ASSERT_MESSAGE(why, why.find("strand robot r0") != std::string::npos);
    }
    const RunStats s = run(tb, cfg, 60.0);
    CPPUNIT_ASSERT(!s.timed_out);
    CPPUNIT_ASSERT_EQUAL(0, s.collisions);
    const MoveOutcome* o = outcome_of(s, 1);
    CPPUNIT_ASSERT(o);
    CPPUNIT_ASSERT_MESSAGE(reason_text(o->reason), o->arrived);
    CPPUNIT_ASSERT(distance_to(tb.true_pose("r0"), goal0) < 0.5);
    CPPUNIT_ASSERT(distance_to(tb.true_pose("r1"), {12, 42}) < 0.5);  // never moved
    CPPUNIT_ASSERT(!outcome_of(s, 2));
  }

  // Crossing paths: the planner pauses one robot until the other has passed.
  // The other is then held up (the cameras lose it, so it stops): the
  // paused robot must keep waiting for it, not resume when the planned
  // pause runs out.
  void a_paused_robot_waits_until_the_other_has_passed() {
    TestbedConfig cfg = make_testbed(72, 54, 1, 1);
    add_robot(cfg, {10, 27, 0});
    add_robot(cfg, {36, 9, kPi / 2}, "oi");
    ClosedLoopTestbed tb(cfg);
    tb.submit({1, "r0", {62, 27}, 200.0, 0.0});
    tb.submit({2, "r1", {36, 45}, 200.0, 0.0});
    std::string waiter, other;
    double hidden_from = -1.0, seen_again = -1.0, resumed = -1.0, min_separation = 1e9;
    int arrived = 0;
    bool lost = false;
    for (double t = cfg.cycle_s; t < 90.0 && arrived < 2; t += cfg.cycle_s) {
      const StepReport rep = tb.advance_to(t);
      for (const AgentEvent& e : rep.events) {
        if (e.kind == EventKind::Pause && waiter.empty()) waiter = e.robot, other = e.robot == "r0" ? "r1" : "r0";
        if (e.kind == EventKind::Resume && e.robot == waiter && resumed < 0) resumed = t;
        lost = lost || (e.kind == EventKind::Lost && e.robot == other);
      }
      for (const MoveOutcome& o : rep.outcomes) {
        CPPUNIT_ASSERT_MESSAGE(o.robot + ": " + reason_text(o.reason), o.arrived);
        ++arrived;
      }
      min_separation = std::min(min_separation, distance(tb.true_pose("r0"), tb.true_pose("r1")));
      if (!waiter.empty() && hidden_from < 0) {
        hidden_from = t;
        tb.scene().set_robot_present(other, false);
      }
      if (hidden_from >= 0 && seen_again < 0 && t >= hidden_from + 6.0) {
        seen_again = t;
        tb.scene().set_robot_present(other, true);
      }
    }
    CPPUNIT_ASSERT_MESSAGE("the planner paused neither robot", !waiter.empty());
    CPPUNIT_ASSERT(lost);
    CPPUNIT_ASSERT_MESSAGE("resumed at " + std::to_string(resumed) + " s, the other robot seen again at " +
                               std::to_string(seen_again) + " s",
                           resumed > seen_again && seen_again > 0);
    CPPUNIT_ASSERT_MESSAGE(std::to_string(min_separation), min_separation >= kRobotDiameterIn);
    CPPUNIT_ASSERT_EQUAL(2, arrived);
  }
};

CPPUNIT_TEST_SUITE_REGISTRATION(ControllerTest);
