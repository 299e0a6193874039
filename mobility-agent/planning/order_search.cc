// The search over planning orders. Two strategies for a robot that cannot
// wait its way past another: plan it ahead of the other first (keeps paths
// short), or step aside at once (robust in crowds); and several orders
// among robots of equal priority (the greedy one by blocking score, then
// seeded shuffles of it). All are planned; the plan that fits more robots
// in wins, and on a tie the one with less way beyond the shortest paths in
// the static map.
#include <algorithm>
#include <limits>
#include <optional>
#include <random>

#include "mobility-agent/planning/multi_robot_detail.hpp"

namespace mint::agent::planning::detail {

namespace {

// How a plan is ranked: fewer failed moving robots, then less excess way.
struct PlanScore {
  int failures = 0;
  double excess_in = 0.0;
  bool better_than(const PlanScore& o) const {
    return failures < o.failures || (failures == o.failures && excess_in < o.excess_in - 1e-6);
  }
};

PlanScore score_of(const MultiRobotPlan& p, const std::vector<double>& shortest) {
  PlanScore s;
  for (size_t i = 0; i < p.robots.size(); ++i) {
    const RobotSchedule& r = p.robots[i];
    if (!r.moving) continue;
    if (!r.ok) ++s.failures;
    else s.excess_in += r.route.length_in() - shortest[i];
  }
  return s;
}

}  // namespace

std::vector<size_t> planning_order(const PlanningContext& ctx, const std::vector<RobotTask>& tasks, int variant) {
  const double thr = ctx.config.collision_threshold_in;
  std::vector<size_t> order;
  for (size_t i = 0; i < tasks.size(); ++i)
    if (tasks[i].goal) order.push_back(i);
  // Blocking score: +1 per other robot whose straight route passes near my
  // target (I should park late), -1 per one passing near my start (I should leave early).
  std::vector<int> score(tasks.size(), 0);
  if (ctx.config.order_by_blocking) {
    for (size_t a : order) {
      for (size_t b : order) {
        if (a == b) continue;
        const std::vector<Point2> route_b{{tasks[b].pose.x, tasks[b].pose.y}, *tasks[b].goal};
        if (distance_to_polyline(*tasks[a].goal, route_b) < thr) ++score[a];
        if (distance_to_polyline({tasks[a].pose.x, tasks[a].pose.y}, route_b) < thr) --score[a];
      }
    }
  }
  std::sort(order.begin(), order.end(), [&tasks, &score](size_t a, size_t b) {
    if (tasks[a].priority != tasks[b].priority) return tasks[a].priority < tasks[b].priority;
    if (score[a] != score[b]) return score[a] < score[b];
    return tasks[a].id < tasks[b].id;
  });
  if (variant > 0) {
    // A seeded shuffle of that order within each run of equal priority
    // (deterministic: the seed is the variant).
    std::mt19937 rng(static_cast<unsigned>(variant));
    for (size_t a = 0; a < order.size();) {
      size_t b = a;
      while (b < order.size() && tasks[order[b]].priority == tasks[order[a]].priority) ++b;
      std::shuffle(order.begin() + static_cast<long>(a), order.begin() + static_cast<long>(b), rng);
      a = b;
    }
  }
  return order;
}

MultiRobotPlan search_planning_orders(const PlanningContext& ctx, const std::vector<RobotTask>& tasks, double now_s) {
  std::vector<double> shortest(tasks.size(), 0.0);
  for (size_t i = 0; i < tasks.size(); ++i) {
    if (!tasks[i].goal) continue;
    const PathResult p = ctx.plan_path({tasks[i].pose.x, tasks[i].pose.y}, *tasks[i].goal);
    if (p.ok()) shortest[i] = p.length_in;
  }
  std::optional<MultiRobotPlan> best;
  PlanScore best_score;
  PlanWork effort;
  // One pass; false once the work bound stops the search. The first pass
  // always runs to the end: without it there is no plan at all. While the
  // best plan leaves a moving robot out (its request would be refused) the
  // search goes on up to the larger rescue bound.
  auto bound = [&]() {
    const long b = ctx.config.max_search_work;
    return best && best_score.failures > 0 ? b * ctx.config.rescue_work_factor : b;
  };
  auto try_pass = [&](bool reorder_first, const std::vector<size_t>& order) {
    if (best && bound() > 0 && ctx.work.used() >= bound()) return false;
    ctx.work.arm(best ? bound() : 0);
    std::optional<MultiRobotPlan> p;
    try {
      p = plan_in_order(ctx, tasks, now_s, reorder_first, order);
    } catch (const WorkMeter::Exhausted&) {
      return false;  // abandoned half-way: the best plan so far stands
    }
    ++effort.passes;
    const PlanScore s = score_of(*p, shortest);
    if (!best || s.better_than(best_score)) {
      best = std::move(p);
      best_score = s;
    }
    return true;
  };
  std::vector<std::vector<size_t>> tried;
  for (int variant = 0; variant < ctx.config.tie_orders && !effort.truncated; ++variant) {
    // A shuffle that changes nothing (no ties, one robot moving) would only
    // plan the same again.
    std::vector<size_t> order = planning_order(ctx, tasks, variant);
    if (std::find(tried.begin(), tried.end(), order) != tried.end()) continue;
    tried.push_back(order);
    for (bool reorder_first : {true, false}) {
      if (!try_pass(reorder_first, order)) {
        effort.truncated = true;
        break;
      }
    }
  }
  ctx.work.arm(0);
  MultiRobotPlan& plan = *best;
  plan.work = effort;
  plan.min_separation_in = std::numeric_limits<double>::infinity();
  const MultiRobotConfig& cfg = ctx.config;
  for (size_t i = 0; i < plan.robots.size(); ++i) {
    for (size_t j = i + 1; j < plan.robots.size(); ++j) {
      const Trajectory &a = plan.robots[i].trajectory, &b = plan.robots[j].trajectory;
      // A pair whose boxes are farther apart than the minimum so far cannot lower it.
      if (bounds_distance(a, b) - kBoundsRounding >= plan.min_separation_in) continue;
      plan.min_separation_in = std::min(
          plan.min_separation_in, min_separation(a, b, now_s, now_s + cfg.lookahead_s, cfg.sample_dt_s));
    }
  }
  return std::move(plan);
}

}  // namespace mint::agent::planning::detail
