// The virtual Roomba against the driver over a real pty: in virtual time
// (lockstep, deterministic: byte for byte the same run as over a
// socketpair), several robots on one clock, serial loss mid-move, and in
// real time with the wall clock and the robot on its own thread.
#include <cppunit/extensions/HelperMacros.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "roomba/fd_transport.hpp"
#include "roomba/lockstep.hpp"
#include "roomba/watchdog.hpp"

using namespace mint;
using namespace mint::roomba;

namespace {

struct Outcome {
  Pose2 truth, odometry;
  int completed = 0;
};

Outcome run_mission(Protocol p, VirtualRobotLink::Medium medium, unsigned seed) {
  VirtualClock clock;
  VirtualRoombaConfig rcfg;
  rcfg.seed = seed;
  rcfg.start = {30, 40, 0.2};
  DriverConfig dcfg;
  dcfg.protocol = p;
  dcfg.initial_pose = rcfg.start;
  VirtualRobotLink link(clock, rcfg, dcfg, medium);
  link.driver().enqueue_translate(15, 200);
  link.driver().enqueue_rotate(-kPi / 3, 150);
  link.driver().enqueue_translate(10, 100);
  Outcome o;
  for (double t = 0.05; t < 30 && (t < 0.5 || link.driver().pending_steps() > 0); t += 0.05) {
    link.advance_to(t);
    for (const auto& e : link.driver().drain_events()) o.completed += e.kind == StepEvent::Kind::Completed;
  }
  o.truth = link.robot().true_pose();
  o.odometry = link.driver().pose();
  return o;
}

}  // namespace

class LockstepTest : public CppUnit::TestFixture {
  CPPUNIT_TEST_SUITE(LockstepTest);
  CPPUNIT_TEST(pty_run_is_deterministic_and_equals_socketpair_and_pipe);
  CPPUNIT_TEST(several_robots_share_one_clock_independently);
  CPPUNIT_TEST(serial_loss_mid_move_over_pty);
  CPPUNIT_TEST(real_time_over_pty_with_wall_clock);
  CPPUNIT_TEST(real_time_watchdog_stops_a_stalled_controller);
  CPPUNIT_TEST_SUITE_END();

 public:
  void pty_run_is_deterministic_and_equals_socketpair_and_pipe() {
    for (Protocol p : {Protocol::Sci, Protocol::Oi}) {
      const Outcome a = run_mission(p, VirtualRobotLink::Medium::Pty, 5);
      const Outcome b = run_mission(p, VirtualRobotLink::Medium::Pty, 5);
      const Outcome c = run_mission(p, VirtualRobotLink::Medium::SocketPair, 5);
      const Outcome d = run_mission(p, VirtualRobotLink::Medium::Memory, 5);
      CPPUNIT_ASSERT_EQUAL(3, a.completed);
      CPPUNIT_ASSERT_EQUAL(a.truth.x, b.truth.x);
      CPPUNIT_ASSERT_EQUAL(a.truth.theta, b.truth.theta);
      CPPUNIT_ASSERT_EQUAL(a.odometry.y, b.odometry.y);
      CPPUNIT_ASSERT_EQUAL(a.truth.x, c.truth.x);
      CPPUNIT_ASSERT_EQUAL(a.truth.y, c.truth.y);
      CPPUNIT_ASSERT_EQUAL(a.truth.x, d.truth.x);  // the in-process pipe: the same bytes, the same run
      CPPUNIT_ASSERT_EQUAL(a.truth.theta, d.truth.theta);
      CPPUNIT_ASSERT_EQUAL(a.odometry.y, d.odometry.y);
      // And it got there: 15 in at 0.2 rad, turn -60 deg, 10 in.
      const double th = 0.2 - kPi / 3;
      const Point2 goal{30 + 15 * std::cos(0.2) + 10 * std::cos(th), 40 + 15 * std::sin(0.2) + 10 * std::sin(th)};
      CPPUNIT_ASSERT(distance(Point2{a.truth.x, a.truth.y}, goal) < 0.5);
    }
  }

  void several_robots_share_one_clock_independently() {
    VirtualClock clock;
    std::vector<std::unique_ptr<VirtualRobotLink>> links;
    for (unsigned i = 0; i < 3; ++i) {
      VirtualRoombaConfig rcfg;
      rcfg.seed = 5;  // same seed as run_mission's robot for i == 0
      rcfg.start = {30, 40, 0.2};
      DriverConfig dcfg;
      dcfg.protocol = i == 1 ? Protocol::Oi : Protocol::Sci;
      dcfg.initial_pose = rcfg.start;
      if (i == 2) rcfg.seed = 99;
      links.push_back(std::make_unique<VirtualRobotLink>(clock, rcfg, dcfg));
      links.back()->driver().enqueue_translate(15, 200);
      links.back()->driver().enqueue_rotate(-kPi / 3, 150);
      links.back()->driver().enqueue_translate(10, 100);
    }
    std::vector<VirtualRobotLink*> raw;
    for (auto& l : links) raw.push_back(l.get());
    for (double t = 0.05; t < 30; t += 0.05) advance_lockstep(clock, raw, t, 0.025);
    const Outcome alone = run_mission(Protocol::Sci, VirtualRobotLink::Medium::SocketPair, 5);
    CPPUNIT_ASSERT_EQUAL(alone.truth.x, links[0]->robot().true_pose().x);  // unaffected by the others
    CPPUNIT_ASSERT(links[2]->robot().true_pose().x != alone.truth.x);
    for (auto& l : links) CPPUNIT_ASSERT_EQUAL(std::size_t{0}, l->driver().pending_steps());
  }

  void serial_loss_mid_move_over_pty() {
    for (Protocol p : {Protocol::Sci, Protocol::Oi}) {
      VirtualClock clock;
      VirtualRoombaConfig rcfg;
      DriverConfig dcfg;
      dcfg.protocol = p;
      VirtualRobotLink link(clock, rcfg, dcfg, VirtualRobotLink::Medium::Pty);
      link.driver().enqueue_translate(40, 200);
      link.driver().enqueue_rotate(1, 100);
      link.advance_to(2.0);
      CPPUNIT_ASSERT(link.driver().state() == DriverState::Moving);
      link.robot().sever_link();  // the cable is pulled
      const double cut = clock.now();
      while (link.driver().state() != DriverState::Failed && clock.now() < cut + 1.0)
        link.advance_to(clock.now() + link.sub_step_s());
      CPPUNIT_ASSERT(link.driver().state() == DriverState::Failed);
      CPPUNIT_ASSERT(clock.now() - cut <= dcfg.poll_period_s + 1e-9);  // within one poll period
      const std::string& why = link.driver().failure_reason();
      CPPUNIT_ASSERT_MESSAGE(why, why.find("serial link lost") != std::string::npos);
      int failed = 0;
      for (const auto& e : link.driver().drain_events()) failed += e.kind == StepEvent::Kind::Failed;
      CPPUNIT_ASSERT_EQUAL(2, failed);
      link.advance_to(clock.now() + 0.5);  // polling a failed driver is harmless
      CPPUNIT_ASSERT(!link.driver().restart());
    }
  }

  void real_time_watchdog_stops_a_stalled_controller() {
    WallClock clock;
    std::string slave;
    auto master = FdTransport::open_pty_master(slave);
    VirtualRoombaConfig rcfg;
    rcfg.noise = NoiseParams::ideal();
    VirtualRoomba robot(clock, std::move(master), rcfg);
    std::atomic<bool> stop{false};
    std::thread robot_thread([&] {
      while (!stop) {
        robot.service();
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
      }
    });
    DriverConfig dcfg;
    dcfg.reply_timeout_s = 1.0;  // only the controller watchdog is under test here
    Driver driver(clock, open_serial(slave, 57600), dcfg);
    DriverWatchdog watchdog(driver, 0.02);
    driver.enqueue_translate(40, 150);
    const double start = clock.now();
    while (clock.now() < start + 2.0) {
      driver.poll();
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    CPPUNIT_ASSERT_MESSAGE(driver.failure_reason(), driver.state() == DriverState::Moving);
    const double x_at_stall = driver.pose().x;
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // the agent's loop hangs
    stop = true;
    robot_thread.join();
    CPPUNIT_ASSERT_EQUAL(1, watchdog.trips());
    CPPUNIT_ASSERT(driver.state() == DriverState::Failed);
    CPPUNIT_ASSERT(driver.failure_reason().find("controller silent") != std::string::npos);
    CPPUNIT_ASSERT_EQUAL(0.0, robot.commanded_left_mm_s());
    // Unattended for 1.5 s at 150 mm/s it would have gone 8.9 in further;
    // the watchdog stopped it after about controller_timeout_s (0.5 s).
    CPPUNIT_ASSERT(robot.true_pose().x < x_at_stall + 4.5);
  }

  void real_time_over_pty_with_wall_clock() {
    WallClock clock;
    std::string slave;
    auto master = FdTransport::open_pty_master(slave);
    VirtualRoombaConfig rcfg;
    rcfg.protocol = Protocol::Oi;
    rcfg.start = {10, 10, 0};
    VirtualRoomba robot(clock, std::move(master), rcfg);
    std::atomic<bool> stop{false};
    std::thread robot_thread([&] {  // what mint-roomba-sim does
      while (!stop) {
        robot.service();
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
      }
    });
    DriverConfig dcfg;
    dcfg.protocol = Protocol::Oi;
    dcfg.initial_pose = rcfg.start;
    // A loaded test machine may starve a thread for a while: this test is
    // about real time working, not about latency.
    dcfg.reply_timeout_s = 1.0;
    dcfg.controller_timeout_s = 2.0;
    Driver driver(clock, open_serial(slave, 115200), dcfg);
    driver.enqueue_translate(4, 150);
    const double deadline = clock.now() + 10;
    bool started = false;
    while (clock.now() < deadline) {
      driver.poll();
      started = started || driver.state() == DriverState::Moving;
      if (started && driver.pending_steps() == 0) break;
      if (driver.state() == DriverState::Failed) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    stop = true;
    robot_thread.join();
    CPPUNIT_ASSERT_MESSAGE(driver.failure_reason(), driver.state() == DriverState::Idle);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(14.0, robot.true_pose().x, 0.3);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(14.0, driver.pose().x, 0.1);
  }
};
CPPUNIT_TEST_SUITE_REGISTRATION(LockstepTest);
