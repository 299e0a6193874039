// The closed loop on the virtual testbed (real driver, real SIFT tracker,
// virtual Roombas and cameras), judged by the true pose: a move arrives
// where it was asked to, a camera lost mid-move is covered by another, and
// a robot whose serial link is cut fails its move without stopping others.
#include <cppunit/extensions/HelperMacros.h>

#include <cmath>

#include "mobility-agent/bench/nav_world.hpp"

using namespace mint;
using namespace mint::agent;
using namespace mint::agent::navbench;

namespace {

double distance_to(const Pose2& p, const Point2& q) { return std::hypot(p.x - q.x, p.y - q.y); }

}  // namespace

class VirtualTestbedTest : public CppUnit::TestFixture {
  CPPUNIT_TEST_SUITE(VirtualTestbedTest);
  CPPUNIT_TEST(single_move_arrives_on_target);
  CPPUNIT_TEST(camera_disconnected_mid_move_is_covered_by_another);
  CPPUNIT_TEST(severed_link_fails_that_move_only);
  CPPUNIT_TEST_SUITE_END();

 public:
  void single_move_arrives_on_target() {
    TestbedConfig cfg = make_testbed(72, 54, 1, 1);
    add_robot(cfg, {14, 14, 0});
    VirtualTestbed tb(cfg);
    const Point2 goal{56, 38};
    tb.submit({1, "r0", goal, 200.0, 0.0});
    const RunStats s = run(tb, cfg, 30.0);
    CPPUNIT_ASSERT(!s.timed_out);
    const MoveOutcome* o = outcome_of(s, 1);
    CPPUNIT_ASSERT(o);
    CPPUNIT_ASSERT_EQUAL(std::string("arrived"), o->reason);
    CPPUNIT_ASSERT(distance_to(tb.true_pose("r0"), goal) < 0.3);
    CPPUNIT_ASSERT(o->path_in > 0.9 * std::hypot(42.0, 24.0));
  }

  void camera_disconnected_mid_move_is_covered_by_another() {
    // Two cameras that both see the whole arena.
    TestbedConfig cfg = make_testbed(72, 54, 1, 1);
    cfg.cameras.push_back(cfg.cameras[0]);
    cfg.cameras[1].id = "cam1";
    cfg.cameras[1].center_in = {37, 27.5};
    add_robot(cfg, {14, 14, 0});
    VirtualTestbed tb(cfg);
    const Point2 goal{58, 40};
    tb.submit({1, "r0", goal, 200.0, 0.0});
    const RunStats s = run(tb, cfg, 30.0, [&](double t) {
      if (std::fabs(t - 1.5) < 1e-6) tb.camera("cam0").set_connected(false);
      return true;
    });
    CPPUNIT_ASSERT(!s.timed_out);
    CPPUNIT_ASSERT(!has_event(s, "r0", "lost"));
    const MoveOutcome* o = outcome_of(s, 1);
    CPPUNIT_ASSERT(o);
    CPPUNIT_ASSERT(o->arrived);
    CPPUNIT_ASSERT(distance_to(tb.true_pose("r0"), goal) < 0.3);
  }

  void severed_link_fails_that_move_only() {
    TestbedConfig cfg = make_testbed(72, 54, 1, 1);
    add_robot(cfg, {14, 14, 0});
    add_robot(cfg, {14, 40, 0}, "oi");
    VirtualTestbed tb(cfg);
    tb.submit({1, "r0", {58, 14}, 200.0, 0.0});
    tb.submit({2, "r1", {58, 40}, 200.0, 0.0});
    const RunStats s = run(tb, cfg, 40.0, [&](double t) {
      if (std::fabs(t - 1.0) < 1e-6) tb.link("r0").robot().sever_link();
      return true;
    });
    CPPUNIT_ASSERT(!s.timed_out);
    const MoveOutcome* failed = outcome_of(s, 1);
    CPPUNIT_ASSERT(failed);
    CPPUNIT_ASSERT(!failed->arrived);
    CPPUNIT_ASSERT_MESSAGE(failed->reason, failed->reason.find("failed") != std::string::npos);
    const MoveOutcome* other = outcome_of(s, 2);
    CPPUNIT_ASSERT(other);
    CPPUNIT_ASSERT(other->arrived);
    CPPUNIT_ASSERT(distance_to(tb.true_pose("r1"), {58, 40}) < 0.3);
  }
};

CPPUNIT_TEST_SUITE_REGISTRATION(VirtualTestbedTest);
