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
  CPPUNIT_TEST(a_robot_out_of_control_is_kept_clear_of);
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
    CPPUNIT_ASSERT_EQUAL(std::string("arrived"), reason_text(o->reason));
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
    CPPUNIT_ASSERT_MESSAGE(reason_text(failed->reason),
                           reason_text(failed->reason).find("failed") != std::string::npos);
    const MoveOutcome* other = outcome_of(s, 2);
    CPPUNIT_ASSERT(other);
    CPPUNIT_ASSERT(other->arrived);
    CPPUNIT_ASSERT(distance_to(tb.true_pose("r1"), {58, 40}) < 0.3);
  }

  // r0's serial link is cut mid-move: nobody can stop it, and it drives on
  // along its line at its last speed until the arena's wall stops it. r1
  // stands parked on that line. The controller treats r0 as an obstacle of
  // growing uncertainty, logs that it may still be moving, moves r1 aside out
  // of its way, and refuses moves for r0; r2 crossing its line meets it not.
  void a_robot_out_of_control_is_kept_clear_of() {
    TestbedConfig cfg = make_testbed(144, 54, 2, 1);
    add_robot(cfg, {14, 27, 0});
    add_robot(cfg, {80, 27, 0}, "oi");   // parked on r0's line
    add_robot(cfg, {120, 8, kPi / 2});  // will cross that line ahead of r0
    ClosedLoopTestbed tb(cfg);
    tb.submit({1, "r0", {130, 27}, 200.0, 0.0});
    std::vector<AgentEvent> events;
    std::vector<MoveOutcome> outcomes;
    double min_r0_r1 = 1e9, min_r0_r2 = 1e9;
    bool refused = false;
    for (double t = cfg.cycle_s; t < 30.0 + 1e-9; t += cfg.cycle_s) {
      if (std::fabs(t - 2.0) < 1e-6) tb.link("r0").robot().sever_link();
      if (std::fabs(t - 3.0) < 1e-6) tb.submit({2, "r2", {120, 46}, 200.0, t});
      if (std::fabs(t - 4.0) < 1e-6) {
        try {
          tb.submit({3, "r0", {20, 27}, 200.0, t});
        } catch (const std::invalid_argument& e) {
          refused = std::string(e.what()).find("out of control") != std::string::npos;
        }
      }
      StepReport rep = tb.advance_to(t);
      events.insert(events.end(), rep.events.begin(), rep.events.end());
      outcomes.insert(outcomes.end(), rep.outcomes.begin(), rep.outcomes.end());
      const Pose2 p0 = tb.true_pose("r0"), p1 = tb.true_pose("r1"), p2 = tb.true_pose("r2");
      min_r0_r1 = std::min(min_r0_r1, std::hypot(p0.x - p1.x, p0.y - p1.y));
      min_r0_r2 = std::min(min_r0_r2, std::hypot(p0.x - p2.x, p0.y - p2.y));
    }
    auto any_event = [&](const std::string& robot, const std::string& kind, const std::string& part) {
      return std::any_of(events.begin(), events.end(), [&](const AgentEvent& e) {
        return e.robot == robot && event_kind_name(e.kind) == kind && e.detail.find(part) != std::string::npos;
      });
    };
    CPPUNIT_ASSERT(any_event("r0", "fault", "may still be moving"));
    CPPUNIT_ASSERT(any_event("r1", "plan", "moves aside"));
    CPPUNIT_ASSERT(refused);
    // r0 ran on (on its last, slightly steering command: an arc) until a
    // wall stopped it, and stands there, pushing.
    const Pose2 end = tb.true_pose("r0");
    CPPUNIT_ASSERT_MESSAGE(std::to_string(end.x), end.x > 60);
    CPPUNIT_ASSERT(tb.link("r0").robot().at_wall());
    CPPUNIT_ASSERT_MESSAGE(std::to_string(min_r0_r1), min_r0_r1 > kRobotDiameterIn);
    CPPUNIT_ASSERT_MESSAGE(std::to_string(min_r0_r2), min_r0_r2 > kRobotDiameterIn);
    const auto failed = std::find_if(outcomes.begin(), outcomes.end(), [](const MoveOutcome& o) { return o.id == 1; });
    CPPUNIT_ASSERT(failed != outcomes.end() && !failed->arrived);
    const auto crossing = std::find_if(outcomes.begin(), outcomes.end(), [](const MoveOutcome& o) { return o.id == 2; });
    CPPUNIT_ASSERT(crossing != outcomes.end());  // r2's move ended, whichever way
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
      if (p.robot == "r0" && p.source == PoseOrigin::Sift) seen = distance_to(p.pose, {30, 25}) < 0.2 && p.cameras == 1;
    std::remove(still.c_str());
    CPPUNIT_ASSERT_MESSAGE("r0 tracked in the still", seen);
  }

  void serial_links_are_for_a_noded() {
    TestbedConfig cfg = make_testbed(72, 54, 1, 1);
    add_robot(cfg, {30, 25, 0.5});
    cfg.robots[0].link = LinkKind::Serial;
    cfg.robots[0].serial_device = "/dev/ttyUSB0";
    for (TestbedTime time : {TestbedTime::Virtual, TestbedTime::Wall}) {
      const std::string e = error_of(cfg, time);
      CPPUNIT_ASSERT_MESSAGE(e, e.find("robot r0 link /dev/ttyUSB0") != std::string::npos &&
                                    e.find("./mint noded --robot /dev/ttyUSB0") != std::string::npos);
    }
  }
};

CPPUNIT_TEST_SUITE_REGISTRATION(ClosedLoopTestbedTest);
