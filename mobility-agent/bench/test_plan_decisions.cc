// The planner's decisions on seeded multi-robot scenarios, compared line by
// line with a record made by the planner before its conflict checks were
// made cheaper (testdata/plan_decisions.txt): every request's outcome
// (refused or not, the work it cost, the passes searched, whether the
// search was cut short) and the last joint plan in full (routes, pauses,
// arrival times, events with their conflict times, failures, the planned
// minimum separation). A speed-up of the checks must not change any of it.
//
// To re-record after a change that is meant to change decisions:
//   MINT_PLAN_DECISIONS_WRITE=1 build/bin/test_plan_decisions
// (writes the file in the source tree; say why in the commit).
#include <cppunit/extensions/HelperMacros.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "mobility-agent/bench/nav_scenarios.hpp"

using namespace mint;
using namespace mint::agent;
using namespace mint::agent::navbench;

namespace {

const char* const kRecord = MINT_PLAN_DECISIONS_FILE;

std::string num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.6f", v);
  return buf;
}

void describe_plan(std::ostringstream& out, const planning::MultiRobotPlan& plan) {
  out << "  min_separation " << num(plan.min_separation_in) << " end " << num(plan.end_s) << "\n";
  for (const planning::RobotSchedule& r : plan.robots) {
    out << "  robot " << r.id << (r.moving ? " moving" : " parked") << (r.ok ? " ok" : " failed: " + r.failure)
        << " aside_for '" << r.moved_aside_for << "' shortest " << num(r.shortest_path_in) << " ends "
        << num(r.trajectory.end_s()) << " steps " << r.trajectory.steps().size() << "\n   route";
    for (const Point2& w : r.route.waypoints) out << " (" << num(w.x) << "," << num(w.y) << ")";
    out << "\n";
    for (const planning::Pause& p : r.route.pauses)
      out << "   pause at " << num(p.at_arc_in) << " for " << num(p.duration_s) << " yield '" << p.yield_to
          << "' until " << num(p.until_other_arc_in) << " " << p.reason << "\n";
  }
  for (const AgentEvent& e : plan.events)
    out << "  event " << num(e.t_s) << " " << e.robot << " " << event_kind_name(e.kind) << " " << e.detail << "\n";
}

// The decisions for the benchmark's first scenarios of 4, 8 and 12 robots,
// requests issued at once and one after the other.
std::string decisions() {
  std::ostringstream out;
  for (int robots : {4, 8, 12})
    for (int n = 0; n < 3; ++n)
      for (bool at_once : {true, false}) {
        const unsigned seed = scenario_seed(1u, robots, n);
        std::mt19937 rng(seed);
        const Scenario sc = random_scenario(robots, rng);
        const JointPlanAtStart r = plan_at_start(sc, scenario_planner(sc.obstacles), at_once);
        out << "scenario " << robots << " robots seed " << seed << (at_once ? " at once" : " in turn") << "\n";
        for (const RequestPlanCost& c : r.costs)
          out << "  request units " << c.work.units << " passes " << c.work.passes
              << (c.work.truncated ? " truncated" : "") << "\n";
        for (const std::string& why : r.refused) out << "  refused " << why << "\n";
        describe_plan(out, r.plan);
      }
  return out.str();
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  return lines;
}

}  // namespace

class PlanDecisionsTest : public CppUnit::TestFixture {
  CPPUNIT_TEST_SUITE(PlanDecisionsTest);
  CPPUNIT_TEST(decisions_match_the_record);
  CPPUNIT_TEST_SUITE_END();

 public:
  void decisions_match_the_record() {
    const std::string now = decisions();
    if (std::getenv("MINT_PLAN_DECISIONS_WRITE")) {
      std::ofstream(kRecord) << now;
      return;
    }
    std::ifstream in(kRecord);
    CPPUNIT_ASSERT_MESSAGE(std::string("cannot read the record ") + kRecord, in.good());
    std::stringstream recorded;
    recorded << in.rdbuf();
    const std::vector<std::string> want = lines_of(recorded.str()), got = lines_of(now);
    CPPUNIT_ASSERT_MESSAGE("the record is empty", !want.empty());
    std::string scenario;
    for (size_t i = 0; i < want.size() && i < got.size(); ++i) {
      if (want[i].rfind("scenario", 0) == 0) scenario = want[i];
      CPPUNIT_ASSERT_EQUAL_MESSAGE(scenario + ", line " + std::to_string(i + 1), want[i], got[i]);
    }
    CPPUNIT_ASSERT_EQUAL_MESSAGE("number of lines", want.size(), got.size());
  }
};

CPPUNIT_TEST_SUITE_REGISTRATION(PlanDecisionsTest);
