// Camera faults injected for real on the closed-loop virtual testbed (real
// driver, real SIFT tracker, virtual Roombas and cameras), judged by the
// true pose: a camera frozen mid-move (the same frame again, its index not
// advancing) is reported within 5 cycles and its stale pixels never drive
// the robot past its target; an unplugged camera is retried and rejoins;
// a knocked camera is named by the parked robot it sees elsewhere, or,
// alone over its part of the floor, by its floor markers; a
// failure that recurs every cycle (tracking with no camera answering) is
// said once when it starts, rarely while it lasts, and once when it ends.
#include <cppunit/extensions/HelperMacros.h>

#include <cmath>
#include <fstream>
#include <string>
#include <unistd.h>

#include <opencv2/imgcodecs.hpp>

#include "mobility-agent/bench/nav_world.hpp"
#include "mobility-agent/controller_faults.hpp"

using namespace mint;
using namespace mint::agent;
using namespace mint::agent::navbench;

namespace {

double distance_to(const Pose2& p, const Point2& q) { return std::hypot(p.x - q.x, p.y - q.y); }

// How far past `goal` the robot is along the way it came from `start`.
double past_target(const Pose2& p, const Point2& start, const Point2& goal) {
  const double dx = goal.x - start.x, dy = goal.y - start.y, len = std::hypot(dx, dy);
  return ((p.x - goal.x) * dx + (p.y - goal.y) * dy) / len;
}

const AgentEvent* event_with(const RunStats& s, const std::string& kind, const std::string& a, const std::string& b) {
  for (const auto& e : s.events)
    if (event_kind_name(e.kind) == kind && e.detail.find(a) != std::string::npos &&
        e.detail.find(b) != std::string::npos)
      return &e;
  return nullptr;
}

// Events whose detail starts with `text`.
int events_with(const RunStats& s, const std::string& kind, const std::string& text) {
  int n = 0;
  for (const auto& e : s.events) n += event_kind_name(e.kind) == kind && e.detail.rfind(text, 0) == 0;
  return n;
}

// Two cameras that both see the whole 72 x 54 in arena.
TestbedConfig two_overlapping_cameras() {
  TestbedConfig cfg = make_testbed(72, 54, 1, 1);
  cfg.cameras.push_back(cfg.cameras[0]);
  cfg.cameras[1].id = "cam1";
  cfg.cameras[1].center_in = {37, 27.5};
  return cfg;
}

// A marker layout file (as mint-calibrate --markers reads it): 6-in markers
// every 18 in over a 72 x 54 in floor, removed with the object.
class FloorMarkers {
 public:
  FloorMarkers() {
    char dir[] = "/tmp/mint-markers-XXXXXX";
    dir_ = mkdtemp(dir);
    path_ = dir_ + "/markers.yml";
    std::ofstream out(path_);
    out << "dictionary: DICT_4X4_50\nmarkers:\n";
    int id = 0;
    for (double y : {9.0, 27.0, 45.0})
      for (double x : {9.0, 27.0, 45.0, 63.0}) {
        out << "  - {id: " << id << ", center_in: [" << x << ", " << y << "], size_in: 6, yaw_deg: " << 17 * id
            << "}\n";
        ++id;
      }
  }
  ~FloorMarkers() {
    std::remove(path_.c_str());
    rmdir(dir_.c_str());
  }
  const std::string& path() const { return path_; }

 private:
  std::string dir_, path_;
};

// Runs `tb` cycle by cycle up to `until_s`, calling knock(t) once at 2.5 s
// when `knocked`: the events.
template <class Knock>
std::vector<AgentEvent> events_with_knock(ClosedLoopTestbed& tb, double cycle_s, double until_s, bool knocked,
                                          Knock knock) {
  std::vector<AgentEvent> events;
  for (double t = cycle_s; t < until_s + 1e-9; t += cycle_s) {
    if (knocked && std::fabs(t - 2.5) < 1e-9) knock(t);
    for (auto& e : tb.advance_to(t).events) events.push_back(std::move(e));
  }
  return events;
}

// One camera over the floor markers (nobody else sees what it sees), a
// robot driving across them; cam0 knocked `knock_in` along x at 2.5 s (0:
// never). The events up to `until_s`.
std::vector<AgentEvent> knocked_alone(double knock_in, double until_s) {
  FloorMarkers markers;
  TestbedConfig cfg = make_testbed(72, 54, 1, 1);
  cfg.markers_file = markers.path();
  add_robot(cfg, {12, 16, 0});
  ClosedLoopTestbed tb(cfg);
  tb.submit({1, "r0", {60, 38}, 200.0, 0.0});
  return events_with_knock(tb, cfg.cycle_s, until_s, knock_in != 0, [&](double) {
    const cv::Matx33d h = tb.camera("cam0").true_model().image_to_arena_homography();
    tb.camera("cam0").move_to(cv::Matx33d(1, 0, knock_in, 0, 1, 0, 0, 0, 1) * h);
  });
}

// A real camera (an image file the testbed reads as it would a device, on
// the wall clock) over the floor markers: stills of cam0's view rendered by
// a virtual testbed, cam0 knocked `knock_in` along x at 2.5 s (the file is
// rewritten with the knocked view). The events up to `until_s`.
std::vector<AgentEvent> knocked_real_camera(double knock_in, double until_s) {
  FloorMarkers markers;
  TestbedConfig cfg = make_testbed(72, 54, 1, 1);
  cfg.markers_file = markers.path();
  add_robot(cfg, {12, 16, 0});
  std::string still = "/tmp/mint-real-cam-XXXXXX.png";
  const int fd = mkstemps(still.data(), 4);
  CPPUNIT_ASSERT(fd >= 0);
  close(fd);
  ClosedLoopTestbed rendering(cfg);
  tracker::VirtualCamera& view = rendering.camera("cam0");
  const cv::Matx33d h = view.true_model().image_to_arena_homography();
  CPPUNIT_ASSERT(cv::imwrite(still, view.capture(0.0, {}).images.at(0)));
  CameraConfig real = cfg.cameras[0];
  real.homography = std::array<double, 9>{h(0, 0), h(0, 1), h(0, 2), h(1, 0), h(1, 1), h(1, 2), h(2, 0), h(2, 1), h(2, 2)};
  real.source = still;
  cfg.cameras = {real};
  ClosedLoopTestbed tb(cfg, {}, TestbedTime::Wall);
  std::vector<AgentEvent> events = events_with_knock(tb, cfg.cycle_s, until_s, knock_in != 0, [&](double t) {
    view.move_to(cv::Matx33d(1, 0, knock_in, 0, 1, 0, 0, 0, 1) * h);
    CPPUNIT_ASSERT(cv::imwrite(still, view.capture(t, {}).images.at(0)));
  });
  std::remove(still.c_str());
  return events;
}

}  // namespace

class CameraFaultsTest : public CppUnit::TestFixture {
  CPPUNIT_TEST_SUITE(CameraFaultsTest);
  CPPUNIT_TEST(a_camera_frozen_mid_move_is_reported_and_never_drives_the_robot_past_its_target);
  CPPUNIT_TEST(a_frozen_camera_is_left_out_and_another_covers);
  CPPUNIT_TEST(an_unplugged_camera_is_reopened_and_rejoins);
  CPPUNIT_TEST(a_moved_camera_is_reported_by_name_and_left_out);
  CPPUNIT_TEST(a_moved_camera_alone_is_found_by_its_floor_markers);
  CPPUNIT_TEST(a_camera_knocked_beyond_its_marker_rois_is_found_by_a_whole_frame_search);
  CPPUNIT_TEST(a_knocked_real_camera_is_found_by_its_floor_markers);
  CPPUNIT_TEST(a_recurring_fault_is_said_when_it_starts_rarely_while_it_lasts_and_when_it_ends);
  CPPUNIT_TEST_SUITE_END();

 public:
  void a_camera_frozen_mid_move_is_reported_and_never_drives_the_robot_past_its_target() {
    TestbedConfig cfg = make_testbed(72, 54, 1, 1);  // one camera: nobody else sees the robot
    const Point2 start{14, 14}, goal{56, 38};
    add_robot(cfg, {start.x, start.y, 0});
    ClosedLoopTestbed tb(cfg);
    tb.submit({1, "r0", goal, 200.0, 0.0});
    double frozen_at = -1, worst_past = -1e9;
    const RunStats s = run(tb, cfg, 25.0, [&](double t) {
      worst_past = std::max(worst_past, past_target(tb.true_pose("r0"), start, goal));
      // Mid-move, close to the target: stale poses would push it past.
      if (frozen_at < 0 && distance_to(tb.true_pose("r0"), goal) < 8.0) {
        tb.camera("cam0").set_frozen(true);
        frozen_at = t;
      }
      return true;
    });
    CPPUNIT_ASSERT(frozen_at > 0);
    const AgentEvent* fault = event_with(s, "fault", "camera cam0 frozen", "index not advancing");
    CPPUNIT_ASSERT_MESSAGE("no frozen-camera fault", fault);
    CPPUNIT_ASSERT_MESSAGE(std::to_string(fault->t_s) + " vs " + std::to_string(frozen_at),
                           fault->t_s <= frozen_at + 5 * cfg.cycle_s + 1e-9);
    CPPUNIT_ASSERT_EQUAL(1, events_with(s, "fault", "camera cam0 frozen"));  // once, not every cycle
    CPPUNIT_ASSERT_MESSAGE(std::to_string(worst_past), worst_past <= 1.0);
    // Paused as unseen, no pose from the frozen frames, and the move ends.
    CPPUNIT_ASSERT(has_event(s, "r0", "lost"));
    CPPUNIT_ASSERT(tb.last_pose("r0")->t_s <= frozen_at + 1e-9);
    CPPUNIT_ASSERT(!s.timed_out);
    const MoveOutcome* o = outcome_of(s, 1);
    CPPUNIT_ASSERT(o && !o->arrived);
    CPPUNIT_ASSERT_MESSAGE(reason_text(o->reason), reason_text(o->reason).find("lost") != std::string::npos);
  }

  void a_frozen_camera_is_left_out_and_another_covers() {
    TestbedConfig cfg = two_overlapping_cameras();
    add_robot(cfg, {14, 14, 0});
    ClosedLoopTestbed tb(cfg);
    const Point2 goal{58, 40};
    tb.submit({1, "r0", goal, 200.0, 0.0});
    const RunStats s = run(tb, cfg, 30.0, [&](double t) {
      if (std::fabs(t - 1.5) < 1e-6) tb.camera("cam0").set_frozen(true);
      return true;
    });
    CPPUNIT_ASSERT(event_with(s, "fault", "camera cam0 frozen", "left out"));
    CPPUNIT_ASSERT(!has_event(s, "r0", "lost"));
    const MoveOutcome* o = outcome_of(s, 1);
    CPPUNIT_ASSERT(o && o->arrived);
    CPPUNIT_ASSERT(distance_to(tb.true_pose("r0"), goal) < 0.3);
  }

  void an_unplugged_camera_is_reopened_and_rejoins() {
    TestbedConfig cfg = make_testbed(72, 54, 1, 1);
    add_robot(cfg, {14, 14, 0});
    ClosedLoopTestbed tb(cfg);
    const Point2 goal{56, 38};
    tb.submit({1, "r0", goal, 200.0, 0.0});
    const double unplug = 1.5, replug = 4.0;
    const RunStats s = run(tb, cfg, 30.0, [&](double t) {
      if (std::fabs(t - unplug) < 1e-6) tb.camera("cam0").set_connected(false);
      if (std::fabs(t - replug) < 1e-6) tb.camera("cam0").set_connected(true);
      return true;
    });
    const AgentEvent* gone = event_with(s, "fault", "camera cam0 unplugged", "reopened every");
    CPPUNIT_ASSERT(gone && gone->t_s <= unplug + 2 * cfg.cycle_s);
    // Asked again every 2 s, not every cycle, while it does not answer.
    const int tries = events_with(s, "fault", "camera: camera 'cam0'");
    CPPUNIT_ASSERT_MESSAGE(std::to_string(tries), tries >= 1 && tries <= 2);
    const AgentEvent* back = event_with(s, "camera", "camera cam0 answers again", "rejoined");
    CPPUNIT_ASSERT(back && back->t_s >= replug && back->t_s <= replug + 2.0 + 2 * cfg.cycle_s);
    // The only camera: no frame at all while it is out, every cycle, yet
    // said once when it starts and once when it ends (not 20 times a second).
    CPPUNIT_ASSERT_EQUAL(1, events_with(s, "fault", "tracking failed"));
    const AgentEvent* ended = event_with(s, "camera", "ended after", "tracking failed");
    CPPUNIT_ASSERT(ended);
    CPPUNIT_ASSERT_MESSAGE(ended->detail, ended->t_s >= replug && ended->t_s <= back->t_s + cfg.cycle_s + 1e-9);
    CPPUNIT_ASSERT(has_event(s, "r0", "lost") && has_event(s, "r0", "found"));
    const MoveOutcome* o = outcome_of(s, 1);
    CPPUNIT_ASSERT(o);
    CPPUNIT_ASSERT_MESSAGE(reason_text(o->reason), o->arrived);
    CPPUNIT_ASSERT(distance_to(tb.true_pose("r0"), goal) < 0.3);
  }

  void a_moved_camera_is_reported_by_name_and_left_out() {
    TestbedConfig cfg = two_overlapping_cameras();
    add_robot(cfg, {30, 25, 0.3});
    ClosedLoopTestbed tb(cfg);
    tb.advance_to(2.5);  // parked: both cameras agree where it is
    // cam1 is knocked: what it sees is 3 in off from what its calibration says.
    const cv::Matx33d h = tb.camera("cam1").true_model().image_to_arena_homography();
    const cv::Matx33d shift(1, 0, 3.0, 0, 1, 0, 0, 0, 1);
    tb.camera("cam1").move_to(shift * h);
    RunStats s;
    s.events = tb.advance_to(6.0).events;
    s.t_s = 6.0;
    const AgentEvent* moved = event_with(s, "fault", "camera cam1 moved", "parked robot r0");
    CPPUNIT_ASSERT_MESSAGE("no moved-camera fault", moved);
    CPPUNIT_ASSERT(moved->detail.find("cam0") != std::string::npos);  // who it disagrees with
    CPPUNIT_ASSERT(!event_with(s, "fault", "camera cam0 moved", ""));
    // Left out: the robot still drives on cam0 alone and arrives where asked.
    const Point2 goal{50, 36};
    tb.submit({1, "r0", goal, 200.0, s.t_s});
    s = run(tb, cfg, s.t_s + 25.0, s.t_s);
    const MoveOutcome* o = outcome_of(s, 1);
    CPPUNIT_ASSERT(o && o->arrived);
    CPPUNIT_ASSERT(distance_to(tb.true_pose("r0"), goal) < 0.3);
  }

  void a_moved_camera_alone_is_found_by_its_floor_markers() {
    // Knocked 2.5 in mid-move: no other camera and no parked robot to
    // compare with; its floor markers are ~22 px from where it expects them.
    RunStats s;
    s.events = knocked_alone(2.5, 8.0);
    const AgentEvent* moved = event_with(s, "fault", "camera cam0 moved: its floor markers are ",
                                         " px from where its calibration puts them");
    CPPUNIT_ASSERT_MESSAGE("no moved-camera fault", moved);
    // Two checks of its markers in a row, one every interval_s (2 s).
    CPPUNIT_ASSERT_MESSAGE(std::to_string(moved->t_s), moved->t_s > 2.5 && moved->t_s <= 2.5 + 4.0 + 1e-9);
    CPPUNIT_ASSERT_EQUAL(1, events_with(s, "fault", "camera cam0 moved"));  // once
    // Left out of the fit: the robot is lost (no camera left), not tracked through wrong pixels.
    bool lost_after = false;
    for (const auto& e : s.events) lost_after = lost_after || (e.kind == EventKind::Lost && e.t_s >= moved->t_s);
    CPPUNIT_ASSERT(lost_after);
    // Not knocked: the same run has no such fault (the markers agree, robot
    // on them or not).
    s.events = knocked_alone(0, 8.0);
    CPPUNIT_ASSERT_EQUAL(0, events_with(s, "fault", "camera cam0 moved"));
  }

  void a_knocked_real_camera_is_found_by_its_floor_markers() {
    // A real camera: the check's ROIs come from the tracker's own captures
    // (PiggybackSource), not a capture of their own.
    RunStats s;
    s.events = knocked_real_camera(2.5, 8.0);
    const AgentEvent* moved = event_with(s, "fault", "camera cam0 moved: its floor markers are ",
                                         " px from where its calibration puts them");
    CPPUNIT_ASSERT_MESSAGE("no moved-camera fault", moved);
    CPPUNIT_ASSERT_MESSAGE(std::to_string(moved->t_s), moved->t_s > 2.5 && moved->t_s <= 2.5 + 4.0 + 0.1);
    CPPUNIT_ASSERT_EQUAL(1, events_with(s, "fault", "camera cam0 moved"));
    s.events = knocked_real_camera(0, 8.0);
    CPPUNIT_ASSERT_EQUAL(0, events_with(s, "fault", "camera cam0 moved"));
  }

  void a_camera_knocked_beyond_its_marker_rois_is_found_by_a_whole_frame_search() {
    // Knocked 9 in, more than a marker's edge: its markers are outside the
    // ROIs they are looked for in. Two inconclusive checks, then two
    // displaced whole-frame ones (one every 2 s).
    RunStats s;
    s.events = knocked_alone(9.0, 12.0);
    const AgentEvent* moved = event_with(s, "fault", "camera cam0 moved: its floor markers are ", "whole-frame search");
    CPPUNIT_ASSERT_MESSAGE("no moved-camera fault", moved);
    CPPUNIT_ASSERT_MESSAGE(std::to_string(moved->t_s), moved->t_s > 2.5 && moved->t_s <= 2.5 + 8.0 + 1e-9);
    CPPUNIT_ASSERT_EQUAL(1, events_with(s, "fault", "camera cam0 moved"));
  }

  // RepeatedFaults itself, at 20 cycles a second: 25 s of a failure every
  // cycle, then 2 s without, with a second condition in between.
  void a_recurring_fault_is_said_when_it_starts_rarely_while_it_lasts_and_when_it_ends() {
    RepeatedFaults faults(10.0);
    std::vector<AgentEvent> events;
    int cycle = 0;
    for (; cycle < 500; ++cycle) {
      const double t = 0.05 * cycle;
      faults.recurred(t, "tracking", "tracking failed: no camera delivered a frame", 0.0, events);
      // Every 2 s, quiet for up to 2.5 s in between: one condition all along.
      if (cycle % 40 == 0) faults.recurred(t, "camera 'cam1'", "camera: camera 'cam1': no reply", 2.5, events);
      faults.end_cycle(t, events);
    }
    for (int k = 0; k < 40; ++k, ++cycle) faults.end_cycle(0.05 * cycle, events);
    std::vector<std::string> tracking, camera, ended;
    for (const auto& e : events) {
      if (e.kind == EventKind::Fault && e.detail.rfind("tracking failed", 0) == 0) tracking.push_back(e.detail);
      if (e.kind == EventKind::Fault && e.detail.rfind("camera: camera 'cam1'", 0) == 0) camera.push_back(e.detail);
      if (e.kind == EventKind::Camera && e.detail.rfind("ended after", 0) == 0) ended.push_back(e.detail);
    }
    // At 0 s, then at 10 s and 20 s with the count of the cycles in between.
    CPPUNIT_ASSERT_EQUAL(size_t{3}, tracking.size());
    CPPUNIT_ASSERT_EQUAL(std::string("tracking failed: no camera delivered a frame"), tracking[0]);
    CPPUNIT_ASSERT_MESSAGE(tracking[1],
                           tracking[1].find("still failing: 200 more times in the last 10.0 s") != std::string::npos);
    CPPUNIT_ASSERT_EQUAL(size_t{3}, camera.size());  // at 0, 10 and 20 s: the gaps of 2 s do not end it
    CPPUNIT_ASSERT_EQUAL(size_t{2}, ended.size());
    CPPUNIT_ASSERT_MESSAGE(ended[0], ended[0].find("ended after 500 cycles over 24.95 s: tracking failed") == 0);
    CPPUNIT_ASSERT_MESSAGE(ended[1], ended[1].find("camera: camera 'cam1'") != std::string::npos);
    CPPUNIT_ASSERT_EQUAL(size_t{0}, faults.open());
    CPPUNIT_ASSERT_THROW(RepeatedFaults(0.0), std::invalid_argument);
  }
};

CPPUNIT_TEST_SUITE_REGISTRATION(CameraFaultsTest);
