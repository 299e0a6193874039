// Physical conflicts with other robots never refuse a move (issue 12): a
// target another robot holds or heads for is accepted, the robot waits as
// near as is safe and tries again, arriving when the way clears or ending
// "blocked" (with the robot in the way, since when, and the closest
// approach) when its next move comes first. -strict asks for the refusal.
// Judged by the true poses on the virtual testbed.
#include <cppunit/extensions/HelperMacros.h>

#include <cmath>
#include <set>
#include <stdexcept>
#include <string>

#include "mobility-agent/bench/nav_world.hpp"

using namespace mint;
using namespace mint::agent;
using namespace mint::agent::navbench;

namespace {

double distance_to(const Pose2& p, const Point2& q) { return std::hypot(p.x - q.x, p.y - q.y); }

bool near(double t, double when) { return std::fabs(t - when) < 1e-6; }

}  // namespace

class BlockedMovesTest : public CppUnit::TestFixture {
  CPPUNIT_TEST_SUITE(BlockedMovesTest);
  CPPUNIT_TEST(two_robots_given_the_same_target);
  CPPUNIT_TEST(strict_refuses_what_would_strand_a_moving_robot);
  CPPUNIT_TEST(a_target_held_by_a_robot_that_leaves_is_reached);
  CPPUNIT_TEST(a_move_still_blocked_when_the_next_comes_ends_blocked);
  CPPUNIT_TEST(back_to_back_conflicting_moves_never_fail);
  CPPUNIT_TEST_SUITE_END();

 public:
  // The refusal of test_controller's strand case, now accepted: r1 waits
  // until r0 has parked, then the parked r0 is moved off its target.
  void two_robots_given_the_same_target() {
    TestbedConfig cfg = make_testbed(72, 54, 1, 1);
    add_robot(cfg, {12, 12, 0});
    add_robot(cfg, {12, 42, 0}, "oi");
    ClosedLoopTestbed tb(cfg);
    tb.submit({1, "r0", {60, 12}, 200.0, 0.0});
    tb.submit({2, "r1", {60, 24}, 200.0, 0.0});  // within the collision threshold of r0's target
    const RunStats s = run(tb, cfg, 90.0);
    CPPUNIT_ASSERT(!s.timed_out);
    CPPUNIT_ASSERT_EQUAL(0, s.collisions);
    CPPUNIT_ASSERT(has_event(s, "r1", "blocked"));
    const MoveOutcome* o0 = outcome_of(s, 1);
    const MoveOutcome* o1 = outcome_of(s, 2);
    CPPUNIT_ASSERT(o0 && o1);
    CPPUNIT_ASSERT_MESSAGE(reason_text(o0->reason), o0->arrived);
    CPPUNIT_ASSERT_MESSAGE(reason_text(o1->reason), o1->arrived);
    CPPUNIT_ASSERT_EQUAL(std::string("r0"), o1->blocked_by);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(0.0, o1->blocked_since_s, 1e-9);
    CPPUNIT_ASSERT(distance_to(tb.true_pose("r1"), {60, 24}) < 0.5);
  }

  void strict_refuses_what_would_strand_a_moving_robot() {
    TestbedConfig cfg = make_testbed(72, 54, 1, 1);
    add_robot(cfg, {12, 12, 0});
    add_robot(cfg, {12, 42, 0}, "oi");
    ClosedLoopTestbed tb(cfg);
    tb.submit({1, "r0", {60, 12}, 200.0, 0.0});
    MoveRequest strict{2, "r1", {60, 24}, 200.0, 0.0};
    strict.strict = true;
    try {
      tb.submit(strict);
      CPPUNIT_FAIL("a -strict move into another robot's target was accepted");
    } catch (const std::invalid_argument& e) {
      const std::string why = e.what();
      CPPUNIT_ASSERT_MESSAGE(why, why.find("strand robot r0") != std::string::npos);
    }
  }

  // r1 heads for a spot next to r0's target and parks there; r0 waits; r1's
  // next move takes it away, and r0 goes on to its target.
  void a_target_held_by_a_robot_that_leaves_is_reached() {
    TestbedConfig cfg = make_testbed(72, 54, 1, 1);
    add_robot(cfg, {12, 10, 0});
    add_robot(cfg, {50, 46, -kPi / 2}, "oi");
    ClosedLoopTestbed tb(cfg);
    const Point2 goal{56, 27};
    tb.submit({1, "r1", {56, 38}, 20.0, 0.0});  // slow: still on its way when r0 asks
    bool refused = false;
    const RunStats s = run(tb, cfg, 90.0, [&](double t) {
      try {
        if (near(t, 0.5)) tb.submit({2, "r0", goal, 200.0, t});
      } catch (const std::invalid_argument&) {
        refused = true;
      }
      if (near(t, 12.0)) tb.submit({3, "r1", {14, 44}, 200.0, t});
      return true;
    });
    CPPUNIT_ASSERT(!refused);
    CPPUNIT_ASSERT_EQUAL(0, s.collisions);
    CPPUNIT_ASSERT(has_event(s, "r0", "blocked"));
    const MoveOutcome* o = outcome_of(s, 2);
    CPPUNIT_ASSERT(o);
    CPPUNIT_ASSERT_MESSAGE(reason_text(o->reason), o->arrived);
    CPPUNIT_ASSERT_EQUAL(std::string("r1"), o->blocked_by);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(0.5, o->blocked_since_s, 1e-6);
    CPPUNIT_ASSERT_MESSAGE(std::to_string(o->t_s), o->t_s > 12.0);
    CPPUNIT_ASSERT(distance_to(tb.true_pose("r0"), goal) < 0.5);
  }

  // The same, but r0's next move comes while r1 is still in the way.
  void a_move_still_blocked_when_the_next_comes_ends_blocked() {
    TestbedConfig cfg = make_testbed(72, 54, 1, 1);
    add_robot(cfg, {12, 10, 0});
    add_robot(cfg, {50, 46, -kPi / 2}, "oi");
    ClosedLoopTestbed tb(cfg);
    const Point2 goal{56, 27};
    tb.submit({1, "r1", {56, 38}, 20.0, 0.0});
    const RunStats s = run(tb, cfg, 90.0, [&](double t) {
      if (near(t, 0.5)) tb.submit({2, "r0", goal, 200.0, t});
      if (near(t, 6.0)) tb.submit({3, "r0", {12, 27}, 200.0, t});
      return true;
    });
    CPPUNIT_ASSERT_EQUAL(0, s.collisions);
    const MoveOutcome* blocked = outcome_of(s, 2);
    CPPUNIT_ASSERT(blocked);
    CPPUNIT_ASSERT_EQUAL(std::string("blocked"), reason_text(blocked->reason));
    CPPUNIT_ASSERT_DOUBLES_EQUAL(6.0, blocked->t_s, 1e-6);
    CPPUNIT_ASSERT_EQUAL(std::string("r1"), blocked->blocked_by);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(0.5, blocked->blocked_since_s, 1e-6);
    // It got as near as safety allowed: well on its way, not at the target.
    CPPUNIT_ASSERT_MESSAGE(std::to_string(blocked->closest_in),
                           blocked->closest_in > 1.0 && blocked->closest_in < distance_to(cfg.robots[0].start, goal));
    const MoveOutcome* next = outcome_of(s, 3);
    CPPUNIT_ASSERT(next);
    CPPUNIT_ASSERT_MESSAGE(reason_text(next->reason), next->arrived);
  }

  // A replay's pace: three robots, a move every second, targets on each
  // other's. Nothing is refused, every move ends arrived, blocked or
  // superseded, and no two robots touch.
  void back_to_back_conflicting_moves_never_fail() {
    TestbedConfig cfg = make_testbed(72, 54, 1, 1);
    add_robot(cfg, {12, 12, 0});
    add_robot(cfg, {36, 42, 0}, "oi");
    add_robot(cfg, {60, 12, kPi});
    ClosedLoopTestbed tb(cfg);
    const Point2 spots[] = {{36, 27}, {40, 30}, {60, 40}, {14, 40}, {36, 24}, {58, 14}};
    RequestId id = 0;
    int refused = 0;
    const RunStats s = run(tb, cfg, 120.0, [&](double t) {
      const double k = std::round(t);
      if (near(t, k) && k >= 0 && k < 12) {
        const int i = static_cast<int>(k);
        try {
          tb.submit({++id, "r" + std::to_string(i % 3), spots[(i * 5) % 6], 200.0, t});
        } catch (const std::invalid_argument&) {
          ++refused;
        }
      }
      return true;
    });
    CPPUNIT_ASSERT_EQUAL(0, refused);
    CPPUNIT_ASSERT(!s.timed_out);
    CPPUNIT_ASSERT_EQUAL(0, s.collisions);
    CPPUNIT_ASSERT_EQUAL(size_t(12), s.outcomes.size());
    const std::set<std::string> allowed{"arrived", "blocked", "superseded"};
    for (const MoveOutcome& o : s.outcomes)
      CPPUNIT_ASSERT_MESSAGE(reason_text(o.reason), allowed.count(reason_text(o.reason)) == 1);
  }
};

CPPUNIT_TEST_SUITE_REGISTRATION(BlockedMovesTest);
