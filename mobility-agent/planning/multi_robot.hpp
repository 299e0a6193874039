#pragma once
// Multi-robot planning ahead: every moving robot gets a shortest path and a
// timed step schedule; pairs are checked over a lookahead horizon and a
// predicted conflict is resolved by pausing the lower-priority robot at a
// precomputed point before it (off the other's sweep) until the other has
// passed. When no such point exists (head-on swaps, a robot starting on the
// other's path) the lower-priority robot steps aside to the nearest point
// off the other's sweep; if even that is too late, the higher-priority robot
// waits at its start until the other has stepped aside. A robot that will
// be parked on the path at its goal is detoured around.
//
// Static robots (no goal) are obstacles: discs of the collision threshold.
// A static robot parked ON another robot's target is moved aside (default):
// it gets its own schedule to the nearest free spot off the requester's path
// and target, planned first, and RobotSchedule::moved_aside_for names the
// requester (the controller executes it like any other move). With
// move_parked_robots_off_targets = false, or if there is no room, the
// request fails with reason "target ... is occupied by robot X". Moving
// robots whose start is another's target are never a problem: the schedule
// makes them leave in time.
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "mint/reports.hpp"  // AgentEvent
#include "mobility-agent/planning/path_planner.hpp"
#include "mobility-agent/planning/trajectory.hpp"

namespace mint::agent::planning {

struct RobotTask {
  std::string id;
  Pose2 pose;                  // current (tracked) pose
  std::optional<Point2> goal;  // none: the robot stays put and is an obstacle
  MotionLimits limits;         // per robot; max_speed_mm_s is the request's cruise speed
  int priority = 0;            // smaller plans first (keeps its path); ties: see order_by_blocking, then id
};

struct MultiRobotConfig {
  double collision_threshold_in = 14.4;  // min centre distance: robot diameter + margin
  double lookahead_s = 300.0;            // conflicts beyond this are left to a later replan
  double sample_dt_s = 0.05;             // conflict-check sampling (gap covered by a buffer)
  double wait_step_s = 0.25;             // granularity of pause lengths
  double max_wait_s = 120.0;
  int max_rounds_per_robot = 60;
  int max_restarts_per_robot = 3;  // re-plans (reorderings, start delays) per moving robot
  // Among equal priorities, plan first the robots that stand on others' way
  // and last those whose targets are on others' way (fewer pauses and detours).
  bool order_by_blocking = true;
  // Orders tried among equal priorities (the greedy blocking order, then
  // seeded shuffles of it); the plan fitting most robots in, then with the
  // least way beyond the static shortest paths, is kept.
  int tie_orders = 8;
  bool move_parked_robots_off_targets = true;
  // Bound of the order search, in work units (PlanWork::units): after the
  // first pass (greedy order, plan-first strategy), further passes run only
  // while the plan's work stays within it; a pass that would go beyond is
  // abandoned and the best plan so far is kept. 0: every order is tried.
  // Work, not time, so that the same inputs give the same plan.
  long max_search_work = 8000;
  // While the best plan so far leaves a moving robot out, the search may
  // go on to this many times max_search_work: a refused request costs more
  // than a slow one.
  int rescue_work_factor = 1;
  void validate() const;  // throws std::invalid_argument naming the field
};

struct RobotSchedule {
  std::string id;
  bool moving = false;  // had a goal
  bool ok = true;       // false: not planned (see failure); it stays where it is
  PathStatus path_status = PathStatus::ok;
  std::string failure;
  Route route;                    // waypoints + pauses
  Trajectory trajectory;          // timed steps; stationary for static/failed robots
  double shortest_path_in = 0.0;  // shortest static-obstacle path, for excess figures
  std::string moved_aside_for;    // set if this parked robot is moved off that robot's target
};

// What a plan cost: one unit per pairwise conflict check, four per path
// search (their CPU ratio, measured), and whether the order search was cut
// short by max_search_work.
struct PlanWork {
  long units = 0;
  int passes = 0;          // greedy passes planned to the end (orders x strategies)
  bool truncated = false;  // orders or strategies left untried
};

struct MultiRobotPlan {
  std::vector<RobotSchedule> robots;  // in the order of the input tasks
  std::vector<AgentEvent> events;     // plan / pause / replan / fault, with reasons
  double min_separation_in = 0.0;     // predicted minimum over all pairs and the horizon
  double end_s = 0.0;                 // when the last robot arrives
  PlanWork work;
  const RobotSchedule* find(const std::string& id) const;
};

// Earliest sampled time in [t0, t1] at which the two robots' centres come
// closer than `threshold` plus a buffer that covers motion between samples.
std::optional<double> first_conflict_time(const Trajectory& a, const Trajectory& b, double t0, double t1,
                                          double threshold, double dt);
double min_separation(const Trajectory& a, const Trajectory& b, double t0, double t1, double dt);
// A lower bound on the two robots' centre distance at any time (their
// trajectories' boxes apart); kBoundsRounding covers the rounding of the
// poses sampled inside a box.
double bounds_distance(const Trajectory& a, const Trajectory& b);
constexpr double kBoundsRounding = 1e-6;

class MultiRobotPlanner {
 public:
  MultiRobotPlanner(const PathPlanner& planner, MultiRobotConfig config);
  // Plans all robots from their poses at now_s. Never throws for bad tasks:
  // each robot's failure is reported in its schedule and as a "fault" event.
  // Throws std::invalid_argument for duplicate or empty robot ids.
  MultiRobotPlan plan(const std::vector<RobotTask>& tasks, double now_s) const;

 private:
  const PathPlanner& planner_;
  MultiRobotConfig config_;
};

}  // namespace mint::agent::planning
