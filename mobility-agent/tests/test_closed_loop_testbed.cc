// The closed loop on the virtual testbed (real driver, real SIFT tracker,
// virtual Roombas and cameras), judged by the true pose: a move arrives
// where it was asked to, a camera lost mid-move is covered by another, and
// a robot whose serial link is cut fails its move without stopping others.
#include <cppunit/extensions/HelperMacros.h>

#include <cmath>
#include <cstdio>
#include <unistd.h>

#include <opencv2/imgcodecs.hpp>

#include "mobility-agent/bench/nav_world.hpp"

using namespace mint;
using namespace mint::agent;
using namespace mint::agent::navbench;

namespace {

double distance_to(const Pose2& p, const Point2& q) { return std::hypot(p.x - q.x, p.y - q.y); }

std::string error_of(const TestbedConfig& cfg, TestbedTime time) {
  try {
    ClosedLoopTestbed tb(cfg, {}, time);
  } catch (const TestbedError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

class ClosedLoopTestbedTest : public CppUnit::TestFixture {
  CPPUNIT_TEST_SUITE(ClosedLoopTestbedTest);
  CPPUNIT_TEST(single_move_arrives_on_target);
  CPPUNIT_TEST(camera_disconnected_mid_move_is_covered_by_another);
  CPPUNIT_TEST(severed_link_fails_that_move_only);
  CPPUNIT_TEST(real_cameras_need_real_time_and_then_see);
  CPPUNIT_TEST(serial_links_are_for_a_noded);
  CPPUNIT_TEST_SUITE_END();

 public:
  void single_move_arrives_on_target() {
    TestbedConfig cfg = make_testbed(72, 54, 1, 1);
    add_robot(cfg, {14, 14, 0});
    ClosedLoopTestbed tb(cfg);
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
    ClosedLoopTestbed tb(cfg);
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
    ClosedLoopTestbed tb(cfg);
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

  void real_cameras_need_real_time_and_then_see() {
    TestbedConfig cfg = make_testbed(72, 54, 1, 1);
    add_robot(cfg, {30, 25, 0.5});
    // A still of the arena with r0 where it stands, as a real camera's image
    // file, with that camera's calibration.
    std::string still = "/tmp/mint-still-XXXXXX.png";
    const int fd = mkstemps(still.data(), 4);
    CPPUNIT_ASSERT(fd >= 0);
    close(fd);
    CameraConfig real = cfg.cameras[0];
    {
      ClosedLoopTestbed rendering(cfg);
      const tracker::Frame f = rendering.camera("cam0").capture(0.0, {});
      CPPUNIT_ASSERT(cv::imwrite(still, f.images.at(0)));
      const cv::Matx33d h = rendering.camera("cam0").true_model().image_to_arena_homography();
      real.homography =
          std::array<double, 9>{h(0, 0), h(0, 1), h(0, 2), h(1, 0), h(1, 1), h(1, 2), h(2, 0), h(2, 1), h(2, 2)};
    }
    real.id = "still";
    real.source = still;
    cfg.cameras = {real};
    const std::string e = error_of(cfg, TestbedTime::Virtual);
    CPPUNIT_ASSERT_MESSAGE(e, e.find("camera still source " + still) != std::string::npos &&
                                  e.find("use-scheduler RealTime") != std::string::npos);
    // On the wall clock the camera joins, and its frames are what it sees.
    ClosedLoopTestbed tb(cfg, {}, TestbedTime::Wall);
    const StepReport r = tb.advance_to(0.1);
    bool seen = false;
    for (const PoseReport& p : r.poses)
      if (p.robot == "r0" && p.source == "sift") seen = distance_to(p.pose, {30, 25}) < 0.2 && p.cameras == 1;
    std::remove(still.c_str());
    CPPUNIT_ASSERT_MESSAGE("r0 tracked in the still", seen);
  }

  void serial_links_are_for_a_noded() {
    TestbedConfig cfg = make_testbed(72, 54, 1, 1);
    add_robot(cfg, {30, 25, 0.5});
    cfg.robots[0].link = "/dev/ttyUSB0";
    for (TestbedTime time : {TestbedTime::Virtual, TestbedTime::Wall}) {
      const std::string e = error_of(cfg, time);
      CPPUNIT_ASSERT_MESSAGE(e, e.find("robot r0 link /dev/ttyUSB0") != std::string::npos &&
                                    e.find("./mint noded --robot /dev/ttyUSB0") != std::string::npos);
    }
  }
};

CPPUNIT_TEST_SUITE_REGISTRATION(ClosedLoopTestbedTest);
