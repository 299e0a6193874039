// The driver against the virtual Roomba in virtual time (lockstep over a
// socketpair): steps, residual carry-over, pause/cancel/stop, speed limit,
// pose re-anchoring, watchdogs and hazards, for SCI and OI robots.
#include <cppunit/extensions/HelperMacros.h>

#include <cmath>
#include <limits>

#include "roomba/lockstep.hpp"

using namespace mint;
using namespace mint::roomba;

namespace {

struct Rig {
  explicit Rig(Protocol p, NoiseParams noise = NoiseParams::ideal(), Pose2 start = {24, 24, 0},
               DriverConfig dcfg = {}) {
    VirtualRoombaConfig rcfg;
    rcfg.noise = noise;
    rcfg.start = start;
    rcfg.seed = 11;
    dcfg.protocol = p;
    dcfg.initial_pose = start;
    link = std::make_unique<VirtualRobotLink>(clock, rcfg, dcfg);
    link->advance_to(0.3);  // handshake
    CPPUNIT_ASSERT(driver().state() == DriverState::Idle);
  }
  Driver& driver() { return link->driver(); }
  VirtualRoomba& robot() { return link->robot(); }
  void run_for(double s) {
    const double end = clock.now() + s;
    while (clock.now() < end - 1e-9) {
      link->advance_to(std::min(end, clock.now() + 0.05));
      for (auto& e : driver().drain_events()) events.push_back(e);
    }
  }
  // Runs 50 ms ticks until the queue is done (or max_s).
  void run_until_idle(double max_s = 60) {
    const double end = clock.now() + max_s;
    do {
      run_for(0.05);
    } while (clock.now() < end && driver().pending_steps() > 0 && driver().state() != DriverState::Failed);
  }
  int count(StepEvent::Kind k) const {
    int n = 0;
    for (const auto& e : events) n += e.kind == k;
    return n;
  }
  const StepEvent* last(StepEvent::Kind k) const {
    for (auto it = events.rbegin(); it != events.rend(); ++it)
      if (it->kind == k) return &*it;
    return nullptr;
  }
  VirtualClock clock;
  std::unique_ptr<VirtualRobotLink> link;
  std::vector<StepEvent> events;
};

}  // namespace

class DriverTest : public CppUnit::TestFixture {
  CPPUNIT_TEST_SUITE(DriverTest);
  CPPUNIT_TEST(square_path_ideal_sci);
  CPPUNIT_TEST(square_path_ideal_oi);
  CPPUNIT_TEST(noisy_robot_reaches_target_at_200);
  CPPUNIT_TEST(residual_is_carried_into_next_step);
  CPPUNIT_TEST(pause_and_resume_keep_the_queue);
  CPPUNIT_TEST(cancel_ramps_down_and_cancels_everything);
  CPPUNIT_TEST(stop_now_is_immediate);
  CPPUNIT_TEST(speed_limit_applies_at_once);
  CPPUNIT_TEST(reset_pose_reanchors);
  CPPUNIT_TEST(watchdog_controller_silent);
  CPPUNIT_TEST(watchdog_robot_silent);
  CPPUNIT_TEST(bump_fails_forward_step_only);
  CPPUNIT_TEST(wheel_drop_fails_driver);
  CPPUNIT_TEST(bad_steps_are_rejected);
  CPPUNIT_TEST(oi_stream_mode);
  CPPUNIT_TEST(full_turn_is_really_turned);
  CPPUNIT_TEST(camera_fix_past_the_goal_slows_before_reversing);
  CPPUNIT_TEST_SUITE_END();

  void square_path(Protocol p) {
    Rig r(p);
    for (int i = 0; i < 4; ++i) {
      r.driver().enqueue_translate(12, 150);
      r.driver().enqueue_rotate(kPi / 2, 100);
    }
    r.run_until_idle();
    CPPUNIT_ASSERT_EQUAL(8, r.count(StepEvent::Kind::Completed));
    CPPUNIT_ASSERT_EQUAL(8, r.count(StepEvent::Kind::Started));
    const Pose2 t = r.robot().true_pose();
    CPPUNIT_ASSERT_DOUBLES_EQUAL(24.0, t.x, 0.15);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(24.0, t.y, 0.15);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(0.0, wrap_angle(t.theta), 0.01);
    CPPUNIT_ASSERT(r.driver().state() == DriverState::Idle);
    CPPUNIT_ASSERT_EQUAL(0.0, r.robot().commanded_left_mm_s());
  }

 public:
  void square_path_ideal_sci() { square_path(Protocol::Sci); }
  void square_path_ideal_oi() { square_path(Protocol::Oi); }

  void noisy_robot_reaches_target_at_200() {
    for (Protocol p : {Protocol::Sci, Protocol::Oi}) {
      Rig r(p, NoiseParams{}, {24, 24, 0.5});
      r.driver().enqueue_translate(30, 200);
      r.run_until_idle();
      const Pose2 t = r.robot().true_pose();
      const Pose2 goal{24 + 30 * std::cos(0.5), 24 + 30 * std::sin(0.5), 0.5};
      CPPUNIT_ASSERT_MESSAGE(to_string(p), distance(t, goal) < 0.5);
      const StepEvent* done = r.last(StepEvent::Kind::Completed);
      CPPUNIT_ASSERT(done);
      CPPUNIT_ASSERT(std::abs(done->residual) < 0.1);
    }
  }

  void residual_is_carried_into_next_step() {
    DriverConfig cfg;
    cfg.position_tolerance_in = 1.0;  // let each step stop up to an inch short
    Rig r(Protocol::Sci, NoiseParams::ideal(), {24, 24, 0}, cfg);
    r.driver().enqueue_translate(10, 150);
    r.driver().enqueue_translate(10, 150);
    r.run_until_idle();
    CPPUNIT_ASSERT_EQUAL(2, r.count(StepEvent::Kind::Completed));
    const StepEvent& first = r.events[1];
    CPPUNIT_ASSERT(first.kind == StepEvent::Kind::Completed);
    CPPUNIT_ASSERT(first.residual > 0.1);  // really stopped short
    const StepEvent* second = r.last(StepEvent::Kind::Completed);
    // The second step aimed at 20 in from the start, not 10 in from where the first ended.
    CPPUNIT_ASSERT_DOUBLES_EQUAL(44.0 - second->residual, r.robot().true_pose().x, 0.05);
    CPPUNIT_ASSERT(second->residual < 1.0);
  }

  void pause_and_resume_keep_the_queue() {
    Rig r(Protocol::Oi);
    r.driver().enqueue_translate(20, 150);
    r.driver().enqueue_rotate(-kPi / 2, 100);
    r.run_for(1.5);
    r.driver().pause();
    r.run_for(1.0);
    CPPUNIT_ASSERT(r.driver().state() == DriverState::Paused);
    const Pose2 held = r.robot().true_pose();
    r.run_for(1.0);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(held.x, r.robot().true_pose().x, 1e-9);
    CPPUNIT_ASSERT_EQUAL(std::size_t{2}, r.driver().pending_steps());
    r.driver().resume();
    r.run_until_idle();
    CPPUNIT_ASSERT_EQUAL(2, r.count(StepEvent::Kind::Completed));
    CPPUNIT_ASSERT_DOUBLES_EQUAL(44.0, r.robot().true_pose().x, 0.1);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(-kPi / 2, r.robot().true_pose().theta, 0.01);
  }

  void cancel_ramps_down_and_cancels_everything() {
    Rig r(Protocol::Sci);
    r.driver().enqueue_translate(40, 200);
    r.driver().enqueue_translate(10, 200);
    r.run_for(2.5);
    const double before = r.robot().commanded_left_mm_s();
    CPPUNIT_ASSERT(before > 150);
    r.driver().cancel_all();
    r.link->advance_to(r.clock.now() + r.link->sub_step_s());
    const double after = r.robot().commanded_left_mm_s();
    CPPUNIT_ASSERT(after > 0 && after < before);  // ramped, not slammed
    r.run_for(2.0);
    CPPUNIT_ASSERT_EQUAL(0.0, r.robot().commanded_left_mm_s());
    CPPUNIT_ASSERT_EQUAL(2, r.count(StepEvent::Kind::Cancelled));
    CPPUNIT_ASSERT(r.driver().state() == DriverState::Idle);
    CPPUNIT_ASSERT_EQUAL(std::size_t{0}, r.driver().pending_steps());
  }

  void stop_now_is_immediate() {
    Rig r(Protocol::Oi);
    r.driver().enqueue_translate(40, 200);
    r.run_for(2.0);
    r.driver().stop_now();
    r.robot().service();  // the robot reads DRIVE_DIRECT 0 0 at once
    CPPUNIT_ASSERT_EQUAL(0.0, r.robot().commanded_left_mm_s());
    CPPUNIT_ASSERT_EQUAL(0.0, r.robot().commanded_right_mm_s());
    r.run_for(0.5);
    CPPUNIT_ASSERT_EQUAL(1, r.count(StepEvent::Kind::Cancelled));
    CPPUNIT_ASSERT(r.driver().state() == DriverState::Idle);
  }

  void speed_limit_applies_at_once() {
    Rig r(Protocol::Oi);
    r.driver().enqueue_translate(40, 250);
    r.run_for(2.5);
    CPPUNIT_ASSERT(r.robot().commanded_left_mm_s() > 200);
    r.driver().set_speed_limit(50);
    r.link->advance_to(r.clock.now() + r.link->sub_step_s());
    CPPUNIT_ASSERT(std::abs(r.robot().commanded_left_mm_s()) <= 50);
    CPPUNIT_ASSERT(std::abs(r.robot().commanded_right_mm_s()) <= 50);
    r.driver().set_speed_limit(0);  // stands, keeps the step
    r.run_for(0.5);
    CPPUNIT_ASSERT_EQUAL(0.0, r.robot().commanded_left_mm_s());
    CPPUNIT_ASSERT_EQUAL(std::size_t{1}, r.driver().pending_steps());
    r.driver().set_speed_limit(500);
    r.run_until_idle();
    CPPUNIT_ASSERT_DOUBLES_EQUAL(64.0, r.robot().true_pose().x, 0.1);
    CPPUNIT_ASSERT_THROW(r.driver().set_speed_limit(-1), std::invalid_argument);
  }

  void reset_pose_reanchors() {
    Rig r(Protocol::Sci);
    // Idle: the next steps start from the camera pose.
    r.driver().reset_pose({50, 50, kPi / 2});
    r.driver().enqueue_translate(10, 150);
    r.run_until_idle();
    CPPUNIT_ASSERT_DOUBLES_EQUAL(50.0, r.driver().pose().x, 0.05);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(60.0, r.driver().pose().y, 0.05);
    // Truth: the robot really stood at (24, 24, 0) and turned to pi/2 by the
    // estimate's reckoning, i.e. it drove 10 in along +x.
    // (SCI distance comes in whole mm and the stop tolerance is 0.04 in.)
    CPPUNIT_ASSERT_DOUBLES_EQUAL(34.0, r.robot().true_pose().x, 0.08);
    // Moving: goals stay in the arena; a camera fix saying "2 in further than
    // you think" makes the robot stop 2 in earlier.
    r.driver().reset_pose({34, 24, 0});
    r.driver().enqueue_translate(20, 150);
    r.run_for(1.0);
    Pose2 p = r.driver().pose();
    p.x += 2.0;
    r.driver().reset_pose(p);
    r.run_until_idle();
    CPPUNIT_ASSERT_DOUBLES_EQUAL(54.0, r.driver().pose().x, 0.05);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(52.0, r.robot().true_pose().x, 0.1);
  }

  void watchdog_controller_silent() {
    Rig r(Protocol::Sci);
    r.driver().enqueue_translate(40, 200);
    r.run_for(2.0);
    CPPUNIT_ASSERT(r.robot().commanded_left_mm_s() > 0);
    // The agent's loop stalls: the robot runs on, nobody polls.
    for (int i = 0; i < 40; ++i) {
      r.clock.advance_to(r.clock.now() + 0.025);
      r.robot().service();
    }
    r.driver().poll();
    CPPUNIT_ASSERT(r.driver().state() == DriverState::Failed);
    CPPUNIT_ASSERT(r.driver().failure_reason().find("controller silent") != std::string::npos);
    r.robot().service();
    CPPUNIT_ASSERT_EQUAL(0.0, r.robot().commanded_left_mm_s());
    const auto events = r.driver().drain_events();
    CPPUNIT_ASSERT(!events.empty() && events.back().kind == StepEvent::Kind::Failed);
    // New steps fail at once while failed; restart() recovers.
    r.driver().enqueue_rotate(1.0, 100);
    CPPUNIT_ASSERT(r.driver().drain_events().at(0).kind == StepEvent::Kind::Failed);
    CPPUNIT_ASSERT(r.driver().restart());
    r.run_for(0.5);
    CPPUNIT_ASSERT(r.driver().state() == DriverState::Idle);
  }

  void watchdog_robot_silent() {
    Rig r(Protocol::Oi);
    r.driver().enqueue_translate(40, 200);
    r.run_for(2.0);
    // The robot hangs (stops answering) while the link stays up.
    const double hang = r.clock.now();
    double failed_at = -1;
    for (int i = 0; i < 20 && failed_at < 0; ++i) {
      r.clock.advance_to(r.clock.now() + 0.025);
      r.driver().poll();
      if (r.driver().state() == DriverState::Failed) failed_at = r.clock.now();
    }
    CPPUNIT_ASSERT(failed_at > 0);
    const DriverConfig defaults;
    CPPUNIT_ASSERT(failed_at - hang <= defaults.reply_timeout_s + defaults.poll_period_s + 1e-9);
    CPPUNIT_ASSERT(r.driver().failure_reason().find("robot silent") != std::string::npos);
    r.robot().service();  // the stop the driver sent on failing reaches the robot
    CPPUNIT_ASSERT_EQUAL(0.0, r.robot().commanded_left_mm_s());
    // A robot that hangs may miss that stop: while the link stays open the
    // driver sends it again every stop_retry_period_s.
    const long commands = r.robot().stats().commands;
    for (int i = 0; i < 40; ++i) {
      r.clock.advance_to(r.clock.now() + 0.025);
      r.driver().poll();
    }
    r.robot().service();
    const long retries = r.driver().counters().stop_retries;
    CPPUNIT_ASSERT(retries >= 3 && retries <= 5);  // 1 s at one per 0.25 s
    CPPUNIT_ASSERT(r.robot().stats().commands >= commands + retries);  // each a wheels-0 command
    CPPUNIT_ASSERT(r.driver().state() == DriverState::Failed);
  }

  void bump_fails_forward_step_only() {
    Rig r(Protocol::Sci);
    r.driver().enqueue_translate(30, 200);
    r.driver().enqueue_rotate(1.0, 100);
    r.run_for(1.5);
    r.robot().set_bumpers(true, false);
    r.run_for(0.5);
    CPPUNIT_ASSERT_EQUAL(0.0, r.robot().commanded_left_mm_s());
    const StepEvent* f = r.last(StepEvent::Kind::Failed);
    CPPUNIT_ASSERT(f && f->reason == "bumper pressed");
    CPPUNIT_ASSERT_EQUAL(1, r.count(StepEvent::Kind::Cancelled));
    CPPUNIT_ASSERT(r.driver().state() == DriverState::Idle);
    const double x = r.robot().true_pose().x;
    r.driver().enqueue_translate(-5, 100);  // backing off is allowed
    r.run_until_idle();
    CPPUNIT_ASSERT_DOUBLES_EQUAL(x - 5, r.robot().true_pose().x, 0.1);
  }

  void wheel_drop_fails_driver() {
    for (Protocol p : {Protocol::Sci, Protocol::Oi}) {
      Rig r(p);
      r.driver().enqueue_translate(30, 200);
      r.run_for(1.0);
      r.robot().set_wheel_drop(true);
      r.run_for(0.2);
      CPPUNIT_ASSERT(r.driver().state() == DriverState::Failed);
      CPPUNIT_ASSERT(r.robot().mode() == Mode::Passive);  // the robot's own safe-mode reflex
      CPPUNIT_ASSERT_EQUAL(0.0, r.robot().commanded_left_mm_s());
      const std::string& why = r.driver().failure_reason();
      CPPUNIT_ASSERT_MESSAGE(why, why.find("wheel drop") != std::string::npos);
    }
  }

  void full_turn_is_really_turned() {
    Rig r(Protocol::Oi);
    r.driver().enqueue_rotate(2 * kPi, 129);  // wheel speed 129 on 235 mm: ~1.1 rad/s
    const double t0 = r.clock.now();
    r.run_until_idle();
    CPPUNIT_ASSERT_EQUAL(1, r.count(StepEvent::Kind::Completed));
    CPPUNIT_ASSERT(r.clock.now() - t0 > 2 * kPi / (129 / 117.5));  // not the zero-length short way
    CPPUNIT_ASSERT_DOUBLES_EQUAL(0.0, wrap_angle(r.robot().true_pose().theta), 0.01);
  }

  void camera_fix_past_the_goal_slows_before_reversing() {
    Rig r(Protocol::Oi);
    r.driver().enqueue_translate(30, 200);
    r.run_for(3.0);
    const double before = r.robot().commanded_left_mm_s();
    CPPUNIT_ASSERT(before > 150);
    Pose2 p = r.driver().pose();
    p.x += 25;  // the camera says: already 5 in past the goal
    r.driver().reset_pose(p);
    r.link->advance_to(r.clock.now() + r.link->sub_step_s());
    const double after = r.robot().commanded_left_mm_s();
    CPPUNIT_ASSERT(after > 0 && after < before);  // braking, still forward
    r.run_until_idle();
    CPPUNIT_ASSERT_DOUBLES_EQUAL(54.0, r.driver().pose().x, 0.1);  // came back to the goal
  }

  void oi_stream_mode() {
    DriverConfig cfg;
    cfg.oi_stream = true;
    Rig r(Protocol::Oi, NoiseParams{}, {24, 24, 0}, cfg);
    r.driver().enqueue_translate(20, 200);
    r.driver().enqueue_rotate(kPi / 2, 150);
    r.driver().enqueue_translate(10, 200);
    r.run_until_idle();
    CPPUNIT_ASSERT_EQUAL(3, r.count(StepEvent::Kind::Completed));
    CPPUNIT_ASSERT(distance(r.robot().true_pose(), Pose2{44, 34, 0}) < 0.5);
    CPPUNIT_ASSERT(r.robot().stats().stream_frames > 100);
    CPPUNIT_ASSERT_EQUAL(0L, r.robot().stats().replies);  // no QUERY_LIST at all
    // The robot hangs: no frames. The driver fails within the reply timeout.
    r.driver().enqueue_translate(20, 200);
    r.run_for(1.0);
    for (int i = 0; i < 8; ++i) {
      r.clock.advance_to(r.clock.now() + 0.025);
      r.driver().poll();
    }
    CPPUNIT_ASSERT(r.driver().state() == DriverState::Failed);
    CPPUNIT_ASSERT(r.driver().failure_reason().find("no stream frame") != std::string::npos);
  }

  void bad_steps_are_rejected() {
    Rig r(Protocol::Sci);
    CPPUNIT_ASSERT_THROW(r.driver().enqueue_translate(std::numeric_limits<double>::quiet_NaN(), 100),
                         std::invalid_argument);
    CPPUNIT_ASSERT_THROW(r.driver().enqueue_rotate(1.0, 0), std::invalid_argument);
    CPPUNIT_ASSERT_THROW(r.driver().enqueue_rotate(1.0, 501), std::invalid_argument);
    CPPUNIT_ASSERT_EQUAL(std::size_t{0}, r.driver().pending_steps());
  }
};
CPPUNIT_TEST_SUITE_REGISTRATION(DriverTest);
