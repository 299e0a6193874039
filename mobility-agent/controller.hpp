#pragma once
// The controller (thesis 5.3, 6.2-6.3): turns move requests into safe robot
// motion and watches it through the tracker.
//
// * Planning ahead: every request re-plans all moving robots together
//   (planning::MultiRobotPlanner: shortest obstacle-aware paths, pauses at
//   precomputed points, detours around parked robots); a request that would
//   strand a robot already on its way is refused.
// * Execution: each plan becomes rotate/translate steps for the robot's
//   driver, fed segment by segment from the camera pose (so a segment starts
//   from where the robot really is); planned waits are held here.
// * Monitoring, every cycle: the tracked pose re-anchors the driver's
//   odometry; a robot off its plan by more than replan_deviation_in is
//   re-planned; a robot whose predicted separation from another falls below
//   the collision threshold, or that is about to leave the arena, is halted;
//   no pose for lost_cycles cycles stops the robot until it is seen again;
//   under all of it, the safety filter caps each driver's speed.
// * Arrival: the camera, not odometry, decides: a robot whose steps are done
//   but that is farther than arrival_tolerance_in from its target gets a
//   correction move (at most max_corrections).
//
// Everything it does is reported in the StepReport of the cycle.
#include <cmath>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "mobility-agent/agent.hpp"
#include "mobility-agent/planning/multi_robot.hpp"
#include "mobility-agent/planning/path_planner.hpp"
#include "mobility-agent/planning/safety_filter.hpp"
#include "testbed/testbed_config.hpp"
#include "roomba/robot_port.hpp"
#include "tracker/tracker.hpp"

namespace mint::agent {

struct ControllerConfig {
  double margin_in = 1.0;                // planning clearance beyond the robot radius
  double collision_threshold_in = 14.4;  // centre distance: robot diameter + 1 in
  double halt_horizon_s = 0.4;           // look this far ahead for the separation check
  // ... plus the time a halted robot takes to stand: the driver's ramped
  // stop (roomba::DriverConfig::decel_mm_s2, 250) from its current speed.
  double halt_decel_mm_s2 = 250.0;
  double replan_deviation_in = 3.0;      // tracked vs planned pose
  double replan_after_halt_s = 1.5;      // a halt lasting longer triggers a re-plan
  int lost_cycles = 6;                   // cycles without a pose before the robot stops
  double blind_pause_s = 1.0;            // ... or this long (a slow cycle, a wait for a full scan)
  double lost_timeout_s = 10.0;          // unseen this long: its move fails ("lost")
  double stall_timeout_s = 6.0;          // commanded to drive, no progress this long: "no progress"
  double stall_progress_in = 0.5;        // progress: this far from where it last progressed,
  double stall_progress_rad = 0.1;       //   or turned this much, or a step completed
  double low_battery_fraction = 0.15;    // charge / capacity below this: finishes its move, takes no new one
  double arrival_tolerance_in = 0.15;
  int max_corrections = 4;
  int max_failed_replans = 4;  // a stuck robot's re-plans that may fail before its move does
  double rotate_speed_mm_s = 100.0;
  double correction_speed_mm_s = 50.0;  // translation of a correction (its turn uses rotate_speed)
};

// The planners' settings the controller derives from its config (for
// tools that must plan exactly as it does, e.g. the navigation benchmark).
planning::PlannerConfig path_planner_config(double robot_radius_in, const ControllerConfig& config);
planning::MultiRobotConfig multi_robot_config(const ControllerConfig& config);

// One robot under control: its configuration and the driver that moves it
// (in process, or in a mint-noded process behind a NodedClient).
struct ControlledRobot {
  RobotConfig config;
  roomba::RobotPort* driver = nullptr;  // owned by the testbed
};

class Controller {
 public:
  Controller(const TestbedConfig& testbed, std::vector<ControlledRobot> robots, ControllerConfig config = {});

  // Plans the request together with every other moving robot (earlier
  // issued requests first; same-instant ones with equal standing). Throws
  // std::invalid_argument (user-facing message) for an unknown robot, a
  // target the planner cannot reach (with its reason), or a request whose
  // joint plan would leave a robot already on its way without a schedule
  // (naming that robot); nothing changes then.
  void submit(const MoveRequest& request, double now_s, StepReport& report);

  // What the tracker should look for this cycle.
  std::vector<tracker::Prediction> predictions(double t_s) const;

  // One control cycle at t_s, after the robots advanced and the tracker ran.
  void update(double t_s, const std::vector<tracker::RobotTrack>& tracks, StepReport& report);

  std::optional<PoseReport> last_pose(const std::string& robot) const;
  bool busy() const;

  // MobilityAgent::operator_stop: every move ends ("operator stop"), every
  // driver stops its wheels at once (stop_now), and submit() refuses until
  // operator_resume().
  void operator_stop(double now_s, const std::string& source, StepReport& report);
  void operator_resume(double now_s, const std::string& source, StepReport& report);
  bool operator_stopped() const { return operator_stopped_; }

 private:
  struct Move {
    MoveRequest request;
    planning::RobotSchedule schedule;
    size_t next_step = 0;        // into schedule.trajectory.steps()
    std::optional<double> pause_until_s;  // holding a planned pause until then; none: not pausing
    int corrections = 0;
    int failed_replans = 0;  // in a row; see Controller::replan
    bool stale = false;      // halted and left out of a joint plan: re-plan before going on
    // Out of a runaway's way (evade): planned as moving from the start, never
    // dropped as a move aside nobody needs (another robot's evade the same
    // cycle would otherwise cancel it before its first step).
    bool evading = false;
    double path_in = 0.0;
    // Where the schedule leads: the target, or (blocked) the nearest safe
    // point to it; none: it stands (planned as parked).
    std::optional<Point2> goal;
    bool blocked = false;  // other robots keep it from its target for now; retried
    std::string blocked_by;
    double blocked_since_s = -1.0;
    double retry_at_s = 0.0;
    double closest_in = HUGE_VAL;  // tracked distance to the target, least so far
  };
  struct Robot {
    ControlledRobot controlled;
    std::optional<PoseReport> pose;  // last tracked
    Point2 velocity_in_s;            // from the last two tracked poses
    std::optional<Move> move;
    int unseen_cycles = 0;
    bool lost = false;
    bool halted = false;
    double halted_since_s = 0.0;
    double seen_s = 0.0;      // last cycle it was seen (or not looked for)
    Pose2 progress_pose;      // where it last made progress ...
    double progress_s = 0.0;  // ... and when (or last stood still on purpose)
    bool low_battery = false;
    // Runaway: its driver lost it (link gone, noded silent) and it may still
    // be moving on its last command, an obstacle the others keep clear of
    // (see controller_runaway.cc); Rejoining: its link is back, still out of
    // control until a full scan found it.
    enum class Control { InHand, Runaway, Rejoining };
    Control control = Control::InHand;
    bool out_of_control() const { return control != Control::InHand; }
    double lost_control_s = 0.0;      // when the link was lost
    double link_back_s = 0.0;         // when it came back
    double runaway_speed_in_s = 0.0;  // how fast it may be going: at the loss, then as the camera sees it
  };
  // Where a robot out of control may be over the next seconds: a capsule
  // around the segment from where it was seen along its travel; other
  // robots' centres keep half_width_in from the segment.
  struct RunawayZone {
    Point2 from, to;
    double uncertainty_in = 0.0;  // its speed times the time since it was seen
    double half_width_in = 0.0;
    double distance_to(const Point2& p) const;
  };

  Robot& robot(const std::string& id);
  Pose2 current_pose(const Robot& r) const;
  // The steps of submit().
  bool unstarted_aside(const Robot& r) const;  // a move aside with no step sent yet: stands as parked
  bool planned_moving(const Robot& r, const Robot& requester) const;
  void check_request(const Robot& requester, const MoveRequest& request) const;
  // The requester heads for `goal` (none: it stays, planned as parked).
  planning::MultiRobotPlan plan_jointly(const Robot& requester, const MoveRequest& request,
                                        const std::optional<Point2>& goal, double now_s);
  // Why the joint plan cannot be committed, or "" when it can.
  std::string plan_problem(const Robot& requester, const MoveRequest& request,
                           const planning::MultiRobotPlan& plan) const;
  void hold_left_out(Robot& r, const std::string& requester, const planning::RobotSchedule* s, double now_s,
                     StepReport& report);
  void commit(Robot& requester, const MoveRequest& request, const planning::MultiRobotPlan& plan,
              const std::optional<Point2>& goal, double now_s, StepReport& report);
  // Physical conflicts with other robots (issue 12): see approach().
  bool reachable_alone(const Robot& r, const Point2& target) const;
  std::string nearest_other(const Robot& r, const Point2& target) const;
  void approach(Robot& requester, const MoveRequest& request, const std::string& problem, double now_s,
                StepReport& report);
  void retry_blocked(Robot& r, double t_s, StepReport& report);
  void follow_joint_plan(Robot& r, const planning::RobotSchedule& s, const std::string& requester, double now_s,
                         StepReport& report);
  void feed(Robot& r, double now_s, StepReport& report);
  // How far `id` has come along its current route (arc length, inches), as
  // the camera sees it; infinite when it has no move (arrived, failed).
  double route_progress_in(const std::string& id) const;
  void finish(Robot& r, double now_s, const MoveReason& reason, StepReport& report);
  void replan(Robot& r, double t_s, const std::string& why, StepReport& report);
  void observe(Robot& r, const tracker::RobotTrack& track, double t_s, StepReport& report);
  // The driver's step events and battery: a bumper ends the move.
  void read_driver(Robot& r, double t_s, StepReport& report);
  // A move that drives and gets nowhere ends ("no progress"); waiting on
  // purpose (a planned pause, a halt, lost, capped to a stand) is not that.
  void watch_progress(Robot& r, double t_s, StepReport& report);
  void monitor_separation(double t_s, StepReport& report);
  // Robots out of control (controller_runaway.cc).
  RunawayZone runaway_zone(const Robot& r, double t_s) const;
  void read_driver_events(Robot& r, double t_s, StepReport& report);
  void track_runaway(Robot& r, const tracker::RobotTrack& track, double t_s, StepReport& report);
  void keep_clear_of_runaways(double t_s, StepReport& report);
  // Where `a` could stand clear of the zone, quickest to reach first.
  std::vector<Point2> aside_candidates(const Robot& a, const Robot& b, const RunawayZone& z) const;
  void evade(Robot& a, const Robot& b, const RunawayZone& z, double t_s, StepReport& report);
  void apply_safety_filter();

  TestbedConfig testbed_;
  ControllerConfig config_;
  planning::PathPlanner planner_;
  planning::MultiRobotPlanner multi_planner_;
  planning::SafetyFilter safety_;
  std::vector<Robot> robots_;
  std::vector<std::string> runaway_halt_;  // per robot this cycle: why it must halt for a runaway ("" none)
  bool operator_stopped_ = false;
};

}  // namespace mint::agent
