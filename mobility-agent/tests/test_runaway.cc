// A robot whose driver lost it (issue 11 item 2), at the controller's
// interface: a scripted driver reports LinkLost and later LinkRestored, the
// camera's tracks are given by hand. The robot is refused moves while out
// of control, still after its link is back until a full scan has found it
// (an ROI measurement around its old place is not enough), and takes moves
// again then; it is tracked every cycle meanwhile; a robot
// unseen while out of control is an obstacle whose zone grows at its last
// speed.
#include <cppunit/extensions/HelperMacros.h>

#include <cmath>
#include <deque>
#include <stdexcept>
#include <string>

#include "mobility-agent/bench/nav_world.hpp"
#include "mobility-agent/controller.hpp"

using namespace mint;
using namespace mint::agent;
using namespace mint::agent::navbench;

namespace {

// A driver that does what the test says: it stands, or has lost its robot.
class ScriptedPort final : public roomba::RobotPort {
 public:
  explicit ScriptedPort(Pose2 p) : pose_(p) {}
  roomba::StepId enqueue_rotate(double, double) override { return step(); }
  roomba::StepId enqueue_translate(double, double) override { return step(); }
  void cancel_all() override { pending_ = 0; }
  void stop_now() override { pending_ = 0; }
  void pause() override {}
  void resume() override {}
  void set_speed_limit(double mm_s) override { limit_ = mm_s; }
  double speed_limit() const override { return limit_; }
  Pose2 pose() const override { return pose_; }
  void reset_pose(const Pose2& p) override { pose_ = p; }
  roomba::DriverState state() const override { return state_; }
  std::string failure_reason() const override { return failure_; }
  std::size_t pending_steps() const override { return pending_; }
  std::vector<roomba::StepEvent> drain_events() override { return {}; }
  std::vector<roomba::DriverEvent> drain_driver_events() override {
    std::vector<roomba::DriverEvent> out(events_.begin(), events_.end());
    events_.clear();
    return out;
  }
  std::optional<roomba::BatteryLevel> battery() const override { return std::nullopt; }

  void lose(double t) {
    state_ = roomba::DriverState::Failed;
    failure_ = "serial link lost: cable pulled";
    pending_ = 0;
    events_.push_back({roomba::DriverEvent::Kind::LinkLost, t, failure_});
  }
  void restore(double t) {
    state_ = roomba::DriverState::Idle;
    failure_.clear();
    events_.push_back({roomba::DriverEvent::Kind::LinkRestored, t, "device reopened"});
  }
  long steps = 0;

 private:
  roomba::StepId step() {
    ++pending_;
    return ++steps;
  }
  Pose2 pose_;
  roomba::DriverState state_ = roomba::DriverState::Idle;
  std::string failure_;
  std::size_t pending_ = 0;
  double limit_ = 500;
  std::deque<roomba::DriverEvent> events_;
};

tracker::RobotTrack seen(const std::string& id, const Pose2& p, double t, bool full_scan = false) {
  tracker::RobotTrack k;
  k.full_scan = full_scan;
  k.robot_id = id;
  k.lost = false;
  k.measured = true;
  k.measured_at_s = t;
  k.pose = p;
  k.source = PoseOrigin::Model;
  return k;
}

tracker::RobotTrack unseen(const std::string& id) {
  tracker::RobotTrack k;
  k.robot_id = id;
  k.reason = "tag not found";
  return k;
}

bool refused(Controller& c, const MoveRequest& m, double t, const std::string& part) {
  StepReport rep;
  try {
    c.submit(m, t, rep);
  } catch (const std::invalid_argument& e) {
    return std::string(e.what()).find(part) != std::string::npos;
  }
  return false;
}

bool has(const StepReport& rep, const std::string& kind, const std::string& part) {
  for (const auto& e : rep.events)
    if (event_kind_name(e.kind) == kind && e.detail.find(part) != std::string::npos) return true;
  return false;
}

}  // namespace

class RunawayTest : public CppUnit::TestFixture {
  CPPUNIT_TEST_SUITE(RunawayTest);
  CPPUNIT_TEST(out_of_control_until_the_link_is_back_and_a_full_scan_found_it);
  CPPUNIT_TEST(an_unseen_runaway_grows_and_the_others_move_aside);
  CPPUNIT_TEST(robots_in_its_way_all_move_aside_in_the_same_cycle);
  CPPUNIT_TEST_SUITE_END();

 public:
  void out_of_control_until_the_link_is_back_and_a_full_scan_found_it() {
    TestbedConfig cfg = make_testbed(144, 120, 1, 1);
    add_robot(cfg, {30, 30, 0});
    ScriptedPort port(cfg.robots[0].start);
    Controller c(cfg, {{cfg.robots[0], &port}});
    const Pose2 p = cfg.robots[0].start;
    double t = 0;
    auto cycle = [&](bool camera_sees, bool full_scan = false) {
      t += 0.05;
      StepReport rep;
      c.update(t, {camera_sees ? seen("r0", p, t, full_scan) : unseen("r0")}, rep);
      return rep;
    };
    cycle(true);
    port.lose(t);
    StepReport rep = cycle(true);
    CPPUNIT_ASSERT(has(rep, "fault", "may still be moving"));
    CPPUNIT_ASSERT(refused(c, {1, "r0", {80, 60}, 200, t}, t, "out of control"));
    // Tracked every cycle while out of control, moving or not.
    CPPUNIT_ASSERT(c.predictions(t).at(0).moving);
    CPPUNIT_ASSERT(!c.predictions(t).at(0).rescan);
    port.restore(t);
    rep = cycle(false);  // link back, not seen yet
    CPPUNIT_ASSERT(has(rep, "found", "link back"));
    CPPUNIT_ASSERT(has(rep, "found", "once a full scan finds it"));
    CPPUNIT_ASSERT(refused(c, {2, "r0", {80, 60}, 200, t}, t, "out of control"));
    // The tracker is asked to find it afresh; a pose measured around the old one does not do.
    CPPUNIT_ASSERT(c.predictions(t).at(0).rescan);
    rep = cycle(true, false);
    CPPUNIT_ASSERT(!has(rep, "resume", "rejoined"));
    CPPUNIT_ASSERT(refused(c, {2, "r0", {80, 60}, 200, t}, t, "out of control"));
    rep = cycle(true, true);
    CPPUNIT_ASSERT(has(rep, "resume", "rejoined: link back and found by a full scan"));
    CPPUNIT_ASSERT(!c.predictions(t).at(0).rescan);
    StepReport accepted;
    c.submit({3, "r0", {80, 60}, 200, t}, t, accepted);
    cycle(true);
    CPPUNIT_ASSERT(port.steps > 0);  // it drives again
  }

  // r0 is lost while driving at 8 in/s and then no camera sees it: its zone
  // grows with the time since, so r1, standing 40 in to its side, is out
  // of its way at first and moves aside once the zone reaches it.
  void an_unseen_runaway_grows_and_the_others_move_aside() {
    TestbedConfig cfg = make_testbed(144, 120, 1, 1);
    add_robot(cfg, {30, 60, 0});
    add_robot(cfg, {60, 100, 0});
    ScriptedPort p0(cfg.robots[0].start), p1(cfg.robots[1].start);
    Controller c(cfg, {{cfg.robots[0], &p0}, {cfg.robots[1], &p1}});
    double t = 0;
    Pose2 r0 = cfg.robots[0].start;
    bool aside_early = false, aside_later = false;
    for (int k = 0; k < 200; ++k) {
      t += 0.05;
      if (k <= 10) r0.x += 8 * 0.05;  // driving along x, seen
      if (k == 10) p0.lose(t);
      StepReport rep;
      std::vector<tracker::RobotTrack> tracks = {k <= 10 ? seen("r0", r0, t) : unseen("r0"),
                                                 seen("r1", cfg.robots[1].start, t)};
      c.update(t, tracks, rep);
      const bool aside = has(rep, "plan", "moves aside");
      if (aside && k <= 12) aside_early = true;
      if (aside && k > 12) aside_later = true;
    }
    CPPUNIT_ASSERT(!aside_early);  // 40 in off its line: clear at first
    CPPUNIT_ASSERT(aside_later);   // then the unseen robot's zone reached it
  }

  // r0 is lost driving at 8 in/s towards r1 and r2, both standing on its
  // line: both move aside at once. (One robot's move aside used to cancel
  // another's not yet started that cycle, so only the last got its steps.)
  void robots_in_its_way_all_move_aside_in_the_same_cycle() {
    TestbedConfig cfg = make_testbed(144, 120, 1, 1);
    add_robot(cfg, {20, 60, 0});
    add_robot(cfg, {60, 64, 0});
    add_robot(cfg, {100, 56, 0});
    ScriptedPort p0(cfg.robots[0].start), p1(cfg.robots[1].start), p2(cfg.robots[2].start);
    Controller c(cfg, {{cfg.robots[0], &p0}, {cfg.robots[1], &p1}, {cfg.robots[2], &p2}});
    double t = 0;
    Pose2 r0 = cfg.robots[0].start;
    int asides = 0;
    for (int k = 0; k <= 4; ++k) {
      t += 0.05;
      r0.x += 8 * 0.05;
      if (k == 4) p0.lose(t);
      StepReport rep;
      c.update(t, {seen("r0", r0, t), seen("r1", cfg.robots[1].start, t), seen("r2", cfg.robots[2].start, t)}, rep);
      if (k == 4)
        for (const auto& e : rep.events) asides += e.kind == EventKind::Plan && e.detail.find("moves aside") != std::string::npos;
    }
    CPPUNIT_ASSERT_EQUAL(2, asides);
    CPPUNIT_ASSERT_MESSAGE("r1 drives out of the way", p1.steps > 0);
    CPPUNIT_ASSERT_MESSAGE("r2 drives out of the way", p2.steps > 0);
  }

};

CPPUNIT_TEST_SUITE_REGISTRATION(RunawayTest);
