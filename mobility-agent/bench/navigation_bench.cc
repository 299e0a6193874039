// mint-bench-navigation: the closed loop on the virtual testbed (real SIFT
// tracker, real Roomba driver, virtual Roombas and cameras), measured by
// ground truth (ClosedLoopTestbed::true_pose, which the controller never sees).
//
//   ./mint bench navigation [--json FILE] [--scenarios N] [--seed S] [--only SECTION]
//   ./mint bench navigation --plan-only [--scenarios N] [--seed S]
//
// In one run: the thesis' diamond (a square of 93.7 in edges, Table 2:
// excess path per edge over the straight line), 1-4 robots moving at once
// (tracking inputs per second and the highest speed held without a
// collision, Table 5: tried from 500 mm/s down, the first clean speed is
// the figure), and N seeded random scenarios each of 6 and of 12 robots
// among random obstacles (nav_scenarios.hpp; collisions, arena exits, final
// placement, path excess over the shortest obstacle-aware path in the
// static map, time to goal). Each random scenario also prints where its
// excess comes from (joint plan vs closed loop). Every section prints its
// wall and CPU time; --only runs one section (for profiling, no JSON).
// --plan-only makes just the joint plans at t = 0 of the random scenarios
// (requests submitted one by one at the same instant, as the controller
// gets them) and compares the planned paths with the shortest ones in the
// static map: the planner's share of the path excess, in seconds, for many
// seeds (default 20 per size).
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "mobility-agent/bench/bench_flags.hpp"
#include "mobility-agent/bench/nav_scenarios.hpp"
#include "mobility-agent/bench/nav_world.hpp"
#include "mobility-agent/planning/path_planner.hpp"

using namespace mint;
using namespace mint::agent;
using namespace mint::agent::navbench;

namespace {

constexpr double kArenaW = kScenarioArenaW,
                 kArenaH = kScenarioArenaH;  // the thesis arena, 6 cameras as in testbed-virtual.yaml
constexpr double kDiamondEdgeIn = 93.7;
// Per robot count (6 and 12). One scenario per size let a single 12-robot
// plan decide the mean path excess; 5 per size (90 robots) is the fewest
// that averages over several joint plans while the whole run stays near
// 10 min of CPU (about 60 s CPU per 12-robot and 30 s per 6-robot scenario,
// mostly rendering and SIFT; the run time is printed).
constexpr int kDefaultScenarios = 5;

struct Options {
  std::string json;
  int scenarios = kDefaultScenarios;
  unsigned seed = 1;
  std::string only;  // one section (diamond, speed, random) for profiling; empty: all
  bool plan_only = false;
  bool scenarios_given = false;
};
constexpr int kDefaultPlanOnlyScenarios = 20;
// A mint-move may cost the controller this much planning CPU at p95 (issue 13).
constexpr double kPlanCpuGoalMs = 50.0;

[[noreturn]] void usage(const std::string& why) {
  std::cerr << "mint-bench-navigation: " << why << "\n"
            << "usage: mint-bench-navigation [--json FILE] [--scenarios N (0..1000)] [--seed S]\n"
            << "                             [--only diamond|speed|random]  (one section, for profiling)\n"
            << "       mint-bench-navigation --plan-only [--scenarios N] [--seed S]  (joint plans at t = 0 only)\n";
  std::exit(2);
}

Options parse(int argc, char** argv) {
  Options o;
  BenchFlags flags(argc, argv, usage);
  while (flags.next()) {
    const std::string& a = flags.flag();
    if (a == "--json")
      o.json = flags.value();
    else if (a == "--scenarios") {
      o.scenarios = static_cast<int>(flags.integer(0, 1000));
      o.scenarios_given = true;
    } else if (a == "--plan-only")
      o.plan_only = true;
    else if (a == "--seed")
      o.seed = static_cast<unsigned>(flags.integer(0, 4294967295L));
    else if (a == "--only") {
      o.only = flags.value();
      if (o.only != "diamond" && o.only != "speed" && o.only != "random")
        usage("--only '" + o.only + "' is not one of diamond, speed, random");
    } else if (a == "-h" || a == "--help")
      usage("help");
    else
      usage("unknown argument '" + a + "'");
  }
  if (!o.only.empty() && !o.json.empty())
    usage("--json needs the whole run (its figures come from one run), not --only");
  if (o.plan_only && (!o.json.empty() || !o.only.empty())) usage("--plan-only takes neither --json nor --only");
  if (o.plan_only && !o.scenarios_given) o.scenarios = kDefaultPlanOnlyScenarios;
  return o;
}

// Wall and CPU time of a section (the machine may be shared: both matter).
class SectionClock {
 public:
  SectionClock() : wall0_(std::chrono::steady_clock::now()), cpu0_(std::clock()) {}
  double wall_s() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0_).count(); }
  double cpu_s() const { return static_cast<double>(std::clock() - cpu0_) / CLOCKS_PER_SEC; }
  void print(const char* section) const {
    std::printf("  [%s: %.1f s wall, %.1f s CPU]\n", section, wall_s(), cpu_s());
  }

 private:
  std::chrono::steady_clock::time_point wall0_;
  std::clock_t cpu0_;
};

TestbedConfig arena(unsigned seed) { return make_testbed(kArenaW, kArenaH, 3, 2, 90.0, seed); }

// Figures over the moves that count for placement and path.
struct Tally {
  int moves = 0, arrived = 0, collisions = 0, left_arena = 0;
  double min_separation_in = std::numeric_limits<double>::infinity();
  double err_sum = 0.0, err_max = 0.0;
  double excess_sum = 0.0;
  int excess_n = 0;
  double time_sum = 0.0;
  int time_n = 0;
  std::vector<std::string> failures;

  void add_run(const RunStats& s) {
    collisions += s.collisions;
    left_arena += s.left_arena;
    min_separation_in = std::min(min_separation_in, s.min_separation_in);
  }
  void add_move(double err_in) {
    ++moves;
    err_sum += err_in;
    err_max = std::max(err_max, err_in);
  }
};

// Plan CPU per request (ms, the calling thread's CPU time: Controller::submit
// plans on it) by the number of robots in the testbed.
using PlanCpu = std::map<int, std::vector<double>>;

// Nearest-rank percentile of a non-empty sample.
double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  const size_t rank = static_cast<size_t>(std::ceil(p / 100.0 * static_cast<double>(v.size())));
  return v[std::min(v.size() - 1, rank == 0 ? 0 : rank - 1)];
}

std::string cpu_figures(const std::vector<double>& ms) {
  char b[96];
  std::snprintf(b, sizeof b, "%.1f / %.1f / %.1f ms", percentile(ms, 50), percentile(ms, 95), percentile(ms, 100));
  return b;
}

// Submits and adds the CPU the controller spent on it to `cpu` (robots in the testbed).
void timed_submit(ClosedLoopTestbed& tb, const MoveRequest& request, size_t robots, PlanCpu& cpu) {
  const double t0 = thread_cpu_s();
  tb.submit(request);
  cpu[static_cast<int>(robots)].push_back(1000.0 * (thread_cpu_s() - t0));
}

// --- the diamond: one robot around a square of 93.7 in edges ----------------
double diamond(unsigned seed, Tally& tally, PlanCpu& cpu) {
  TestbedConfig cfg = arena(seed);
  const double h = kDiamondEdgeIn / 2;
  const std::vector<Point2> corners{{72 - h, 60 - h}, {72 + h, 60 - h}, {72 + h, 60 + h}, {72 - h, 60 + h}};
  add_robot(cfg, {corners[0].x, corners[0].y, 0.0});
  ClosedLoopTestbed tb(cfg);
  double excess_sum = 0.0;
  double t = 0.0;
  for (int e = 0; e < 4; ++e) {
    const Point2 goal = corners[(e + 1) % 4];
    timed_submit(tb, {e + 1, "r0", goal, 200.0, t}, cfg.robots.size(), cpu);
    const RunStats s = run(tb, cfg, t + 120.0, t);
    tally.add_run(s);
    const MoveOutcome* o = outcome_of(s, e + 1);
    const Pose2 p = tb.true_pose("r0");
    const double err = std::hypot(p.x - goal.x, p.y - goal.y);
    tally.add_move(err);
    if (o && o->arrived)
      ++tally.arrived;
    else
      tally.failures.push_back("diamond edge " + std::to_string(e + 1) + ": " +
                               (o ? reason_text(o->reason) : "timed out"));
    const double path = s.true_path_in.at("r0");
    excess_sum += 100.0 * (path - kDiamondEdgeIn) / kDiamondEdgeIn;
    std::printf("  diamond edge %d: true path %.2f in on %.1f in, final error %.3f in, %.1f s\n", e + 1, path,
                kDiamondEdgeIn, err, s.t_s - t);
    t = s.t_s;
  }
  return excess_sum / 4;
}

// --- k robots at once, a ring of antipodal swaps, speed sweep ----------------
struct SpeedRun {
  bool clean = false;
  double inputs_per_s = 0.0;  // poses the tracker produces per second of its own processing time
  double poses_per_sim_s = 0.0;
};

SpeedRun ring(int k, double speed_mm_s, unsigned seed, PlanCpu& cpu) {
  TestbedConfig cfg = arena(seed);
  const Point2 c{72, 60};
  const double radius = 40.0;
  std::vector<Point2> goals;
  for (int i = 0; i < k; ++i) {
    const double a = 2 * kPi * i / k + 0.3;
    const Point2 start{c.x + radius * std::cos(a), c.y + radius * std::sin(a)};
    add_robot(cfg, {start.x, start.y, a + kPi}, i % 2 ? "oi" : "sci");
    goals.push_back({c.x - radius * std::cos(a), c.y - radius * std::sin(a)});
  }
  if (k == 1) goals[0] = {c.x - radius * std::cos(0.3), c.y - radius * std::sin(0.3)};
  ClosedLoopTestbed tb(cfg);
  for (int i = 0; i < k; ++i) timed_submit(tb, {i + 1, cfg.robots[i].id, goals[i], speed_mm_s, 0.0}, cfg.robots.size(), cpu);
  const RunStats s = run(tb, cfg, 120.0);
  SpeedRun r;
  r.clean = !s.timed_out && s.collisions == 0 && s.left_arena == 0;
  for (int i = 0; i < k; ++i) {
    const MoveOutcome* o = outcome_of(s, i + 1);
    const Pose2 p = tb.true_pose(cfg.robots[i].id);
    if (!o || !o->arrived || std::hypot(p.x - goals[i].x, p.y - goals[i].y) > 0.5) r.clean = false;
  }
  if (s.tracker_process_ms > 0) r.inputs_per_s = s.robots_measured / (s.tracker_process_ms / 1000.0);
  if (s.t_s > 0) r.poses_per_sim_s = s.poses / s.t_s;
  return r;
}

// --- random scenarios ----------------------------------------------------------
// Where the path excess of a scenario comes from: the joint plan made at
// t = 0 (detours, step-asides: "plan" events carry each robot's planned
// path) versus what the closed loop added (replans after halts or
// deviations, corrections), summed over the robots that arrived.
void print_excess_breakdown(const RunStats& s, const planning::PathPlanner& shortest, const Scenario& sc) {
  double best_sum = 0.0, planned_sum = 0.0, true_sum = 0.0;
  int halts = 0, replans = 0, corrections = 0;
  for (const AgentEvent& e : s.events) {
    halts += e.kind == EventKind::Halt;
    replans += e.kind == EventKind::Replan && e.t_s > 0.0;
    corrections += e.kind == EventKind::Correct;
  }
  for (size_t i = 0; i < sc.goals.size(); ++i) {
    const std::string id = "r" + std::to_string(i);
    const MoveOutcome* o = outcome_of(s, static_cast<RequestId>(i + 1));
    if (!o || !o->arrived) continue;
    double planned = -1.0;
    for (const AgentEvent& e : s.events) {
      double path = 0.0;
      if (e.robot == id && e.kind == EventKind::Plan && e.t_s <= 0.0 &&
          std::sscanf(e.detail.c_str(), "path %lf in", &path) == 1)
        planned = path;  // the last one at t = 0 is the joint plan that ran
    }
    if (planned < 0) continue;
    best_sum += shortest.plan({sc.starts[i].x, sc.starts[i].y}, sc.goals[i]).length_in;
    planned_sum += planned;
    true_sum += s.true_path_in.at(id);
  }
  if (best_sum <= 0.0) return;
  std::printf(
      "      excess over the shortest paths (summed): %.1f %% = joint plan at t=0 %.1f %% + closed loop %.1f %%;"
      " %d halts, %d replans after t=0, %d corrections\n",
      100.0 * (true_sum - best_sum) / best_sum, 100.0 * (planned_sum - best_sum) / best_sum,
      100.0 * (true_sum - planned_sum) / best_sum, halts, replans, corrections);
}

void random_run(int robots, unsigned seed, Tally& tally, PlanCpu& cpu) {
  std::mt19937 rng(seed);
  const Scenario sc = random_scenario(robots, rng);
  TestbedConfig cfg = arena(seed);
  cfg.obstacles = sc.obstacles;
  for (int i = 0; i < robots; ++i) add_robot(cfg, sc.starts[i], i % 2 ? "oi" : "sci");
  const planning::PathPlanner shortest = scenario_planner(sc.obstacles);
  ClosedLoopTestbed tb(cfg);
  std::vector<bool> submitted(robots, false);
  for (int i = 0; i < robots; ++i) {
    try {
      timed_submit(tb, {i + 1, cfg.robots[i].id, sc.goals[i], kScenarioSpeedMmS, 0.0}, cfg.robots.size(), cpu);
      submitted[i] = true;
    } catch (const std::invalid_argument& e) {
      tally.failures.push_back("seed " + std::to_string(seed) + " " + cfg.robots[i].id + " rejected: " + e.what());
    }
  }
  const RunStats s = run(tb, cfg, 300.0);
  tally.add_run(s);
  for (int i = 0; i < robots; ++i) {
    const std::string& id = cfg.robots[i].id;
    const Pose2 p = tb.true_pose(id);
    tally.add_move(std::hypot(p.x - sc.goals[i].x, p.y - sc.goals[i].y));
    const MoveOutcome* o = outcome_of(s, i + 1);
    if (!submitted[i]) continue;
    if (!o || !o->arrived) {
      tally.failures.push_back("seed " + std::to_string(seed) + " " + id + ": " +
                               (o ? reason_text(o->reason) : "timed out"));
      continue;
    }
    ++tally.arrived;
    const double best = shortest.plan({sc.starts[i].x, sc.starts[i].y}, sc.goals[i]).length_in;
    tally.excess_sum += 100.0 * (s.true_path_in.at(id) - best) / best;
    ++tally.excess_n;
    tally.time_sum += o->t_s;
    ++tally.time_n;
  }
  std::printf("  %2d robots, seed %u: %.1f s, min separation %.2f in, %d collisions\n", robots, seed, s.t_s,
              s.min_separation_in, s.collisions);
  print_excess_breakdown(s, shortest, sc);
}

// --- joint plans at t = 0 only ------------------------------------------------
// Per scenario: the planned paths against the shortest static paths (mean of
// the robots' excess percentages, as mean_path_excess_pct, and summed), the
// refused requests and the planning time.
// Per robot count: CPU (ms) and work (PlanWork::units) of every request's
// joint plan, and how many searches the work bound cut short.
struct PlanCosts {
  std::vector<double> cpu_ms, units;
  int truncated = 0;
  void add(const std::vector<RequestPlanCost>& costs) {
    for (const RequestPlanCost& c : costs) {
      cpu_ms.push_back(1000.0 * c.cpu_s);
      units.push_back(static_cast<double>(c.work.units));
      truncated += c.work.truncated;
    }
  }
};

void print_plan_costs(const std::map<int, PlanCosts>& costs) {
  for (const auto& [robots, c] : costs) {
    double cpu = 0.0, units = 0.0;
    for (size_t i = 0; i < c.cpu_ms.size(); ++i) cpu += c.cpu_ms[i], units += c.units[i];
    std::printf(
        "plan CPU per request, %2d robots (%zu requests): p50 %.1f ms, p95 %.1f ms, max %.1f ms%s;"
        " work p50 %.0f, p95 %.0f, max %.0f units (%.1f us CPU per unit); %d searches cut short by the bound\n",
        robots, c.cpu_ms.size(), percentile(c.cpu_ms, 50), percentile(c.cpu_ms, 95), percentile(c.cpu_ms, 100),
        percentile(c.cpu_ms, 95) <= kPlanCpuGoalMs ? "" : " (p95 goal 50 ms NOT MET)", percentile(c.units, 50),
        percentile(c.units, 95), percentile(c.units, 100), units > 0 ? 1000.0 * cpu / units : 0.0, c.truncated);
  }
}

int plan_only(const Options& opt) {
  const SectionClock whole;
  std::map<int, PlanCosts> costs;
  int refusals = 0;
  double all_mean_sum = 0.0;
  int all_n = 0;
  for (int robots : {6, 12}) {
    double mean_sum = 0.0, planned_sum = 0.0, best_sum = 0.0, worst = 0.0;
    int excess_n = 0;
    for (int n = 0; n < opt.scenarios; ++n) {
      const unsigned seed = scenario_seed(opt.seed, robots, n);
      std::mt19937 rng(seed);
      const Scenario sc = random_scenario(robots, rng);
      const planning::PathPlanner planner = scenario_planner(sc.obstacles);
      const SectionClock clock;
      const JointPlanAtStart joint = plan_at_start(sc, planner);
      const double plan_s = clock.wall_s(), plan_cpu_s = clock.cpu_s();
      costs[robots].add(joint.costs);
      double sc_mean = 0.0, sc_planned = 0.0, sc_best = 0.0;
      int sc_n = 0;
      for (size_t i = 0; i < sc.goals.size(); ++i) {
        const planning::RobotSchedule* s = joint.plan.find("r" + std::to_string(i));
        if (!s || !s->moving || !s->ok) continue;
        const double best = planner.plan({sc.starts[i].x, sc.starts[i].y}, sc.goals[i]).length_in;
        const double planned = s->route.length_in();
        sc_mean += 100.0 * (planned - best) / best;
        sc_planned += planned;
        sc_best += best;
        ++sc_n;
      }
      if (sc_n > 0) sc_mean /= sc_n;
      mean_sum += sc_mean * sc_n;
      excess_n += sc_n;
      planned_sum += sc_planned;
      best_sum += sc_best;
      worst = std::max(worst, sc_mean);
      refusals += static_cast<int>(joint.refused.size());
      std::printf(
          "  %2d robots, seed %u: planned excess %.2f %% (mean per robot), %.2f %% (summed), %d planned,"
          " %zu refused, %.2f s wall, %.2f s CPU\n",
          robots, seed, sc_mean, sc_best > 0 ? 100.0 * (sc_planned - sc_best) / sc_best : 0.0, sc_n,
          joint.refused.size(), plan_s, plan_cpu_s);
      for (const std::string& r : joint.refused) std::printf("      refused %s\n", r.c_str());
    }
    all_mean_sum += mean_sum;
    all_n += excess_n;
    std::printf(
        "%2d robots, %d scenarios from seed %u: planned excess %.2f %% mean per robot (worst scenario %.2f %%),"
        " %.2f %% summed\n",
        robots, opt.scenarios, opt.seed, excess_n ? mean_sum / excess_n : 0.0, worst,
        best_sum > 0 ? 100.0 * (planned_sum - best_sum) / best_sum : 0.0);
  }
  // Plan cost also for 1 and 4 robots (the excess figures stay those of 6 and 12).
  for (int robots : {1, 4}) {
    for (int n = 0; n < opt.scenarios; ++n) {
      std::mt19937 rng(scenario_seed(opt.seed, robots, n));
      const Scenario sc = random_scenario(robots, rng);
      costs[robots].add(plan_at_start(sc, scenario_planner(sc.obstacles)).costs);
    }
  }
  print_plan_costs(costs);
  std::printf(
      "joint plans at t = 0: planned excess %.2f %% mean per robot over both sizes, %d refused requests;"
      " %.1f s wall, %.1f s CPU\n",
      all_n ? all_mean_sum / all_n : 0.0, refusals, whole.wall_s(), whole.cpu_s());
  return 0;
}

// The sections of the benchmark run.

// Fastest first: the figure is the highest speed held cleanly, so the sweep
// stops at the first clean speed (slow runs are the long ones).
struct SpeedSweep {
  nlohmann::json max_speed = nlohmann::json::object();  // robots -> mm/s
  std::vector<double> inputs = std::vector<double>(5, 0.0);  // robots -> tracking inputs/s
};

SpeedSweep speed_sweep(unsigned seed, PlanCpu& plan_cpu) {
  const std::vector<double> speeds{500, 400, 300, 200, 100};
  SpeedSweep sweep;
  std::printf("1-4 robots at once (ring of antipodal swaps, r = 40 in):\n");
  for (int k = 1; k <= 4; ++k) {
    double best = 0.0;
    for (double v : speeds) {
      const SpeedRun r = ring(k, v, seed, plan_cpu);
      sweep.inputs[k] = std::max(sweep.inputs[k], r.inputs_per_s);
      std::printf("  %d robot(s) at %3.0f mm/s: %s, %.0f tracking inputs/s (tracker time), %.1f poses per sim s\n", k,
                  v, r.clean ? "clean" : "NOT clean", r.inputs_per_s, r.poses_per_sim_s);
      if (r.clean) {
        best = v;
        break;
      }
    }
    sweep.max_speed[std::to_string(k)] = best;
  }
  return sweep;
}

// Returns how many scenarios ran.
int random_scenarios(const Options& opt, Tally& random, PlanCpu& plan_cpu) {
  int scenarios = 0;
  std::printf("random scenarios (%d each of 6 and 12 robots, seeds from %u):\n", opt.scenarios, opt.seed);
  for (int robots : {6, 12})
    for (int n = 0; n < opt.scenarios; ++n) {
      random_run(robots, scenario_seed(opt.seed, robots, n), random, plan_cpu);
      ++scenarios;
    }
  return scenarios;
}

// Collisions, exits, separation and placement over everything that ran at
// the benchmark's speeds (diamond and random scenarios); the speed sweep is
// reported by its own column.
Tally combined(const Tally& diamond, const Tally& random) {
  Tally all = random;
  all.collisions += diamond.collisions;
  all.left_arena += diamond.left_arena;
  all.min_separation_in = std::min(all.min_separation_in, diamond.min_separation_in);
  all.moves += diamond.moves;
  all.arrived += diamond.arrived;
  all.err_sum += diamond.err_sum;
  all.err_max = std::max(all.err_max, diamond.err_max);
  for (auto& f : diamond.failures) all.failures.push_back(f);
  return all;
}

// The figures of the table and the JSON.
struct Figures {
  double diamond_excess = 0.0;
  int scenarios = 0;
  Tally all, random;
  SpeedSweep sweep;
  PlanCpu plan_cpu;
  double mean_err() const { return all.moves ? all.err_sum / all.moves : 0.0; }
  double mean_excess() const { return random.excess_n ? random.excess_sum / random.excess_n : 0.0; }
  double mean_time() const { return random.time_n ? random.time_sum / random.time_n : 0.0; }
  double min_sep() const { return std::isfinite(all.min_separation_in) ? all.min_separation_in : -1.0; }
};

std::string fixed(double v, int prec = 2) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", prec, v);
  return std::string(b);
}

void print_table(const Options& opt, const Figures& fg, const SectionClock& whole) {
  auto row = [](const char* name, const std::string& measured, const char* goal, bool met) {
    std::printf("  %-28s %14s   %-14s %s\n", name, measured.c_str(), goal, met ? "met" : "NOT MET");
  };
  const Tally& all = fg.all;
  const double mean_err = fg.mean_err(), mean_excess = fg.mean_excess(), min_sep = fg.min_sep();
  std::printf("\nnavigation benchmark (seed %u%s, %.0f s wall, %.0f s CPU)\n", opt.seed,
              opt.only.empty() ? "" : (", only " + opt.only).c_str(), whole.wall_s(), whole.cpu_s());
  std::printf("  %-28s %14s   %-14s\n", "figure", "measured", "goal");
  row("diamond excess per edge", fixed(fg.diamond_excess) + " %", "<= 1 %", fg.diamond_excess <= 1.0);
  row("random scenarios", std::to_string(fg.scenarios) + " (" + std::to_string(fg.random.moves) + " robots)", "", true);
  row("collisions", std::to_string(all.collisions), "0", all.collisions == 0);
  row("left arena", std::to_string(all.left_arena), "0", all.left_arena == 0);
  row("min separation", fixed(min_sep) + " in", "> 13.4 in", min_sep > kRobotDiameterIn);
  row("arrived", std::to_string(all.arrived) + "/" + std::to_string(all.moves), "all", all.arrived == all.moves);
  row("mean final error", fixed(mean_err, 3) + " in", "<= 0.15 in", mean_err <= 0.15);
  row("max final error", fixed(all.err_max, 3) + " in", "<= 0.5 in", all.err_max <= 0.5);
  row("mean path excess", fixed(mean_excess) + " %", "<= 3 %", mean_excess <= 3.0);
  row("mean time to goal", fixed(fg.mean_time(), 1) + " s", "", true);
  for (int k = 1; k <= 4; ++k)
    row(("max speed, " + std::to_string(k) + " robot(s)").c_str(),
        fixed(fg.sweep.max_speed[std::to_string(k)].get<double>(), 0) + " mm/s (" + fixed(fg.sweep.inputs[k], 0) +
            " in/s)",
        "", true);
  for (const auto& [robots, ms] : fg.plan_cpu)
    row(("plan CPU/request, " + std::to_string(robots) + " robots").c_str(), cpu_figures(ms), "p95 <= 50 ms",
        percentile(ms, 95) <= kPlanCpuGoalMs);
  std::printf("  (plan CPU per request: p50 / p95 / max, the controller's CPU time inside submit)\n");
  for (const auto& failure : all.failures) std::printf("  failed: %s\n", failure.c_str());
}

bool write_json(const std::string& file, const Figures& fg) {
  nlohmann::json j;
  j["diamond_excess_pct"] = fg.diamond_excess;
  j["scenarios"] = fg.scenarios;
  j["robots"] = fg.random.moves;
  j["collisions"] = fg.all.collisions;
  j["left_arena"] = fg.all.left_arena;
  j["mean_final_err_in"] = fg.mean_err();
  j["max_final_err_in"] = fg.all.err_max;
  j["mean_path_excess_pct"] = fg.mean_excess();
  j["mean_time_to_goal_s"] = fg.mean_time();
  j["min_separation_in"] = fg.min_sep();
  j["max_speed_mm_s"] = fg.sweep.max_speed;
  nlohmann::json pc = nlohmann::json::object();
  for (const auto& [robots, ms] : fg.plan_cpu)
    pc[std::to_string(robots)] = {{"requests", ms.size()},
                                  {"p50_ms", percentile(ms, 50)},
                                  {"p95_ms", percentile(ms, 95)},
                                  {"max_ms", percentile(ms, 100)}};
  j["plan_cpu_per_request"] = pc;
  std::ofstream out(file);
  if (!(out << j.dump(2) << "\n")) {
    std::cerr << "mint-bench-navigation: cannot write " << file << "\n";
    return false;
  }
  return true;
}

// The sections asked for, then the table (and the JSON).
int run(const Options& opt) {
  const SectionClock whole;
  auto wanted = [&](const char* section) { return opt.only.empty() || opt.only == section; };
  Figures fg;
  Tally diamond_tally;
  if (wanted("diamond")) {
    const SectionClock clock;
    std::printf("diamond (square of %.1f in edges, 200 mm/s):\n", kDiamondEdgeIn);
    fg.diamond_excess = diamond(opt.seed, diamond_tally, fg.plan_cpu);
    clock.print("diamond");
  }
  if (wanted("speed")) {
    const SectionClock clock;
    fg.sweep = speed_sweep(opt.seed, fg.plan_cpu);
    clock.print("speed sweep");
  } else {
    for (int k = 1; k <= 4; ++k) fg.sweep.max_speed[std::to_string(k)] = 0.0;
  }
  if (wanted("random")) {
    const SectionClock clock;
    fg.scenarios = random_scenarios(opt, fg.random, fg.plan_cpu);
    clock.print("random scenarios");
  }
  fg.all = combined(diamond_tally, fg.random);
  print_table(opt, fg, whole);
  if (!opt.json.empty() && !write_json(opt.json, fg)) return 1;
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const Options opt = parse(argc, argv);
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // progress lines as they happen, also into a pipe
  try {
    return opt.plan_only ? plan_only(opt) : run(opt);
  } catch (const std::exception& e) {
    std::cerr << "mint-bench-navigation: " << e.what() << "\n";
    return 1;
  }
}
