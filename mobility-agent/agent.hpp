#pragma once
// The mobility-agent interface ns2-mint talks to (Veins/TraCI style lockstep):
// the simulator owns time; between steps it submits move requests, and each
// advance_to(T) returns, batched, every pose, outcome and event of that step.
// Behind it: the virtual testbed (embedded), or a remote mint-agent.
#include <chrono>
#include <optional>
#include <string>
#include <vector>

#include "mint/geometry.hpp"
#include "mint/reports.hpp"  // EventKind, AgentEvent, PoseOrigin, MoveEnd, MoveReason

namespace mint::agent {

using RequestId = long;

struct MoveRequest {
  RequestId id = 0;
  std::string robot;         // robot id from the testbed file
  Point2 target;             // arena inches
  double speed_mm_s = 0.0;   // cruise speed on the arena floor
  double issued_at_s = 0.0;  // simulation time the script asked for it
  // Refuse a target other robots block for now (today's refusal) instead of
  // accepting it, waiting as near as is safe and ending "blocked" if the
  // way has not cleared when the next move comes.
  bool strict = false;
};

// Which clock a testbed's cycles follow.
enum class TestbedTime {
  Virtual,  // lockstep with the simulation: virtual robots and cameras only
  Wall,     // real time: real robots (through mint-noded) and cameras may join
};

// Seconds on the machine's monotonic clock (the same in every process on
// it): what real-time mode measures lags with.
inline double monotonic_now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

struct PoseReport {
  std::string robot;
  double t_s = 0.0;                      // simulation time the pose was true (capture time)
  Pose2 pose;                            // arena inches / radians
  PoseOrigin source = PoseOrigin::Sift;  // what measured it (pose_origin_name: mint.jsonl's spelling)
  double error_in = 0.0;                 // 1-sigma position uncertainty estimate (0 = unknown)
  int inliers = 0;                       // features supporting the pose (tracker only)
  int cameras = 0;                       // cameras that contributed (tracker only)
  // Real-time mode: when the frames were captured, in monotonic_now_s()
  // seconds; 0 = not measured (virtual time).
  double captured_wall_s = 0.0;
};

// The reason of every move an operator stop ends, and the start of every
// refusal while it latches.
inline const std::string kOperatorStopReason = move_end_name(MoveEnd::OperatorStop);

struct MoveOutcome {
  RequestId id = 0;
  std::string robot;
  double t_s = 0.0;
  bool arrived = false;
  // Arrived, Blocked (other robots kept it from its target until the next
  // move came), Superseded (late when the next move came), or why it failed
  // (OperatorStop, Bump, NoProgress, Lost, ... with the detail); spelled by
  // reason_text() ("bump: ...").
  MoveReason reason;
  Pose2 final_pose;
  double path_in = 0.0;           // distance actually travelled for this request
  double closest_in = 0.0;        // closest tracked approach to the target
  std::string blocked_by;         // the robot in the way, when it was ever blocked
  double blocked_since_s = -1.0;  // when it was first blocked (-1: never)
};

// AgentEvent (steps, pauses, replans, halts, tracking lost/regained, faults):
// mint/reports.hpp.

// A move's planned path, reported when the controller makes or changes it
// (a new move, a replan, a joint plan that detours it): the browser view
// draws it, mint.jsonl keeps it as a `plan` record.
struct PlannedPath {
  double t_s = 0.0;
  std::string robot;
  RequestId id = 0;                // the move it is for (0: an internal move, e.g. moved aside)
  std::vector<Point2> waypoints;   // arena inches, first = where the robot stood, last = the target
};

struct StepReport {
  std::vector<PoseReport> poses;
  std::vector<MoveOutcome> outcomes;
  std::vector<AgentEvent> events;
  std::vector<PlannedPath> plans;
};

// Appends what `later` reported after `into` (a report over a longer span).
inline void append(StepReport& into, const StepReport& later) {
  into.poses.insert(into.poses.end(), later.poses.begin(), later.poses.end());
  into.outcomes.insert(into.outcomes.end(), later.outcomes.begin(), later.outcomes.end());
  into.events.insert(into.events.end(), later.events.begin(), later.events.end());
  into.plans.insert(into.plans.end(), later.plans.begin(), later.plans.end());
}

// What the tracker last searched in one camera for one robot (the browser
// view's camera panel): the ROI's pixels and the features matched there.
struct CameraRoi {
  std::string camera_id;
  std::string robot_id;
  double t_s = 0.0;
  int x = 0, y = 0, width = 0, height = 0;  // the ROI in frame pixels
  std::vector<unsigned char> bgr;           // width * height * 3 bytes, row by row; empty: no pixels here
  std::vector<Point2> matched_px;           // matched features, frame pixels
};

struct CameraRois {
  std::string unavailable;  // why there is nothing to show (no frames with pose_source: model, ...)
  int frame_width = 0, frame_height = 0;
  std::vector<CameraRoi> rois;
};

class MobilityAgent {
 public:
  virtual ~MobilityAgent() = default;

  // Queues a move for the robot, replacing any move it is executing (the
  // replaced one completes with reason "superseded"). Throws
  // std::invalid_argument with a user-facing message if the request cannot
  // be accepted (unknown robot, target unreachable, ...).
  virtual void submit(const MoveRequest& request) = 0;

  // Advances the testbed to simulation time t_s (>= last time) and returns
  // what happened since the previous call.
  virtual StepReport advance_to(double t_s) = 0;

  // Last known pose of a robot (the start pose before any tracking).
  virtual std::optional<PoseReport> last_pose(const std::string& robot) const = 0;

  // True while any robot has a move in progress (the tick keeps running).
  virtual bool busy() const = 0;

  // What this agent reports poses from (sift, model or ground-truth), for the log header.
  virtual PoseOrigin pose_source() const = 0;

  // Operator stop (the browser view's stop button, a daemon's stop command;
  // `source` names who pressed it, for the log): within one cycle every
  // robot stands, each move in progress ends with reason "operator stop",
  // and the stop latches: submit() refuses every request, naming the
  // operator stop, until operator_resume(). RealTimeAgent: from any thread.
  virtual void operator_stop(const std::string& source) = 0;
  virtual void operator_resume(const std::string& source) = 0;
  virtual bool operator_stopped() const = 0;

  // A file descriptor that is readable while reports wait for advance_to(),
  // for an event loop to wait on instead of polling (ns-2's RealTime
  // scheduler waits in Tcl's notifier), or -1: a lockstep agent reports only
  // when it is advanced.
  virtual int reports_ready_fd() const { return -1; }

  // The browser view's camera panel. keep_camera_rois(true): from the next
  // cycle on the tracker keeps a copy of the ROIs it measured robots from;
  // false: nothing is copied. camera_rois(): the latest of one camera, or
  // why there are none (an agent without frames says so). Same thread as
  // advance_to().
  virtual void keep_camera_rois(bool keep) { (void)keep; }
  virtual CameraRois camera_rois(const std::string& camera) const {
    (void)camera;
    return {"this agent keeps no camera frames (poses from " + std::string(pose_origin_name(pose_source())) + ")", 0, 0, {}};
  }
};

}  // namespace mint::agent
