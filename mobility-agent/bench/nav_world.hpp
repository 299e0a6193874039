#pragma once
// Shared by the navigation benchmark and the closed-loop tests: small
// in-code testbeds for the ClosedLoopTestbed and a runner that drives it in
// virtual time while watching the ground truth (true_pose, never shown to
// the controller) for collisions, arena exits and the closest approach.
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "testbed/testbed_config.hpp"
#include "mobility-agent/closed_loop_testbed.hpp"

namespace mint::agent::navbench {

constexpr double kRobotDiameterIn = 13.4;

// A width x height arena under a grid of cols x rows virtual cameras
// (640x480 at 8.89 px/in, each seeing 72 x 54 in, or 54 x 72 in turned by
// yaw_deg = 90), centred so that the grid covers the arena with equal
// overlaps (as in examples/testbed-virtual.yaml).
inline TestbedConfig make_testbed(double width_in, double height_in, int cols, int rows, double yaw_deg = 0.0,
                                  unsigned seed = 1) {
  TestbedConfig tb;
  tb.file = "<in-code testbed>";
  tb.width_in = width_in;
  tb.height_in = height_in;
  tb.seed = seed;
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      CameraConfig cam;
      cam.id = "cam" + std::to_string(r * cols + c);
      cam.center_in = {width_in * (c + 0.5) / cols, height_in * (r + 0.5) / rows};
      cam.yaw_deg = yaw_deg;
      tb.cameras.push_back(cam);
    }
  return tb;
}

inline void add_robot(TestbedConfig& tb, const Pose2& start, const std::string& protocol = "sci") {
  RobotConfig r;
  const int n = static_cast<int>(tb.robots.size());
  r.id = "r" + std::to_string(n);
  r.tag = "builtin:" + std::to_string(n);
  r.protocol = testbed::parse_protocol(protocol);
  r.start = start;
  tb.robots.push_back(r);
}

struct RunStats {
  double t_s = 0.0;                                                    // virtual time at the end
  bool timed_out = false;                                              // still busy at the deadline
  double min_separation_in = std::numeric_limits<double>::infinity();  // true centres, any pair
  int collisions = 0;                          // pairs that came closer than a diameter (counted once per contact)
  int left_arena = 0;                          // robots whose true centre left the arena (counted once)
  std::map<std::string, double> true_path_in;  // distance the true pose travelled
  std::vector<MoveOutcome> outcomes;
  std::vector<AgentEvent> events;
  long poses = 0;                   // tracked poses reported
  double tracker_process_ms = 0.0;  // summed over cycles
  long tracker_cycles = 0;
  long robots_measured = 0;
};

bool has_event(const RunStats& s, const std::string& robot, const std::string& kind);

// Advances in cycle steps until nothing is busy (or until_s), checking the
// truth after every cycle. `on_cycle(t)` runs before each step (for
// scripted disturbances) and may return false to stop early.
template <typename OnCycle>
RunStats run(ClosedLoopTestbed& tb, const TestbedConfig& cfg, double until_s, OnCycle on_cycle, double start_s = 0.0) {
  RunStats s;
  std::vector<Pose2> last;
  for (const auto& r : cfg.robots) last.push_back(tb.true_pose(r.id));
  std::vector<std::vector<bool>> touching(cfg.robots.size(), std::vector<bool>(cfg.robots.size(), false));
  std::vector<bool> outside(cfg.robots.size(), false);
  double t = start_s;
  bool started = false;
  while (t < until_s - 1e-9) {
    if (!on_cycle(t)) break;
    if (started && !tb.busy()) break;
    started = true;
    t += cfg.cycle_s;
    StepReport rep = tb.advance_to(t);
    s.poses += static_cast<long>(rep.poses.size());
    for (auto& o : rep.outcomes) s.outcomes.push_back(o);
    for (auto& e : rep.events) s.events.push_back(e);
    const auto& cyc = tb.last_tracking_cycle();
    s.tracker_process_ms += cyc.process_ms;
    s.robots_measured += cyc.robots_measured;
    ++s.tracker_cycles;
    std::vector<Pose2> now;
    for (size_t i = 0; i < cfg.robots.size(); ++i) {
      const Pose2 p = tb.true_pose(cfg.robots[i].id);
      s.true_path_in[cfg.robots[i].id] += std::hypot(p.x - last[i].x, p.y - last[i].y);
      const bool out = p.x < 0 || p.y < 0 || p.x > cfg.width_in || p.y > cfg.height_in;
      if (out && !outside[i]) ++s.left_arena;
      outside[i] = out;
      now.push_back(p);
    }
    last = now;
    for (size_t i = 0; i < now.size(); ++i)
      for (size_t j = i + 1; j < now.size(); ++j) {
        const double d = std::hypot(now[i].x - now[j].x, now[i].y - now[j].y);
        s.min_separation_in = std::min(s.min_separation_in, d);
        const bool touch = d < kRobotDiameterIn;
        if (touch && !touching[i][j]) ++s.collisions;
        touching[i][j] = touch;
      }
  }
  s.t_s = t;
  s.timed_out = tb.busy();
  return s;
}

inline RunStats run(ClosedLoopTestbed& tb, const TestbedConfig& cfg, double until_s, double start_s = 0.0) {
  return run(
      tb, cfg, until_s, [](double) { return true; }, start_s);
}

inline bool has_event(const RunStats& s, const std::string& robot, const std::string& kind) {
  return std::any_of(s.events.begin(), s.events.end(),
                     [&](const AgentEvent& e) { return e.robot == robot && event_kind_name(e.kind) == kind; });
}

inline const MoveOutcome* outcome_of(const RunStats& s, RequestId id) {
  for (const auto& o : s.outcomes)
    if (o.id == id) return &o;
  return nullptr;
}

}  // namespace mint::agent::navbench
