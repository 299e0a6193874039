#pragma once
// Internals of MultiRobotPlanner shared by its files (not a public API).
// One file per job, in the order a plan runs through them:
//   multi_robot.cc          the entry: checks the ids, then the steps below
//   parked_robots.cc        parked robots on a target or on the only way get moves of their own
//   order_search.cc         the planning orders and strategies tried; the best plan is kept
//   prioritised_pass.cc     one pass in one order: restarts, deferrals, failures
//   conflict_resolution.cc  one robot against those planned before it: pause, detour, step aside
#include <map>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "mobility-agent/planning/multi_robot.hpp"

namespace mint::agent::planning::detail {

std::string fmt(const char* format, double a, double b = 0.0, double c = 0.0, double d = 0.0);
std::string point_text(const Point2& p);

// Extra clearance (in) kept from another robot's sweep when choosing where to wait.
constexpr double kSweepSlack = 0.5;
// Resolution (in) of the backward search for a pause point.
constexpr double kPauseSearchStep = 0.5;
// Largest sampling buffer of a pair (both at the driver's top speed, 500 mm/s).
double max_sampling_buffer_in(const MultiRobotConfig& c);

// The work a plan does, counted in units that follow its CPU time (see
// PlanWork): a pairwise conflict check costs one, a path search
// kPathSearchUnits. Counting work, not time, keeps a bounded search
// deterministic. Once armed with a limit, charging past it throws
// Exhausted, which abandons the pass under way.
class WorkMeter {
 public:
  struct Exhausted {};
  void charge(long units) {
    used_ += units;
    if (limit_ > 0 && used_ > limit_) throw Exhausted{};
  }
  void arm(long limit) { limit_ = limit; }  // <= 0: no limit
  long used() const { return used_; }

 private:
  long used_ = 0;
  long limit_ = 0;
};
constexpr long kPathSearchUnits = 4;

// The planner's fixed inputs, handed to every step, and the meter of the
// plan under way. The planners' calls go through here so they are counted.
struct PlanningContext {
  const PathPlanner& planner;
  const MultiRobotConfig& config;
  WorkMeter& work;

  PathResult plan_path(const Point2& start, const Point2& goal, const std::vector<ConvexRegion>& extra = {}) const {
    work.charge(kPathSearchUnits);
    return planner.plan(start, goal, extra);
  }
  std::optional<double> conflict_time(const Trajectory& a, const Trajectory& b, double t0, double t1) const {
    work.charge(1);
    return first_conflict_time(a, b, t0, t1, config.collision_threshold_in, config.sample_dt_s);
  }
};

// A robot already scheduled in the current pass.
struct Planned {
  const RobotTask* task = nullptr;
  Route route;
  Trajectory trajectory;
};

// What scheduling one robot came to: a schedule, a failure, or a request to
// the pass (let another robot wait at its start, or plan this one first).
struct Outcome {
  enum Kind { ok, failed, needs_delay, needs_swap } kind = failed;
  RobotSchedule schedule;
  std::vector<AgentEvent> events;
  std::string delay_robot;  // needs_delay / needs_swap: the other robot
  double delay_s = 0.0;     // needs_delay: how long it should wait at its start
};

// (robot, the one it was moved ahead of) pairs: a swap is tried once.
using Swaps = std::set<std::pair<std::string, std::string>>;

// --- parked_robots.cc -------------------------------------------------------
struct ParkedRobotMoves {
  std::vector<RobotTask> tasks;                  // the input, with moves for the parked robots in the way
  std::map<std::string, std::string> moved_for;  // parked robot -> the requester it makes room for
  std::vector<AgentEvent> events;
};
ParkedRobotMoves move_parked_robots_aside(const PlanningContext& ctx, const std::vector<RobotTask>& tasks,
                                          double now_s);

// --- order_search.cc --------------------------------------------------------
// The moving robots in planning order: by priority, then by blocking score;
// variant > 0 shuffles each run of equal priority (seeded by it).
std::vector<size_t> planning_order(const PlanningContext& ctx, const std::vector<RobotTask>& tasks, int variant);
// Plans in every order and strategy tried; the plan fitting most robots in,
// then with the least way beyond the static shortest paths, wins.
MultiRobotPlan search_planning_orders(const PlanningContext& ctx, const std::vector<RobotTask>& tasks, double now_s);

// --- prioritised_pass.cc ----------------------------------------------------
// One greedy pass: robots planned one after the other in `order` (which is
// re-ordered as it plans), each around those before it.
MultiRobotPlan plan_in_order(const PlanningContext& ctx, const std::vector<RobotTask>& tasks, double now_s,
                             bool reorder_first, std::vector<size_t> order);

// --- conflict_resolution.cc -------------------------------------------------
struct ScheduleRequest {
  const RobotTask& task;
  const std::vector<Planned>& higher;  // planned before it: it gives way to them
  double delay_s;                      // wait this long at its start ...
  const std::string& delay_reason;     // ... for this reason
  const Swaps& swapped;                // reorderings tried already
  bool reorder_first;                  // ask to be planned first before stepping aside
  const std::vector<ConvexRegion>& static_regions;  // parked, failed and deferred robots
  double now_s;
};
Outcome schedule_robot(const PlanningContext& ctx, const ScheduleRequest& request);

}  // namespace mint::agent::planning::detail
