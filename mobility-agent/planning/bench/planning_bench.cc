// Planner benchmark (not a test): path excess over the known shortest path,
// runtime per plan, and seeded random multi-robot scenarios simulated forward.
// Usage: mint_planning_bench [--scenarios N] [--seed S] [--verbose]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>

#include "mobility-agent/planning/multi_robot.hpp"
#include "mobility-agent/planning/tests/planning_test_support.hpp"

using namespace mint;
using namespace mint::agent::planning;

namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

void detour_excess() {
  const Polygon box{{60, 50}, {84, 50}, {84, 70}, {60, 70}};
  const double c = 7.7, dx = 30, dy = 10, d = std::hypot(dx, dy);
  const double exact = 2.0 * (std::sqrt(d * d - c * c) + c * (std::atan2(dy, dx) + std::asin(c / d))) + 24.0;
  std::printf("detour around a 24x20 in box, start (30,60) -> (114,60), exact shortest %.3f in\n", exact);
  for (int segments : {8, 16, 32, 64}) {
    PlannerConfig cfg;
    cfg.circle_segments = segments;
    PathPlanner planner({144, 120}, {box}, cfg);
    const auto t0 = std::chrono::steady_clock::now();
    const int reps = 200;
    PathResult r;
    for (int i = 0; i < reps; ++i) r = planner.plan({30, 60}, {114, 60});
    std::printf("  %2d-gon disc: %.3f in, excess %.3f %%, %.3f ms per plan\n", segments, r.length_in,
                100.0 * (r.length_in / exact - 1.0), ms_since(t0) / reps);
  }
}

struct Totals {
  int scenarios = 0, robots = 0, failed = 0, collisions = 0, not_arrived = 0;
  double min_sep = 1e9, excess_sum = 0.0, plan_ms_sum = 0.0, plan_ms_max = 0.0, time_to_goal_sum = 0.0;
  double route_sum = 0.0, shortest_sum = 0.0;
  int excess_n = 0, pauses = 0, sidesteps = 0, detours = 0, moved_aside = 0;
};

// One seeded stream of random scenario parts (the order of draws is the
// benchmark's identity: the same seed gives the same scenarios).
struct Sampler {
  explicit Sampler(unsigned seed) : rng(seed) {}
  std::mt19937 rng;
  std::uniform_real_distribution<double> ux{10.0, 134.0}, uy{10.0, 110.0}, usize{8.0, 20.0}, uth{-kPi, kPi};
};

constexpr double kThreshold = 14.4;  // collision threshold between robot centres, in

// Two random boxes in the middle of the arena.
std::vector<Polygon> random_obstacles(Sampler& s) {
  std::vector<Polygon> obstacles;
  for (int o = 0; o < 2; ++o) {
    const double x = 30 + (s.ux(s.rng) - 10) * 0.65, y = 25 + (s.uy(s.rng) - 10) * 0.6, w = s.usize(s.rng),
                 h = s.usize(s.rng);
    obstacles.push_back({{x, y}, {x + w, y}, {x + w, y + h}, {x, y + h}});
  }
  return obstacles;
}

// A free point clear of every point already in `into`; false after 2000 tries.
bool pick_point(Sampler& s, const PathPlanner& planner, std::vector<Point2>& into) {
  for (int tries = 0; tries < 2000; ++tries) {
    const Point2 p{s.ux(s.rng), s.uy(s.rng)};
    if (!planner.is_free(p, {})) continue;
    bool ok = true;
    for (const Point2& q : into) ok = ok && distance(p, q) >= kThreshold + 4.0;
    if (ok) {
      into.push_back(p);
      return true;
    }
  }
  return false;
}

// Start poses and goals of n robots; empty if they do not all fit. Only
// solvable scenarios: every goal reachable from its start among the obstacles.
std::vector<RobotTask> random_tasks(Sampler& s, const PathPlanner& planner, int n_robots) {
  std::vector<Point2> starts, goals;
  for (int i = 0; i < n_robots; ++i) {
    if (!pick_point(s, planner, starts) || !pick_point(s, planner, goals)) return {};
    if (!planner.plan(starts.back(), goals.back()).ok()) {
      starts.pop_back();
      goals.pop_back();
      --i;
    }
  }
  std::vector<RobotTask> tasks;
  for (int i = 0; i < n_robots; ++i) {
    RobotTask t;
    t.id = "r" + std::to_string(i);
    t.pose = {starts[static_cast<size_t>(i)].x, starts[static_cast<size_t>(i)].y, s.uth(s.rng)};
    t.goal = goals[static_cast<size_t>(i)];
    tasks.push_back(t);
  }
  return tasks;
}

void count_replans(const MultiRobotPlan& plan, Totals* tot) {
  for (const auto& e : plan.events) {
    if (e.kind != agent::EventKind::Replan) continue;
    if (e.detail.rfind("step aside", 0) == 0) ++tot->sidesteps;
    if (e.detail.rfind("detour", 0) == 0) ++tot->detours;
    if (e.detail.rfind("parked on", 0) == 0) ++tot->moved_aside;
  }
}

// The pairs that came closer than the threshold in the simulation.
void report_collision(const std::vector<RobotTask>& tasks, const MultiRobotPlan& plan, double simulated, unsigned seed,
                      int sc) {
  std::printf("    seed %u scenario %d: simulated separation %.2f in (planned minimum %.2f in)\n", seed, sc, simulated,
              plan.min_separation_in);
  for (size_t i = 0; i < tasks.size(); ++i)
    for (size_t j = i + 1; j < tasks.size(); ++j) {
      const double m = min_separation(plan.robots[i].trajectory, plan.robots[j].trajectory, 0.0, 1e9, 0.01);
      if (m < kThreshold)
        std::printf("      %s (%s) vs %s (%s): %.2f in\n", tasks[i].id.c_str(), plan.robots[i].ok ? "moving" : "static",
                    tasks[j].id.c_str(), plan.robots[j].ok ? "moving" : "static", m);
    }
}

void report_failure(const std::vector<RobotTask>& tasks, const MultiRobotPlan& plan, const RobotSchedule& s,
                    unsigned seed, int sc, bool verbose) {
  std::printf("    seed %u scenario %d %s failed: %s\n", seed, sc, s.id.c_str(), s.failure.c_str());
  if (!verbose) return;
  for (const RobotTask& t : tasks)
    std::printf("      task %s (%.1f, %.1f, %.2f) -> (%.1f, %.1f)\n", t.id.c_str(), t.pose.x, t.pose.y, t.pose.theta,
                t.goal->x, t.goal->y);
  for (const auto& e : plan.events) std::printf("      event %s %s: %s\n", e.robot.c_str(), agent::event_kind_name(e.kind), e.detail.c_str());
}

// Per robot: failures, arrivals, pauses, path excess and time to goal.
void tally_robots(const std::vector<RobotTask>& tasks, const MultiRobotPlan& plan, const std::vector<Pose2>& final_poses,
                  unsigned seed, int sc, bool verbose, Totals* tot) {
  for (size_t i = 0; i < tasks.size(); ++i) {
    const RobotSchedule& s = plan.robots[i];
    ++tot->robots;
    if (!s.ok) {
      ++tot->failed;
      report_failure(tasks, plan, s, seed, sc, verbose);
      continue;
    }
    tot->pauses += static_cast<int>(s.route.pauses.size());
    if (distance(Point2{final_poses[i].x, final_poses[i].y}, *tasks[i].goal) > 0.1) ++tot->not_arrived;
    if (s.shortest_path_in > 1e-9) {
      tot->excess_sum += 100.0 * (s.route.length_in() / s.shortest_path_in - 1.0);
      tot->route_sum += s.route.length_in();
      tot->shortest_sum += s.shortest_path_in;
      ++tot->excess_n;
    }
    tot->time_to_goal_sum += s.trajectory.end_s();
  }
}

// Plans one scenario, simulates it forward and adds it to the totals.
void run_scenario(const PathPlanner& planner, const std::vector<RobotTask>& tasks, unsigned seed, int sc, bool verbose,
                  Totals* tot) {
  MultiRobotConfig mc;
  mc.collision_threshold_in = kThreshold;
  MultiRobotPlanner multi(planner, mc);
  const auto t0 = std::chrono::steady_clock::now();
  const MultiRobotPlan plan = multi.plan(tasks, 0.0);
  const double ms = ms_since(t0);
  std::vector<const Trajectory*> trajs;
  std::vector<Pose2> poses;
  for (size_t i = 0; i < tasks.size(); ++i) {
    trajs.push_back(&plan.robots[i].trajectory);
    poses.push_back(tasks[i].pose);
  }
  count_replans(plan, tot);
  const auto sim = testing::simulate(trajs, poses, 0.0, plan.end_s + 0.5, 144, 120, 0.01);
  ++tot->scenarios;
  tot->plan_ms_sum += ms;
  tot->plan_ms_max = std::max(tot->plan_ms_max, ms);
  tot->min_sep = std::min(tot->min_sep, sim.min_separation);
  if (sim.min_separation < kThreshold) {
    ++tot->collisions;
    report_collision(tasks, plan, sim.min_separation, seed, sc);
  }
  tally_robots(tasks, plan, sim.final_poses, seed, sc, verbose, tot);
}

void random_scenarios(int n_robots, int scenarios, unsigned seed, bool verbose, Totals* tot) {
  Sampler sampler(seed);
  for (int sc = 0; sc < scenarios; ++sc) {
    const PathPlanner planner({144, 120}, random_obstacles(sampler), {});
    const std::vector<RobotTask> tasks = random_tasks(sampler, planner, n_robots);
    if (tasks.empty()) continue;
    run_scenario(planner, tasks, seed, sc, verbose, tot);
  }
}

}  // namespace

int main(int argc, char** argv) {
  int scenarios = 20;
  unsigned seed = 1;
  bool verbose = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--scenarios") && i + 1 < argc) {
      scenarios = std::atoi(argv[++i]);
    } else if (!std::strcmp(argv[i], "--seed") && i + 1 < argc) {
      seed = static_cast<unsigned>(std::atoi(argv[++i]));
    } else if (!std::strcmp(argv[i], "--verbose")) {
      verbose = true;
    } else {
      std::fprintf(stderr, "usage: %s [--scenarios N] [--seed S] [--verbose]\n", argv[0]);
      return 2;
    }
  }
  detour_excess();
  for (int n : {2, 4, 6, 12}) {
    Totals t;
    random_scenarios(n, scenarios, seed + static_cast<unsigned>(n), verbose, &t);
    const int moved = t.robots - t.failed;
    std::printf(
        "%2d robots, %d scenarios: failed %d/%d, not arrived %d, collisions %d, min separation %.2f in, "
        "pauses %d, sidesteps %d, detours around parked %d, moved aside %d, path excess over own shortest: mean %.2f %%, total %.2f %%, mean time to goal %.1f s, plan %.1f ms mean / %.1f ms max\n",
        n, t.scenarios, t.failed, t.robots, t.not_arrived, t.collisions, t.min_sep, t.pauses, t.sidesteps, t.detours,
        t.moved_aside, t.excess_n ? t.excess_sum / t.excess_n : 0.0,
        t.shortest_sum > 0 ? 100.0 * (t.route_sum / t.shortest_sum - 1.0) : 0.0,
        moved ? t.time_to_goal_sum / moved : 0.0, t.scenarios ? t.plan_ms_sum / t.scenarios : 0.0, t.plan_ms_max);
  }
  return 0;
}
