// The navigation benchmark's random scenarios: every generated request
// follows the stated rules, and the planner accepts every one of them when
// they arrive as the benchmark sends them (all at t = 0, one after the
// other, each re-planning everyone, as Controller::submit does).
#include <cppunit/extensions/HelperMacros.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "mobility-agent/bench/nav_scenarios.hpp"
#include "mobility-agent/planning/multi_robot.hpp"

using namespace mint;
using namespace mint::agent;
using namespace mint::agent::navbench;

namespace {

// The benchmark's first seeds (seed 1): 1 + 1000 * robots + n for n < 4 (more are
// slow for a test: `mint-bench-navigation --plan-only` checks 20 per size in a minute).
constexpr int kScenariosPerCount = 4;

unsigned scenario_seed(int robots, int n) { return navbench::scenario_seed(1u, robots, n); }

}  // namespace

class NavScenariosTest : public CppUnit::TestFixture {
  CPPUNIT_TEST_SUITE(NavScenariosTest);
  CPPUNIT_TEST(generated_requests_follow_the_rules);
  CPPUNIT_TEST(planner_accepts_every_generated_request);
  CPPUNIT_TEST(planner_accepts_requests_issued_one_after_the_other);
  CPPUNIT_TEST(generation_is_deterministic);
  CPPUNIT_TEST(twelve_robot_requests_stay_within_the_work_bound);
  CPPUNIT_TEST_SUITE_END();

 public:
  void generated_requests_follow_the_rules() {
    for (int robots : {6, 12})
      for (int n = 0; n < kScenariosPerCount; ++n) {
        std::mt19937 rng(scenario_seed(robots, n));
        const Scenario sc = random_scenario(robots, rng);
        const std::string where = std::to_string(robots) + " robots, seed " + std::to_string(scenario_seed(robots, n));
        CPPUNIT_ASSERT_EQUAL_MESSAGE(where, static_cast<size_t>(robots), sc.starts.size());
        CPPUNIT_ASSERT_EQUAL_MESSAGE(where, static_cast<size_t>(robots), sc.goals.size());
        const planning::PathPlanner planner = scenario_planner(sc.obstacles);
        std::vector<std::pair<Point2, size_t>> spots;  // every start and goal with its robot
        for (size_t i = 0; i < sc.starts.size(); ++i) {
          const Point2 s{sc.starts[i].x, sc.starts[i].y};
          CPPUNIT_ASSERT_MESSAGE(where + ": start of r" + std::to_string(i) + " not free", planner.is_free(s, {}));
          CPPUNIT_ASSERT_MESSAGE(where + ": target of r" + std::to_string(i) + " not free",
                                 planner.is_free(sc.goals[i], {}));
          CPPUNIT_ASSERT_MESSAGE(where + ": trip of r" + std::to_string(i) + " too short",
                                 distance(s, sc.goals[i]) >= kMinTripIn);
          CPPUNIT_ASSERT_MESSAGE(where + ": r" + std::to_string(i) + " cannot reach its target",
                                 planner.plan(s, sc.goals[i]).ok());
          spots.push_back({s, i});
          spots.push_back({sc.goals[i], i});
        }
        for (size_t a = 0; a < spots.size(); ++a)
          for (size_t b = a + 1; b < spots.size(); ++b) {
            if (spots[a].second == spots[b].second) continue;
            CPPUNIT_ASSERT_MESSAGE(where + ": r" + std::to_string(spots[a].second) + " and r" +
                                       std::to_string(spots[b].second) + " placed too close",
                                   distance(spots[a].first, spots[b].first) >= kPlaceSpacingIn);
          }
      }
  }

  void planner_accepts_every_generated_request() {
    const double threshold = multi_robot_config(ControllerConfig{}).collision_threshold_in;
    for (int robots : {6, 12})
      for (int n = 0; n < kScenariosPerCount; ++n) {
        std::mt19937 rng(scenario_seed(robots, n));
        const Scenario sc = random_scenario(robots, rng);
        const std::string where = std::to_string(robots) + " robots, seed " + std::to_string(scenario_seed(robots, n));
        const JointPlanAtStart at_start = plan_at_start(sc, scenario_planner(sc.obstacles));
        std::string refused;
        for (const std::string& r : at_start.refused) refused += " " + r + ";";
        CPPUNIT_ASSERT_MESSAGE(where + " refused:" + refused, refused.empty());
        const planning::MultiRobotPlan& joint = at_start.plan;
        for (const planning::RobotSchedule& s : joint.robots)
          CPPUNIT_ASSERT_MESSAGE(where + ": " + s.id + " dropped from the joint plan: " + s.failure, s.ok);
        CPPUNIT_ASSERT_MESSAGE(where + ": planned separation " + std::to_string(joint.min_separation_in),
                               joint.min_separation_in >= threshold);
      }
  }

  void planner_accepts_requests_issued_one_after_the_other() {
    // Each request issued after the previous one (older requests keep their
    // paths). Seeds 12009 and 12010 were refused (a robot that had to go after
    // another found its way walled off by that robot's target and a parked
    // robot); 12004 would have stranded an earlier robot.
    for (unsigned seed : {12004u, 12009u, 12010u}) {
      std::mt19937 rng(seed);
      const Scenario sc = random_scenario(seed >= 12000u ? 12 : 6, rng);
      const JointPlanAtStart at_start = plan_at_start(sc, scenario_planner(sc.obstacles), false);
      std::string refused;
      for (const std::string& r : at_start.refused) refused += " " + r + ";";
      const std::string where = "seed " + std::to_string(seed);
      CPPUNIT_ASSERT_MESSAGE(where + " refused:" + refused, refused.empty());
      for (const planning::RobotSchedule& s : at_start.plan.robots)
        CPPUNIT_ASSERT_MESSAGE(where + ": " + s.id + " dropped from the joint plan: " + s.failure, s.ok);
    }
  }

  void generation_is_deterministic() {
    std::mt19937 a(scenario_seed(12, 0)), b(scenario_seed(12, 0));
    const Scenario x = random_scenario(12, a), y = random_scenario(12, b);
    for (size_t i = 0; i < x.goals.size(); ++i) {
      CPPUNIT_ASSERT_EQUAL(x.goals[i].x, y.goals[i].x);
      CPPUNIT_ASSERT_EQUAL(x.starts[i].theta, y.starts[i].theta);
    }
    CPPUNIT_ASSERT_THROW(random_scenario(0, a), std::invalid_argument);
  }

  // Issue 13: a 12-robot request costs the controller at most 50 ms of CPU
  // at p95. Checked by work count (what the bound is in), not by time: a
  // search that ran past the bound, or a bound set far above the
  // calibrated one, fails here. Only the first pass may go beyond the
  // bound (without it there is no plan).
  void twelve_robot_requests_stay_within_the_work_bound() {
    const long bound = multi_robot_config(ControllerConfig{}).max_search_work;
    CPPUNIT_ASSERT_MESSAGE("the controller's order search is unbounded", bound > 0);
    CPPUNIT_ASSERT_MESSAGE("bound " + std::to_string(bound) + " above the calibrated 8000 units", bound <= 8000);
    std::vector<long> units;
    for (int n = 0; n < 2; ++n) {
      std::mt19937 rng(scenario_seed(12, n));
      const Scenario sc = random_scenario(12, rng);
      for (const RequestPlanCost& c : plan_at_start(sc, scenario_planner(sc.obstacles)).costs) {
        const std::string what = "12 robots, seed " + std::to_string(scenario_seed(12, n)) + ": " +
                                 std::to_string(c.work.units) + " units in " + std::to_string(c.work.passes) +
                                 " passes, bound " + std::to_string(bound);
        // A second pass starts only below the bound and is abandoned past it (by one path search at most).
        if (c.work.passes >= 2) CPPUNIT_ASSERT_MESSAGE(what, c.work.units <= bound + 4);
        units.push_back(c.work.units);
      }
    }
    std::sort(units.begin(), units.end());
    const long p95 = units[static_cast<size_t>(std::ceil(0.95 * static_cast<double>(units.size()))) - 1];
    CPPUNIT_ASSERT_MESSAGE("p95 " + std::to_string(p95) + " units, bound " + std::to_string(bound), p95 <= 2 * bound);
  }
};

CPPUNIT_TEST_SUITE_REGISTRATION(NavScenariosTest);
