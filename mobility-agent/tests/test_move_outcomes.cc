// How moves end when they cannot end by arriving, on the virtual testbed
// (faults injected for real in the virtual Roombas and cameras, judged by
// the true pose): a bumper or a cliff ends the move with that reason, held
// wheels with "no progress", a robot the cameras lost for lost_timeout_s
// with "lost", and one not seen for blind_pause_s stops even when few
// cycles passed; a low battery lets the move finish and refuses the next; a
// speed the robot cannot drive is refused; an operator stop halts every
// robot within a cycle, ends each move with "operator stop" and latches
// until resumed.
#include <cppunit/extensions/HelperMacros.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "mobility-agent/bench/nav_world.hpp"

using namespace mint;
using namespace mint::agent;
using namespace mint::agent::navbench;

namespace {

bool refused_naming(ClosedLoopTestbed& tb, const MoveRequest& request, const std::string& words) {
  try {
    tb.submit(request);
  } catch (const std::invalid_argument& e) {
    const std::string why = e.what();
    CPPUNIT_ASSERT_MESSAGE(why, why.find(words) != std::string::npos);
    return true;
  }
  return false;
}

// One robot driving across a 72 x 54 in arena from (10, 27) to (62, 27).
struct Crossing {
  explicit Crossing(const std::string& protocol = "sci", ControllerConfig controller = {})
      : cfg(make_testbed(72, 54, 1, 1)), tb((add_robot(cfg, {10, 27, 0}, protocol), cfg), controller) {
    tb.submit({1, "r0", goal, 200.0, 0.0});
  }
  // Runs until the move ends (or until_s), calling fault(t) before each cycle.
  template <typename Fault>
  RunStats run_with(double until_s, Fault fault) {
    return run(tb, cfg, until_s, [&](double t) {
      fault(t);
      return true;
    });
  }
  double short_of_goal() const { return distance(tb.true_pose("r0"), {goal.x, goal.y, 0}); }

  TestbedConfig cfg;
  ClosedLoopTestbed tb;
  Point2 goal{62, 27};
};

bool at(double t, double when) { return std::fabs(t - when) < 1e-6; }

}  // namespace

class MoveOutcomesTest : public CppUnit::TestFixture {
  CPPUNIT_TEST_SUITE(MoveOutcomesTest);
  CPPUNIT_TEST(operator_stop_halts_every_robot_and_latches);
  CPPUNIT_TEST(a_bump_ends_the_move);
  CPPUNIT_TEST(a_cliff_ends_the_move);
  CPPUNIT_TEST(held_wheels_end_the_move_with_no_progress);
  CPPUNIT_TEST(a_robot_lost_for_the_timeout_fails_its_move);
  CPPUNIT_TEST(a_robot_unseen_for_blind_pause_s_stops_whatever_the_cycles);
  CPPUNIT_TEST(a_low_battery_finishes_the_move_and_refuses_the_next);
  CPPUNIT_TEST(a_speed_the_robot_cannot_drive_is_refused);
  CPPUNIT_TEST_SUITE_END();

 public:
  void operator_stop_halts_every_robot_and_latches() {
    TestbedConfig cfg = make_testbed(72, 54, 1, 1);
    add_robot(cfg, {10, 12, 0});
    add_robot(cfg, {10, 42, 0}, "oi");
    ClosedLoopTestbed tb(cfg);
    tb.submit({1, "r0", {62, 12}, 300.0, 0.0});
    tb.submit({2, "r1", {62, 42}, 300.0, 0.0});
    double t = 0.0;
    while (t < 1.5) tb.advance_to(t += cfg.cycle_s);
    const Pose2 r0_moving = tb.true_pose("r0");
    CPPUNIT_ASSERT_MESSAGE("r0 never started", distance(r0_moving, cfg.robots[0].start) > 5.0);

    tb.operator_stop("test");
    CPPUNIT_ASSERT(tb.operator_stopped());
    StepReport rep = tb.advance_to(t += cfg.cycle_s);
    CPPUNIT_ASSERT_EQUAL(size_t(2), rep.outcomes.size());
    for (const MoveOutcome& o : rep.outcomes) {
      CPPUNIT_ASSERT(!o.arrived);
      CPPUNIT_ASSERT_EQUAL(kOperatorStopReason, reason_text(o.reason));
    }
    CPPUNIT_ASSERT(!tb.busy());
    // Within one cycle both robots are told to stand (DRIVE 0, no ramp);
    // the motors then stop within their deceleration, and nothing moves on.
    for (const char* id : {"r0", "r1"}) {
      CPPUNIT_ASSERT_EQUAL(0.0, tb.link(id).robot().commanded_left_mm_s());
      CPPUNIT_ASSERT_EQUAL(0.0, tb.link(id).robot().commanded_right_mm_s());
    }
    for (double until = t + 0.5; t < until;) tb.advance_to(t += cfg.cycle_s);
    const Pose2 r0_stopped = tb.true_pose("r0"), r1_stopped = tb.true_pose("r1");
    CPPUNIT_ASSERT_MESSAGE(std::to_string(distance(r0_moving, r0_stopped)), distance(r0_moving, r0_stopped) < 2.0);
    for (double until = t + 1.0; t < until;) tb.advance_to(t += cfg.cycle_s);
    CPPUNIT_ASSERT(distance(r0_stopped, tb.true_pose("r0")) < 0.02);
    CPPUNIT_ASSERT(distance(r1_stopped, tb.true_pose("r1")) < 0.02);
    CPPUNIT_ASSERT(refused_naming(tb, {3, "r0", {62, 12}, 300.0, t}, kOperatorStopReason));

    tb.operator_resume("test");
    CPPUNIT_ASSERT(!tb.operator_stopped());
    tb.submit({4, "r0", {62, 12}, 300.0, t});
    const RunStats s = run(tb, cfg, t + 30.0, t);
    const MoveOutcome* o = outcome_of(s, 4);
    CPPUNIT_ASSERT(o);
    CPPUNIT_ASSERT_MESSAGE(reason_text(o->reason), o->arrived);
  }

  void a_bump_ends_the_move() {
    Crossing c;
    const RunStats s = c.run_with(30.0, [&](double t) {
      if (at(t, 1.5)) c.tb.link("r0").robot().set_bumpers(true, false);
    });
    const MoveOutcome* o = outcome_of(s, 1);
    CPPUNIT_ASSERT(o);
    CPPUNIT_ASSERT_MESSAGE(reason_text(o->reason), !o->arrived && o->reason.kind == MoveEnd::Bump);
    CPPUNIT_ASSERT_MESSAGE(std::to_string(o->t_s), o->t_s < 2.0);
    CPPUNIT_ASSERT(c.short_of_goal() > 10.0);
  }

  void a_cliff_ends_the_move() {
    Crossing c("oi");
    const RunStats s = c.run_with(30.0, [&](double t) {
      if (at(t, 1.5)) c.tb.link("r0").robot().set_cliff(true);
    });
    const MoveOutcome* o = outcome_of(s, 1);
    CPPUNIT_ASSERT(o);
    CPPUNIT_ASSERT_MESSAGE(reason_text(o->reason), !o->arrived && o->reason.kind == MoveEnd::Cliff);
    CPPUNIT_ASSERT(c.short_of_goal() > 10.0);
  }

  void held_wheels_end_the_move_with_no_progress() {
    ControllerConfig controller;
    controller.stall_timeout_s = 3.0;
    Crossing c("sci", controller);
    const RunStats s = c.run_with(30.0, [&](double t) {
      if (at(t, 1.5)) c.tb.link("r0").robot().set_held(true);
    });
    const MoveOutcome* o = outcome_of(s, 1);
    CPPUNIT_ASSERT(o);
    CPPUNIT_ASSERT_MESSAGE(reason_text(o->reason), !o->arrived && o->reason.kind == MoveEnd::NoProgress);
    CPPUNIT_ASSERT_MESSAGE(std::to_string(o->t_s), o->t_s > 1.5 + 3.0 && o->t_s < 1.5 + 3.0 + 1.0);
    CPPUNIT_ASSERT(c.short_of_goal() > 10.0);
  }

  void a_robot_lost_for_the_timeout_fails_its_move() {
    ControllerConfig controller;
    controller.lost_timeout_s = 3.0;
    Crossing c("sci", controller);
    const RunStats s = c.run_with(30.0, [&](double t) {
      if (at(t, 1.5)) c.tb.scene().set_robot_present("r0", false);
    });
    CPPUNIT_ASSERT(has_event(s, "r0", "lost"));
    const MoveOutcome* o = outcome_of(s, 1);
    CPPUNIT_ASSERT(o);
    CPPUNIT_ASSERT_MESSAGE(reason_text(o->reason), !o->arrived && o->reason.kind == MoveEnd::Lost);
    CPPUNIT_ASSERT_MESSAGE(std::to_string(o->t_s), o->t_s > 1.5 + 3.0 && o->t_s < 1.5 + 3.0 + 0.5);
  }

  void a_robot_unseen_for_blind_pause_s_stops_whatever_the_cycles() {
    ControllerConfig controller;
    controller.lost_cycles = 1000;  // only the time counts
    controller.blind_pause_s = 1.0;
    Crossing c("sci", controller);
    double lost_at = -1.0;
    Pose2 stopped{};
    for (double t = c.cfg.cycle_s; t < 5.0; t += c.cfg.cycle_s) {
      if (std::fabs(t - 1.55) < 1e-6) c.tb.scene().set_robot_present("r0", false);
      for (const AgentEvent& e : c.tb.advance_to(t).events)
        if (e.kind == EventKind::Lost && lost_at < 0) lost_at = t;
      if (lost_at > 0 && std::fabs(t - (lost_at + 1.5)) < 1e-6) stopped = c.tb.true_pose("r0");  // after its ramp
    }
    CPPUNIT_ASSERT_MESSAGE(std::to_string(lost_at), lost_at >= 2.5 - 1e-6 && lost_at < 2.5 + 2 * c.cfg.cycle_s);
    CPPUNIT_ASSERT_MESSAGE(std::to_string(distance(stopped, c.tb.true_pose("r0"))),
                           distance(stopped, c.tb.true_pose("r0")) < 0.02);  // stands, unseen
  }

  void a_low_battery_finishes_the_move_and_refuses_the_next() {
    Crossing c("oi");
    const RunStats s = c.run_with(60.0, [&](double t) {
      if (at(t, 1.5)) c.tb.link("r0").robot().set_battery_charge(300.0);  // of 2700 mAh: 11 %
    });
    CPPUNIT_ASSERT(has_event(s, "r0", "battery"));
    const MoveOutcome* o = outcome_of(s, 1);
    CPPUNIT_ASSERT(o);
    CPPUNIT_ASSERT_MESSAGE(reason_text(o->reason), o->arrived);
    CPPUNIT_ASSERT(refused_naming(c.tb, {2, "r0", {10, 27}, 200.0, s.t_s}, "battery"));
  }

  void a_speed_the_robot_cannot_drive_is_refused() {
    Crossing c;
    CPPUNIT_ASSERT(refused_naming(c.tb, {2, "r0", {30, 27}, 2.0, 0.0}, "20 mm/s"));
  }
};

CPPUNIT_TEST_SUITE_REGISTRATION(MoveOutcomesTest);
