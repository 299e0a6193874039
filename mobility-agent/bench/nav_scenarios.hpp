#pragma once
// Seeded random navigation scenarios (robots among random box obstacles),
// shared by the navigation benchmark and the test that checks every
// generated request is one the planner must accept.
//
// A request is generated only if a user could make it and expect it to
// succeed: start and target inside the arena and clear of the obstacles
// inflated by the robot radius + margin (the controller's planner decides,
// not a copy of its rules), the target reachable from the start in the
// static map, every start and target at least kPlaceSpacingIn from every
// other robot's start and target (no robot is asked to end on another's
// parking spot or start footprint), and no robot walled in by the others:
// its target stays reachable with every other robot parked at its target
// (as the planner treats parked robots: discs of its collision threshold).
#include <time.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "mint/geometry.hpp"
#include "mobility-agent/controller.hpp"
#include "mobility-agent/planning/multi_robot.hpp"
#include "mobility-agent/planning/path_planner.hpp"

namespace mint::agent::navbench {

constexpr double kScenarioArenaW = 144.0, kScenarioArenaH = 120.0;  // the thesis arena
// Centre spacing of all starts and targets. Above the planner's collision
// threshold (controller threshold + margin, 15.4 in by default) with room
// for its sampling buffer, so that no target is within another robot's
// protected disc at its start or at its own target.
constexpr double kPlaceSpacingIn = 20.0;
constexpr double kMinTripIn = 30.0;  // shortest straight-line move asked for
// Beyond the planner's collision threshold around a parked robot: its
// sampling buffer (0.4 in at 500 mm/s) and some slack.
constexpr double kParkedBufferIn = 0.5;

struct Scenario {
  std::vector<Polygon> obstacles;
  std::vector<Pose2> starts;
  std::vector<Point2> goals;
};

// The path planner the controller builds for this arena (default robot
// radius and controller margin).
inline planning::PathPlanner scenario_planner(const std::vector<Polygon>& obstacles) {
  return planning::PathPlanner({kScenarioArenaW, kScenarioArenaH}, obstacles,
                               path_planner_config(RobotConfig{}.radius_in, ControllerConfig{}));
}

// Throws std::runtime_error if no valid scenario is found in 1000 attempts.
inline Scenario random_scenario(int robots, std::mt19937& rng) {
  if (robots < 1) throw std::invalid_argument("random_scenario: robots must be >= 1, got " + std::to_string(robots));
  std::uniform_real_distribution<double> ux(0, kScenarioArenaW), uy(0, kScenarioArenaH), size(10, 22), angle(-kPi, kPi);
  for (int attempt = 0; attempt < 1000; ++attempt) {
    Scenario sc;
    const int n_obstacles = robots > 6 ? 2 : 3;
    for (int i = 0; i < n_obstacles; ++i) {
      const double w = size(rng), hh = size(rng);
      const double x = 25 + (kScenarioArenaW - 50 - w) * (ux(rng) / kScenarioArenaW);
      const double y = 25 + (kScenarioArenaH - 50 - hh) * (uy(rng) / kScenarioArenaH);
      sc.obstacles.push_back(Polygon{{{x, y}, {x + w, y}, {x + w, y + hh}, {x, y + hh}}});
    }
    const planning::PathPlanner planner = scenario_planner(sc.obstacles);
    std::vector<Point2> placed;  // every start and target so far
    auto spaced = [&](const Point2& p) {
      for (const Point2& q : placed)
        if (std::hypot(p.x - q.x, p.y - q.y) < kPlaceSpacingIn) return false;
      return true;
    };
    auto free_spot = [&](Point2& out) {
      for (int tries = 0; tries < 2000; ++tries) {
        const Point2 p{ux(rng), uy(rng)};
        if (planner.is_free(p, {}) && spaced(p)) {
          out = p;
          return true;
        }
      }
      return false;
    };
    bool ok = true;
    for (int i = 0; i < robots && ok; ++i) {
      Point2 s;
      ok = free_spot(s);
      if (!ok) break;
      placed.push_back(s);
      sc.starts.push_back({s.x, s.y, 0.0});
    }
    for (int i = 0; i < robots && ok; ++i) {
      const Point2 s{sc.starts[static_cast<size_t>(i)].x, sc.starts[static_cast<size_t>(i)].y};
      bool found = false;
      for (int tries = 0; tries < 200 && !found; ++tries) {
        Point2 g;
        if (!free_spot(g)) break;
        // Its own start is in `placed` too: spacing also keeps the trip long enough to matter.
        found = std::hypot(g.x - s.x, g.y - s.y) >= kMinTripIn && planner.plan(s, g).ok();
        if (found) {
          placed.push_back(g);
          sc.goals.push_back(g);
        }
      }
      ok = found;
    }
    if (!ok) continue;
    // No robot may be walled in: each one's target stays reachable with all
    // the others parked at their targets (so that going last always works).
    const double parked_in = multi_robot_config(ControllerConfig{}).collision_threshold_in + kParkedBufferIn;
    for (int i = 0; i < robots && ok; ++i) {
      std::vector<planning::ConvexRegion> parked;
      for (int j = 0; j < robots; ++j) {
        if (j == i) continue;
        const size_t u = static_cast<size_t>(j);
        parked.push_back(planning::disc_region(sc.goals[u], parked_in, 16, "target"));
      }
      const size_t u = static_cast<size_t>(i);
      ok = planner.plan({sc.starts[u].x, sc.starts[u].y}, sc.goals[u], parked).ok();
    }
    if (!ok) continue;
    for (Pose2& s : sc.starts) s.theta = angle(rng);
    return sc;
  }
  throw std::runtime_error("cannot place " + std::to_string(robots) + " robots in a random scenario");
}

// The benchmark's cruise speed for every request.
constexpr double kScenarioSpeedMmS = 200.0;

// Seed of scenario n (0-based) of `robots` robots for the benchmark's --seed.
inline unsigned scenario_seed(unsigned base_seed, int robots, int n) {
  return base_seed + 1000u * static_cast<unsigned>(robots) + static_cast<unsigned>(n);
}

// The joint plans the controller makes at t = 0, as Controller::submit
// does: request i (id i + 1) for robot "r<i>" submitted with the robots of
// the accepted requests before it moving and the rest parked, each
// submission re-planning everyone. A request is refused if its robot gets
// no schedule or a robot already on its way would lose its own; a refused
// request changes nothing. A parked robot the plan moves aside stays a
// parked task: at t = 0 its move has not started, and the controller plans
// such a robot as parked again (choosing its spot afresh). The benchmark issues all requests at t = 0
// (equal standing); with issued_at_once = false request i counts as issued
// after request i - 1 (priority i + 1), as requests issued one after the
// other are planned.
// CPU time of the calling thread (planning runs on it: this is what a
// request costs the controller, whatever else the machine does).
inline double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// One request's joint plan: its CPU time and its work (PlanWork).
struct RequestPlanCost {
  double cpu_s = 0.0;
  planning::PlanWork work;
};

struct JointPlanAtStart {
  planning::MultiRobotPlan plan;       // of the last accepted request
  std::vector<std::string> refused;    // "r<i>: reason", one per refused request
  std::vector<RequestPlanCost> costs;  // one per request, in issue order
};

inline JointPlanAtStart plan_at_start(const Scenario& sc, const planning::PathPlanner& planner,
                                      bool issued_at_once = true) {
  const ControllerConfig cc;
  const planning::MultiRobotPlanner multi(planner, multi_robot_config(cc));
  std::vector<planning::RobotTask> tasks;
  for (size_t i = 0; i < sc.starts.size(); ++i) {
    planning::RobotTask t;
    t.id = "r" + std::to_string(i);
    t.pose = sc.starts[i];
    t.limits.rotate_speed_mm_s = cc.rotate_speed_mm_s;
    tasks.push_back(t);
  }
  JointPlanAtStart out;
  for (size_t i = 0; i < tasks.size(); ++i) {
    std::vector<planning::RobotTask> next = tasks;
    next[i].goal = sc.goals[i];
    next[i].limits.max_speed_mm_s = kScenarioSpeedMmS;
    next[i].priority = issued_at_once ? 0 : static_cast<int>(i) + 1;  // the rank of the issue time
    const double cpu0 = thread_cpu_s();
    planning::MultiRobotPlan plan = multi.plan(next, 0.0);
    out.costs.push_back({thread_cpu_s() - cpu0, plan.work});
    std::string refusal;
    const planning::RobotSchedule* mine = plan.find(next[i].id);
    if (!mine || !mine->ok) refusal = mine ? mine->failure : "no schedule";
    for (size_t j = 0; j < tasks.size() && refusal.empty(); ++j) {
      const planning::RobotSchedule* s = plan.find(tasks[j].id);
      if (j != i && tasks[j].goal && (!s || !s->ok))
        refusal = "would strand robot " + tasks[j].id + ": " + (s ? s->failure : "no schedule");
    }
    if (!refusal.empty()) {
      out.refused.push_back(next[i].id + ": " + refusal);
      continue;
    }
    tasks = std::move(next);
    out.plan = std::move(plan);
  }
  return out;
}

}  // namespace mint::agent::navbench
