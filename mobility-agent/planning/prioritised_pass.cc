// One greedy pass in one planning order: each moving robot is scheduled
// around those before it. A robot that asks for help is moved ahead of the
// one it cannot get around, or that one waits at its start (within a budget
// of restarts); a robot that still does not fit is deferred until everyone
// else has arrived; only if even that fails does it fail, and stays put as
// an obstacle. Each failure or deferral restarts the pass, so it terminates.
#include <algorithm>
#include <cmath>
#include <limits>

#include "mobility-agent/planning/multi_robot_detail.hpp"

namespace mint::agent::planning::detail {

namespace {

const std::string kYieldReason = "wait at start for a lower-priority robot to step aside";

// The robots scheduled so far in this attempt of the pass.
struct Scheduled {
  std::map<std::string, double> delays;  // robot -> wait at its start so another can step aside
  std::vector<Planned> planned;
  std::vector<Outcome> outcomes;
};

class PrioritisedPass {
 public:
  PrioritisedPass(const PlanningContext& ctx, const std::vector<RobotTask>& tasks, double now_s, bool reorder_first,
                  std::vector<size_t> order)
      : ctx_(ctx), tasks_(tasks), now_s_(now_s), reorder_first_(reorder_first), order_(std::move(order)) {}

  MultiRobotPlan run() {
    for (;;) {
      const std::vector<ConvexRegion> static_regions = static_regions_now();
      if (mark_occupied_targets()) continue;
      Scheduled s;
      if (!schedule_moving(static_regions, s)) continue;
      if (!schedule_deferred(static_regions, s)) continue;
      return assemble(s);
    }
  }

 private:
  bool is_static(const RobotTask& t) const { return !t.goal || failed_.count(t.id) || deferred_.count(t.id); }
  bool defer(const std::string& id) {
    if (deferred_.insert(id).second) deferred_seq_.push_back(id);
    return true;
  }
  const RobotTask& task_named(const std::string& id) const {
    return *std::find_if(tasks_.begin(), tasks_.end(), [&](const RobotTask& x) { return x.id == id; });
  }
  void record_failure(const std::string& id, const Outcome& o, const std::string& unresolved) {
    failed_[id] = o.kind == Outcome::failed || !o.schedule.failure.empty() ? o.schedule.failure : unresolved;
    failed_status_[id] = o.kind == Outcome::failed ? o.schedule.path_status : PathStatus::unreachable;
  }

  std::vector<ConvexRegion> static_regions_now() const;
  bool mark_occupied_targets();
  bool schedule_moving(const std::vector<ConvexRegion>& static_regions, Scheduled& s);
  bool schedule_deferred(const std::vector<ConvexRegion>& static_regions, Scheduled& s);
  MultiRobotPlan assemble(Scheduled& s) const;

  const PlanningContext& ctx_;
  const std::vector<RobotTask>& tasks_;
  const double now_s_;
  const bool reorder_first_;
  std::vector<size_t> order_;                  // re-ordered as it plans; kept across restarts
  std::map<std::string, std::string> failed_;  // id -> reason (from earlier attempts)
  std::map<std::string, PathStatus> failed_status_;
  // Robots that could not be fitted in: they wait (as obstacles) until all
  // others have arrived, then go, in deferred_seq_ order.
  std::set<std::string> deferred_;
  std::vector<std::string> deferred_seq_;
};

// Parked, failed and deferred robots as discs.
std::vector<ConvexRegion> PrioritisedPass::static_regions_now() const {
  const double thr = ctx_.config.collision_threshold_in;
  std::vector<ConvexRegion> regions;
  for (const RobotTask& t : tasks_) {
    if (!is_static(t)) continue;
    // A deferred robot moves later: the others are checked against it as
    // a moving robot then, with the sampling buffer; keep that much away.
    const bool moves_later = deferred_.count(t.id) && !failed_.count(t.id);
    regions.push_back(disc_region({t.pose.x, t.pose.y},
                                  thr + (moves_later ? max_sampling_buffer_in(ctx_.config) : 0.0) + 0.01,
                                  ctx_.planner.config().circle_segments, "robot " + t.id));
  }
  return regions;
}

// A target a static robot stands on: the requester fails, or, if that robot
// is deferred (it leaves late), is deferred too so it arrives after. True if
// that changed anything (the pass restarts).
bool PrioritisedPass::mark_occupied_targets() {
  const double thr = ctx_.config.collision_threshold_in;
  for (size_t k : order_) {
    const RobotTask& t = tasks_[k];
    if (failed_.count(t.id)) continue;
    for (const RobotTask& s : tasks_) {
      if (!is_static(s) || s.id == t.id || distance(Point2{s.pose.x, s.pose.y}, *t.goal) >= thr) continue;
      if (deferred_.count(s.id) && !failed_.count(s.id)) {
        if (!deferred_.count(t.id)) return defer(t.id);
        continue;
      }
      failed_[t.id] = "target " + point_text(*t.goal) + " is occupied by robot " + s.id + " (parked); move it first";
      failed_status_[t.id] = PathStatus::target_in_obstacle;
      return true;
    }
  }
  return false;
}

// The moving robots in order. False if a robot was deferred or failed (the
// pass restarts without it).
bool PrioritisedPass::schedule_moving(const std::vector<ConvexRegion>& static_regions, Scheduled& s) {
  const int max_restarts = ctx_.config.max_restarts_per_robot * static_cast<int>(order_.size());
  Swaps swapped;
  std::vector<size_t> planned_at;  // position in order_ of each planned robot
  int restarts = 0;
  for (size_t pos = 0; pos < order_.size();) {
    const RobotTask& t = tasks_[order_[pos]];
    if (failed_.count(t.id) || deferred_.count(t.id)) {
      ++pos;
      continue;
    }
    auto schedule = [&](const Swaps& sw) {
      return schedule_robot(ctx_,
                            {t, s.planned, s.delays[t.id], kYieldReason, sw, reorder_first_, static_regions, now_s_});
    };
    Outcome o = schedule(swapped);
    if (restarts >= max_restarts) {
      // Out of re-plans: detour around parked robots instead of reordering.
      Swaps no_more = swapped;
      while (o.kind == Outcome::needs_swap && no_more.insert({t.id, o.delay_robot}).second) o = schedule(no_more);
    }
    const bool wants_help = o.kind == Outcome::needs_delay || o.kind == Outcome::needs_swap;
    if (wants_help && restarts < max_restarts) {
      ++restarts;
      const size_t other_pos = static_cast<size_t>(
          std::find_if(order_.begin(), order_.end(), [&](size_t i) { return tasks_[i].id == o.delay_robot; }) -
          order_.begin());
      // First let this robot plan before the one it cannot get around;
      // if that was tried already, make the other wait at its start.
      if (swapped.insert({t.id, o.delay_robot}).second) {
        std::rotate(order_.begin() + static_cast<long>(other_pos), order_.begin() + static_cast<long>(pos),
                    order_.begin() + static_cast<long>(pos) + 1);
      } else {
        s.delays[o.delay_robot] += o.delay_s;
      }
      // Robots planned before the changed one keep their schedules.
      while (!planned_at.empty() && planned_at.back() >= other_pos) {
        planned_at.pop_back();
        s.planned.pop_back();
        s.outcomes.pop_back();
      }
      pos = other_pos;
      continue;
    }
    if (wants_help && !deferred_.count(t.id)) return !defer(t.id);
    if (o.kind != Outcome::ok) {
      record_failure(t.id, o, "no conflict-free schedule with robot " + o.delay_robot + " within the lookahead");
      return false;
    }
    s.planned.push_back({&t, o.schedule.route, o.schedule.trajectory});
    s.outcomes.push_back(std::move(o));
    planned_at.push_back(pos);
    ++pos;
  }
  return true;
}

// Deferred robots go one after the other once everyone else has arrived.
// False if one of them failed (the pass restarts without it).
bool PrioritisedPass::schedule_deferred(const std::vector<ConvexRegion>& static_regions, Scheduled& s) {
  std::set<std::string> gone;  // deferred robots already scheduled: no longer at their start
  for (const std::string& id : deferred_seq_) {
    const RobotTask& t = task_named(id);
    if (failed_.count(t.id)) continue;
    double others_done = now_s_;
    Swaps no_reordering;
    for (const Planned& p : s.planned) {
      others_done = std::max(others_done, p.trajectory.end_s());
      no_reordering.insert({t.id, p.task->id});
    }
    std::vector<ConvexRegion> others_static;
    for (const ConvexRegion& r : static_regions) {
      bool moved = r.label == "robot " + t.id;
      for (const std::string& g : gone) moved = moved || r.label == "robot " + g;
      if (!moved) others_static.push_back(r);
    }
    const std::string reason = "wait at start until the other robots have arrived";
    Outcome o = schedule_robot(ctx_, {t, s.planned, others_done - now_s_ + ctx_.config.wait_step_s, reason,
                                      no_reordering, false, others_static, now_s_});
    if (o.kind != Outcome::ok) {
      // Here only a path failure keeps its own reason (the main loop also keeps a detour's).
      failed_[t.id] = o.kind == Outcome::failed ? o.schedule.failure
                                                : "no conflict-free schedule, not even after the others arrived";
      failed_status_[t.id] = o.kind == Outcome::failed ? o.schedule.path_status : PathStatus::unreachable;
      return false;
    }
    o.events.push_back(
        {now_s_, t.id, EventKind::Pause, "deferred: no conflict-free way among the others, goes after they arrive"});
    gone.insert(t.id);
    s.planned.push_back({&t, o.schedule.route, o.schedule.trajectory});
    s.outcomes.push_back(std::move(o));
  }
  return true;
}

// Every robot's schedule (stationary for parked and failed ones), the
// events and the last arrival.
MultiRobotPlan PrioritisedPass::assemble(Scheduled& s) const {
  MultiRobotPlan result;
  for (const RobotTask& t : tasks_) {
    RobotSchedule r;
    r.id = t.id;
    r.moving = t.goal.has_value();
    r.route.waypoints = {{t.pose.x, t.pose.y}};
    r.trajectory = Trajectory::stationary(t.pose, now_s_);
    if (auto f = failed_.find(t.id); f != failed_.end()) {
      r.ok = false;
      r.failure = f->second;
      r.path_status = failed_status_.at(t.id);
      result.events.push_back({now_s_, t.id, EventKind::Fault, "not moving: " + f->second});
    }
    result.robots.push_back(std::move(r));
  }
  for (Outcome& o : s.outcomes) {
    for (RobotSchedule& r : result.robots) {
      if (r.id == o.schedule.id) r = std::move(o.schedule);
    }
    result.events.insert(result.events.end(), o.events.begin(), o.events.end());
  }
  for (const auto& [id, d] : s.delays) {
    if (d > 0.0)
      result.events.push_back({now_s_, id, EventKind::Pause,
                               fmt("will wait %.2f s at its start so a lower-priority robot can step aside", d)});
  }
  // min_separation_in is left to the search: only the plan it keeps needs it.
  result.end_s = now_s_;
  for (const RobotSchedule& r : result.robots) result.end_s = std::max(result.end_s, r.trajectory.end_s());
  return result;
}

}  // namespace

MultiRobotPlan plan_in_order(const PlanningContext& ctx, const std::vector<RobotTask>& tasks, double now_s,
                             bool reorder_first, std::vector<size_t> order) {
  return PrioritisedPass(ctx, tasks, now_s, reorder_first, std::move(order)).run();
}

}  // namespace mint::agent::planning::detail
