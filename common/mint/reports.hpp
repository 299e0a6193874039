#pragma once
// The vocabulary of what the mobility agent reports (mint.jsonl's `event`
// kinds, a pose's `source`, a move outcome's `reason`) as types, each with
// the one function that spells it for mint.jsonl and the wire and the one
// that reads the spelling back (the remote agent's replies). Here, below
// planning/ and the agent, because the planner reports events too.
#include <string>

namespace mint::agent {

// An `event` record's `kind`.
enum class EventKind {
  Step,      // a step sent to a driver; a move aside that ended routinely
  Pause,     // a planned pause begins (or is planned)
  Resume,    // going on after a pause, a halt, a blocked spell, a rejoin
  Replan,    // a move's plan changed
  Halt,      // stopped for safety (separation, a runaway, no plan yet)
  Blocked,   // other robots keep it from its target for now
  Correct,   // the steps done, the camera sees it off its target: a correction
  Plan,      // a planned path (its length, arrival)
  Lost,      // tracking lost the robot
  Found,     // tracking (or its link) found it again
  Fault,     // something failed: a camera, tracking, a robot, the loop
  Battery,   // the battery fell below the threshold
  Camera,    // a camera's state changed for the better
  Tracking,  // the twin's tracking figures (benchmarks)
  Fidelity,  // how the testbed is simulated (header-like, t = 0)
  Operator,  // operator stop / resume
  Overflow,  // real time: reports were dropped while the simulation lagged
  Overrun,   // real time: a cycle started late
};
// "step", "pause", ...: mint.jsonl's and the wire's spelling.
const char* event_kind_name(EventKind kind);
// Throws std::invalid_argument naming the text.
EventKind parse_event_kind(const std::string& text);

// Everything worth a line in mint.jsonl besides poses and outcomes: steps,
// pauses, replans, halts, tracking lost/regained, faults.
struct AgentEvent {
  double t_s = 0.0;
  std::string robot;  // empty for testbed-wide events
  EventKind kind = EventKind::Fault;
  std::string detail;  // human-readable; JSON-safe text
};

// What measured a reported pose (never pretend).
enum class PoseOrigin {
  Sift,         // the tracker, from camera frames
  Model,        // the tracker's measured error model (pose_source: model)
  GroundTruth,  // the kinematic model's own state
  Start,        // the testbed file's start pose: not measured yet
};
// "sift", "model", "ground-truth", "start".
const char* pose_origin_name(PoseOrigin origin);
PoseOrigin parse_pose_origin(const std::string& text);  // throws std::invalid_argument

// How a move ended.
enum class MoveEnd {
  Arrived,
  Blocked,       // other robots kept it from its target until the next move came
  Superseded,    // late when the next move came
  OperatorStop,  // the operator stop ended it
  Bump,          // a bumper during the move
  Cliff,         // the driver failed on a cliff sensor
  WheelDrop,     // ... on a wheel drop
  RobotFailed,   // the driver failed otherwise (link gone, robot silent)
  NoProgress,    // driven and getting nowhere for stall_timeout_s
  Lost,          // not seen for lost_timeout_s
  CannotReplan,  // no plan after max_failed_replans tries
  KeptClear,     // moved out of a runaway robot's way
};
// A move's reason: the kind and, for the failures, what happened.
struct MoveReason {
  MoveEnd kind = MoveEnd::Arrived;
  std::string detail;  // empty for arrived, blocked, superseded, operator stop
  bool operator==(const MoveReason& o) const { return kind == o.kind && detail == o.detail; }
  bool operator!=(const MoveReason& o) const { return !(*this == o); }
};
// "arrived", "blocked", "superseded", "operator stop", "bump", "cliff",
// "wheel drop", "robot failed", "no progress", "lost", "cannot re-plan",
// "kept clear".
const char* move_end_name(MoveEnd kind);
// mint.jsonl's, the wire's and mint-on-arrival's `reason`: the kind's
// name, then ": " and the detail when there is one ("bump: bumper left").
std::string reason_text(const MoveReason& reason);
// The other way; throws std::invalid_argument naming the text when it does
// not start with a kind's name.
MoveReason parse_reason(const std::string& text);

}  // namespace mint::agent
