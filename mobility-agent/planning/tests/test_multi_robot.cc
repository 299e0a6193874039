// Multi-robot conflicts: every scenario is planned, then simulated forward
// with the schedules' commanded velocities; all robots must arrive and the
// centres must never come closer than the collision threshold.
#include <cppunit/extensions/HelperMacros.h>

#include <cmath>

#include "mobility-agent/planning/multi_robot.hpp"
#include "mobility-agent/planning/tests/planning_test_support.hpp"

using namespace mint;
using namespace mint::agent::planning;
using namespace mint::agent::planning::testing;

namespace {

constexpr double kThreshold = 14.4;  // 13.4 in Roomba diameter + 1 in

PlannerConfig planner_config() {
  PlannerConfig c;
  c.robot_radius_in = 6.7;
  c.margin_in = 1.0;
  return c;
}

MultiRobotConfig multi_config() {
  MultiRobotConfig c;
  c.collision_threshold_in = kThreshold;
  return c;
}

RobotTask moving(const std::string& id, Pose2 pose, Point2 goal) {
  RobotTask t;
  t.id = id;
  t.pose = pose;
  t.goal = goal;
  return t;
}

RobotTask parked(const std::string& id, Pose2 pose) {
  RobotTask t;
  t.id = id;
  t.pose = pose;
  return t;
}

double heading(Point2 from, Point2 to) { return std::atan2(to.y - from.y, to.x - from.x); }

bool has_event(const MultiRobotPlan& plan, const std::string& robot, const std::string& kind) {
  for (const auto& e : plan.events)
    if (e.robot == robot && event_kind_name(e.kind) == kind) return true;
  return false;
}

// Plans, simulates and checks: arrival within 0.1 in, separation >= threshold.
SimResult plan_and_simulate(const PathPlanner& planner, const std::vector<RobotTask>& tasks, MultiRobotPlan* out) {
  MultiRobotPlanner multi(planner, multi_config());
  *out = multi.plan(tasks, 0.0);
  std::vector<const Trajectory*> plans;
  std::vector<Pose2> starts;
  for (size_t i = 0; i < tasks.size(); ++i) {
    plans.push_back(&out->robots[i].trajectory);
    starts.push_back(tasks[i].pose);
  }
  SimResult sim =
      simulate(plans, starts, 0.0, out->end_s + 0.5, planner.arena().width_in, planner.arena().height_in, 0.01);
  for (size_t i = 0; i < tasks.size(); ++i) {
    const RobotSchedule& s = out->robots[i];
    if (!tasks[i].goal) continue;
    CPPUNIT_ASSERT_MESSAGE(tasks[i].id + ": " + s.failure, s.ok);
    const double err = distance(Point2{sim.final_poses[i].x, sim.final_poses[i].y}, *tasks[i].goal);
    CPPUNIT_ASSERT_MESSAGE(tasks[i].id + " did not arrive, off by " + std::to_string(err), err < 0.1);
  }
  CPPUNIT_ASSERT_MESSAGE("min separation " + std::to_string(sim.min_separation), sim.min_separation >= kThreshold);
  CPPUNIT_ASSERT(out->min_separation_in >= kThreshold);
  CPPUNIT_ASSERT(sim.min_wall_clearance >= 7.7 - 1e-6);
  return sim;
}

}  // namespace

class MultiRobotTest : public CppUnit::TestFixture {
  CPPUNIT_TEST_SUITE(MultiRobotTest);
  CPPUNIT_TEST(independent_robots_keep_their_shortest_paths);
  CPPUNIT_TEST(crossing_robots_pause_before_the_conflict);
  CPPUNIT_TEST(head_on_swap_steps_aside);
  CPPUNIT_TEST(short_swap_needs_the_other_to_wait);
  CPPUNIT_TEST(swap_through_a_one_lane_corridor);
  CPPUNIT_TEST(parked_robot_in_the_path_is_detoured);
  CPPUNIT_TEST(parked_robot_on_the_target_is_moved_aside);
  CPPUNIT_TEST(parked_robot_on_the_target_fails_with_reason_when_not_movable);
  CPPUNIT_TEST(a_parked_robot_that_cannot_drive_is_never_moved_aside);
  CPPUNIT_TEST(ring_of_four_rotates_without_deadlock);
  CPPUNIT_TEST(planning_is_deterministic);
  CPPUNIT_TEST(robot_that_cannot_be_planned_stays_put_as_obstacle);
  CPPUNIT_TEST(duplicate_ids_are_rejected);
  CPPUNIT_TEST(degenerate_requests_are_handled);
  CPPUNIT_TEST(schedule_steps_carry_pause_reasons);
  CPPUNIT_TEST(order_search_stops_at_the_work_bound);
  CPPUNIT_TEST_SUITE_END();

 public:
  void independent_robots_keep_their_shortest_paths() {
    PathPlanner planner({144, 120}, {}, planner_config());
    MultiRobotPlan plan;
    plan_and_simulate(planner, {moving("r0", {20, 20, 0}, {120, 20}), moving("r1", {20, 100, 0}, {120, 100})}, &plan);
    for (const RobotSchedule& s : plan.robots) {
      CPPUNIT_ASSERT(s.route.pauses.empty());
      CPPUNIT_ASSERT_DOUBLES_EQUAL(100.0, s.route.length_in(), 1e-9);
    }
  }

  void crossing_robots_pause_before_the_conflict() {
    PathPlanner planner({144, 120}, {}, planner_config());
    // Perpendicular paths crossing at (72, 60), same timing: they would meet.
    MultiRobotPlan plan;
    plan_and_simulate(planner, {moving("r0", {22, 60, 0}, {122, 60}), moving("r1", {72, 10, kPi / 2}, {72, 110})},
                      &plan);
    const RobotSchedule* r0 = plan.find("r0");
    const RobotSchedule* r1 = plan.find("r1");
    CPPUNIT_ASSERT(r0->route.pauses.empty());  // higher priority keeps going
    CPPUNIT_ASSERT_EQUAL(size_t{1}, r1->route.pauses.size());
    CPPUNIT_ASSERT(has_event(plan, "r1", "pause"));
    // The pause point is before the crossing and off r0's sweep.
    const Point2 at = r1->route.point_at_arc(r1->route.pauses[0].at_arc_in);
    CPPUNIT_ASSERT(at.y < 60.0 - kThreshold);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(100.0, r1->route.length_in(), 1e-9);  // same path, only later
  }

  void head_on_swap_steps_aside() {
    PathPlanner planner({144, 120}, {}, planner_config());
    const Point2 a{24, 60}, b{120, 60};
    MultiRobotPlan plan;
    plan_and_simulate(planner, {moving("r0", {a.x, a.y, 0}, b), moving("r1", {b.x, b.y, kPi}, a)}, &plan);
    CPPUNIT_ASSERT(has_event(plan, "r1", "replan"));
  }

  void short_swap_needs_the_other_to_wait() {
    PathPlanner planner({144, 120}, {}, planner_config());
    const Point2 a{50, 60}, b{80, 60};
    MultiRobotPlan plan;
    plan_and_simulate(planner, {moving("r0", {a.x, a.y, 0}, b), moving("r1", {b.x, b.y, kPi}, a)}, &plan);
  }

  void swap_through_a_one_lane_corridor() {
    // Walls leave a 20 in band for robot centres: two robots cannot pass inside.
    const Polygon lower{{40, 0}, {104, 0}, {104, 42.3}, {40, 42.3}};
    const Polygon upper{{40, 77.7}, {104, 77.7}, {104, 120}, {40, 120}};
    PathPlanner planner({144, 120}, {lower, upper}, planner_config());
    MultiRobotPlan plan;
    plan_and_simulate(planner, {moving("r0", {20, 60, 0}, {124, 60}), moving("r1", {124, 60, kPi}, {20, 60})}, &plan);
    // Both went through the corridor (no way around it), one after the other.
    for (const RobotSchedule& s : plan.robots) CPPUNIT_ASSERT(s.route.length_in() < 104.0 + 2.0 * 20.0);
  }

  void parked_robot_in_the_path_is_detoured() {
    PathPlanner planner({144, 120}, {}, planner_config());
    MultiRobotPlan plan;
    plan_and_simulate(planner, {moving("r0", {20, 60, 0}, {124, 60}), parked("r1", {72, 62, 1.0})}, &plan);
    const RobotSchedule* r0 = plan.find("r0");
    CPPUNIT_ASSERT(r0->route.waypoints.size() > 2);
    CPPUNIT_ASSERT(r0->route.length_in() < 104.0 * 1.15);
    CPPUNIT_ASSERT(!plan.find("r1")->moving);
  }

  void parked_robot_on_the_target_is_moved_aside() {
    PathPlanner planner({144, 120}, {}, planner_config());
    MultiRobotPlan plan;
    std::vector<RobotTask> tasks = {moving("r0", {20, 60, 0}, {100, 60}), parked("r1", {104, 60, 0})};
    const SimResult sim = plan_and_simulate(planner, tasks, &plan);
    const RobotSchedule* r1 = plan.find("r1");
    CPPUNIT_ASSERT(r1->ok);
    CPPUNIT_ASSERT_EQUAL(std::string("r0"), r1->moved_aside_for);
    CPPUNIT_ASSERT(has_event(plan, "r1", "replan"));
    // r1 ends off r0's target; r0 arrived (checked by plan_and_simulate).
    CPPUNIT_ASSERT(distance(Point2{sim.final_poses[1].x, sim.final_poses[1].y}, {100, 60}) >= kThreshold);
  }

  void parked_robot_on_the_target_fails_with_reason_when_not_movable() {
    PathPlanner planner({144, 120}, {}, planner_config());
    MultiRobotConfig c = multi_config();
    c.move_parked_robots_off_targets = false;
    MultiRobotPlanner multi(planner, c);
    const MultiRobotPlan plan = multi.plan({moving("r0", {20, 60, 0}, {100, 60}), parked("r1", {104, 60, 0})}, 0.0);
    const RobotSchedule* r0 = plan.find("r0");
    CPPUNIT_ASSERT(!r0->ok);
    CPPUNIT_ASSERT(r0->failure.find("occupied by robot r1") != std::string::npos);
    CPPUNIT_ASSERT(has_event(plan, "r0", "fault"));
    // It stays where it is.
    CPPUNIT_ASSERT_DOUBLES_EQUAL(20.0, r0->trajectory.pose_at(50.0).x, 1e-12);
  }

  // Its driver failed (a cliff): on the requester's target it stays, and
  // the requester fails naming it; on the requester's only way it stays
  // too and the requester goes around it.
  void a_parked_robot_that_cannot_drive_is_never_moved_aside() {
    PathPlanner planner({144, 120}, {}, planner_config());
    MultiRobotPlanner multi(planner, multi_config());
    RobotTask stuck = parked("r1", {104, 60, 0});
    stuck.movable = false;
    MultiRobotPlan plan = multi.plan({moving("r0", {20, 60, 0}, {100, 60}), stuck}, 0.0);
    CPPUNIT_ASSERT(plan.find("r1")->moved_aside_for.empty());
    CPPUNIT_ASSERT(!plan.find("r1")->moving);
    CPPUNIT_ASSERT(!plan.find("r0")->ok);
    CPPUNIT_ASSERT_MESSAGE(plan.find("r0")->failure, plan.find("r0")->failure.find("occupied by robot r1") != std::string::npos);
    stuck.pose = {72, 62, 1.0};  // in the way, not on the target
    const SimResult sim = plan_and_simulate(planner, {moving("r0", {20, 60, 0}, {124, 60}), stuck}, &plan);
    CPPUNIT_ASSERT(plan.find("r1")->moved_aside_for.empty() && !plan.find("r1")->moving);
    CPPUNIT_ASSERT(plan.find("r0")->route.waypoints.size() > 2);  // around it
    CPPUNIT_ASSERT_DOUBLES_EQUAL(72.0, sim.final_poses[1].x, 1e-9);
  }

  void ring_of_four_rotates_without_deadlock() {
    PathPlanner planner({144, 120}, {}, planner_config());
    const Point2 p[4] = {{40, 30}, {100, 30}, {100, 90}, {40, 90}};
    std::vector<RobotTask> tasks;
    for (int i = 0; i < 4; ++i) {
      const Point2 next = p[(i + 1) % 4];
      // Facing away from the next corner: everyone has to turn first.
      tasks.push_back(moving("r" + std::to_string(i), {p[i].x, p[i].y, heading(next, p[i])}, next));
    }
    MultiRobotPlan plan;
    plan_and_simulate(planner, tasks, &plan);
  }

  void planning_is_deterministic() {
    PathPlanner planner({144, 120}, {{{60, 50}, {84, 50}, {84, 70}, {60, 70}}}, planner_config());
    MultiRobotPlanner multi(planner, multi_config());
    const std::vector<RobotTask> tasks = {moving("r0", {20, 60, 0}, {124, 60}), moving("r1", {124, 58, kPi}, {20, 62}),
                                          moving("r2", {72, 15, 0}, {72, 105})};
    const MultiRobotPlan a = multi.plan(tasks, 3.0);
    const MultiRobotPlan b = multi.plan(tasks, 3.0);
    CPPUNIT_ASSERT_EQUAL(a.events.size(), b.events.size());
    for (size_t i = 0; i < a.robots.size(); ++i) {
      CPPUNIT_ASSERT_EQUAL(a.robots[i].trajectory.steps().size(), b.robots[i].trajectory.steps().size());
      CPPUNIT_ASSERT_EQUAL(a.robots[i].trajectory.end_s(), b.robots[i].trajectory.end_s());
    }
  }

  void robot_that_cannot_be_planned_stays_put_as_obstacle() {
    PathPlanner planner({144, 120}, {}, planner_config());
    MultiRobotPlan plan;
    MultiRobotPlanner multi(planner, multi_config());
    // r1's target is outside the arena; r0 drives through r1's spot and must go around it.
    plan = multi.plan({moving("r0", {20, 60, 0}, {124, 60}), moving("r1", {72, 60, 0}, {200, 60})}, 0.0);
    CPPUNIT_ASSERT(!plan.find("r1")->ok);
    CPPUNIT_ASSERT(plan.find("r1")->path_status == PathStatus::target_outside_arena);
    CPPUNIT_ASSERT(plan.find("r0")->ok);
    CPPUNIT_ASSERT(plan.min_separation_in >= kThreshold);
  }

  void duplicate_ids_are_rejected() {
    PathPlanner planner({144, 120}, {}, planner_config());
    MultiRobotPlanner multi(planner, multi_config());
    CPPUNIT_ASSERT_THROW(multi.plan({parked("r0", {20, 20, 0}), parked("r0", {50, 50, 0})}, 0.0),
                         std::invalid_argument);
    MultiRobotConfig bad = multi_config();
    bad.collision_threshold_in = -1.0;
    try {
      MultiRobotPlanner broken(planner, bad);
      CPPUNIT_FAIL("negative collision threshold accepted");
    } catch (const std::invalid_argument& e) {
      CPPUNIT_ASSERT(std::string(e.what()).find("collision_threshold_in") != std::string::npos);
    }
  }

  void degenerate_requests_are_handled() {
    PathPlanner planner({144, 120}, {}, planner_config());
    MultiRobotPlanner multi(planner, multi_config());
    const MultiRobotPlan none = multi.plan({}, 0.0);
    CPPUNIT_ASSERT(none.robots.empty());
    // Already at the target: nothing to do, arrives at once.
    const MultiRobotPlan here = multi.plan({moving("r0", {50, 50, 1.0}, {50, 50})}, 7.0);
    CPPUNIT_ASSERT(here.robots[0].ok);
    CPPUNIT_ASSERT(here.robots[0].trajectory.steps().empty());
    CPPUNIT_ASSERT_DOUBLES_EQUAL(7.0, here.robots[0].trajectory.end_s(), 1e-12);
    // A start outside the arena fails that robot only, with the reason.
    const MultiRobotPlan out =
        multi.plan({moving("r0", {-5, 50, 0}, {50, 50}), moving("r1", {20, 100, 0}, {120, 100})}, 0.0);
    CPPUNIT_ASSERT(!out.robots[0].ok);
    CPPUNIT_ASSERT(out.robots[0].path_status == PathStatus::start_outside_arena);
    CPPUNIT_ASSERT(out.robots[1].ok);
  }

  void schedule_steps_carry_pause_reasons() {
    PathPlanner planner({144, 120}, {}, planner_config());
    MultiRobotPlanner multi(planner, multi_config());
    const MultiRobotPlan plan =
        multi.plan({moving("r0", {22, 60, 0}, {122, 60}), moving("r1", {72, 10, kPi / 2}, {72, 110})}, 0.0);
    const RobotSchedule* r1 = plan.find("r1");
    bool found = false;
    for (const Step& s : r1->trajectory.steps()) {
      if (s.kind != StepKind::wait) continue;
      found = true;
      CPPUNIT_ASSERT(s.reason.find("yield to robot r0") != std::string::npos);
      CPPUNIT_ASSERT(s.duration_s > 0.0);
      // Resume condition in the other's progress, for execution on tracked poses.
      CPPUNIT_ASSERT_EQUAL(std::string("r0"), s.yield_to);
      CPPUNIT_ASSERT(s.until_other_arc_in > 0.0);
      CPPUNIT_ASSERT_DOUBLES_EQUAL(plan.find("r0")->trajectory.arc_at(s.t_end_s()), s.until_other_arc_in, 1e-9);
      // While r1 waits, r0 is what passes by: its path crosses r1's at x = 72.
      const Pose2 r0_mid = plan.find("r0")->trajectory.pose_at(s.t_start_s + 0.5 * s.duration_s);
      CPPUNIT_ASSERT(std::abs(r0_mid.x - 72.0) < 40.0);
    }
    CPPUNIT_ASSERT(found);
  }

  // Eight robots swapping across a ring: many orders to try. The bound cuts
  // the search after the first pass that reaches it (a pass past it is
  // abandoned), keeps a complete plan, and is deterministic.
  void order_search_stops_at_the_work_bound() {
    PathPlanner planner({144, 120}, {}, planner_config());
    std::vector<RobotTask> tasks;
    for (int i = 0; i < 8; ++i) {
      const double a = 2 * kPi * i / 8 + 0.3;
      tasks.push_back(moving("r" + std::to_string(i), {72 + 45 * std::cos(a), 60 + 45 * std::sin(a), a + kPi},
                             {72 - 45 * std::cos(a), 60 - 45 * std::sin(a)}));
    }
    auto plan_with = [&](long bound) {
      MultiRobotConfig c = multi_config();
      c.max_search_work = bound;
      return MultiRobotPlanner(planner, c).plan(tasks, 0.0);
    };
    const MultiRobotPlan full = plan_with(0);
    CPPUNIT_ASSERT(!full.work.truncated);
    CPPUNIT_ASSERT_EQUAL(16, full.work.passes);  // 8 orders x 2 strategies
    const MultiRobotPlan first = plan_with(1);  // the first pass only
    CPPUNIT_ASSERT(first.work.truncated);
    CPPUNIT_ASSERT_EQUAL(1, first.work.passes);
    const long bound = first.work.units + (full.work.units - first.work.units) / 4;
    const MultiRobotPlan bounded = plan_with(bound);
    CPPUNIT_ASSERT(bounded.work.truncated);
    CPPUNIT_ASSERT(bounded.work.passes > 1 && bounded.work.passes < full.work.passes);
    // Past the bound by at most one charge (a path search, 4 units).
    CPPUNIT_ASSERT_MESSAGE(std::to_string(bounded.work.units) + " units for a bound of " + std::to_string(bound),
                           bounded.work.units <= bound + 4);
    for (const RobotSchedule& r : bounded.robots) CPPUNIT_ASSERT_MESSAGE(r.id + ": " + r.failure, r.ok);
    CPPUNIT_ASSERT(bounded.min_separation_in >= kThreshold);
    const MultiRobotPlan again = plan_with(bound);
    CPPUNIT_ASSERT_EQUAL(bounded.work.units, again.work.units);
    CPPUNIT_ASSERT_EQUAL(bounded.events.size(), again.events.size());
    for (size_t i = 0; i < bounded.events.size(); ++i)
      CPPUNIT_ASSERT_EQUAL(bounded.events[i].detail, again.events[i].detail);
    MultiRobotConfig bad = multi_config();
    bad.max_search_work = -1;
    CPPUNIT_ASSERT_THROW(MultiRobotPlanner(planner, bad), std::invalid_argument);
  }
};

CPPUNIT_TEST_SUITE_REGISTRATION(MultiRobotTest);
