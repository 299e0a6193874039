// The ground-truth virtual testbed: turn, then drive, at the requested speed;
// reports every cycle while moving; outcomes for arrivals and superseded moves.
#include <cppunit/extensions/HelperMacros.h>

#include <cmath>
#include <stdexcept>

#include "mobility-agent/kinematic_agent.hpp"
#include "mobility-agent/tests/one_robot_testbed.hpp"

using namespace mint;
using namespace mint::agent;

using testing::one_robot;

class KinematicAgentTest : public CppUnit::TestFixture {
  CPPUNIT_TEST_SUITE(KinematicAgentTest);
  CPPUNIT_TEST(drives_straight_at_speed);
  CPPUNIT_TEST(turns_before_driving);
  CPPUNIT_TEST(new_move_supersedes);
  CPPUNIT_TEST(rejects_unknown_robot_and_bad_speed);
  CPPUNIT_TEST_SUITE_END();

 public:
  void drives_straight_at_speed() {
    KinematicAgent tb(one_robot());
    tb.submit({1, "r0", {70, 20}, 254.0, 0.0});  // 10 in/s, 50 in: 5 s
    CPPUNIT_ASSERT(tb.busy());
    double arrived_at = -1;
    for (int k = 1; k <= 200 && arrived_at < 0; ++k) {
      const auto report = tb.advance_to(k * 0.05);
      CPPUNIT_ASSERT_EQUAL(size_t(1), report.poses.size());
      CPPUNIT_ASSERT_EQUAL(std::string("ground-truth"), std::string(pose_origin_name(report.poses[0].source)));
      if (k == 20) CPPUNIT_ASSERT_DOUBLES_EQUAL(30.0, report.poses[0].pose.x, 1e-6);  // 1 s: 10 in
      for (const auto& o : report.outcomes) {
        CPPUNIT_ASSERT(o.arrived);
        arrived_at = o.t_s;
        CPPUNIT_ASSERT_DOUBLES_EQUAL(50.0, o.path_in, 1e-6);
      }
    }
    CPPUNIT_ASSERT_DOUBLES_EQUAL(5.0, arrived_at, 0.006);
    CPPUNIT_ASSERT(!tb.busy());
    CPPUNIT_ASSERT_DOUBLES_EQUAL(70.0, tb.last_pose("r0")->pose.x, 1e-9);
  }

  void turns_before_driving() {
    KinematicAgent tb(one_robot());
    tb.submit({1, "r0", {20, 60}, 129.0, 0.0});  // 90 deg left; wheel speed 129 mm/s = 1 rad/s
    const auto report = tb.advance_to(1.0);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(1.0, report.poses[0].pose.theta, 1e-6);  // still turning
    CPPUNIT_ASSERT_DOUBLES_EQUAL(20.0, report.poses[0].pose.y, 1e-9);
    const auto later = tb.advance_to(2.0);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(kPi / 2, later.poses[0].pose.theta, 1e-9);
    CPPUNIT_ASSERT(later.poses[0].pose.y > 20.0);
  }

  void new_move_supersedes() {
    KinematicAgent tb(one_robot());
    tb.submit({1, "r0", {100, 20}, 254.0, 0.0});
    tb.advance_to(1.0);
    tb.submit({2, "r0", {40, 20}, 254.0, 1.0});
    const auto report = tb.advance_to(1.05);
    CPPUNIT_ASSERT_EQUAL(size_t(1), report.outcomes.size());
    CPPUNIT_ASSERT_EQUAL(RequestId(1), report.outcomes[0].id);
    CPPUNIT_ASSERT(!report.outcomes[0].arrived);
    CPPUNIT_ASSERT_EQUAL(std::string("superseded"), reason_text(report.outcomes[0].reason));
  }

  void rejects_unknown_robot_and_bad_speed() {
    KinematicAgent tb(one_robot());
    CPPUNIT_ASSERT_THROW(tb.submit({1, "r9", {40, 20}, 100.0, 0.0}), std::invalid_argument);
    CPPUNIT_ASSERT_THROW(tb.submit({1, "r0", {40, 20}, 600.0, 0.0}), std::invalid_argument);
    CPPUNIT_ASSERT_THROW(tb.submit({1, "r0", {40, 20}, 0.0, 0.0}), std::invalid_argument);
  }
};
CPPUNIT_TEST_SUITE_REGISTRATION(KinematicAgentTest);
