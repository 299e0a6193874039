#include "mint/reports.hpp"

#include <stdexcept>

namespace mint::agent {
namespace {

// Every value of an enum, for the parsers (kept next to the enums' order).
constexpr EventKind kEventKinds[] = {EventKind::Step,     EventKind::Pause,    EventKind::Resume,   EventKind::Replan,
                                     EventKind::Halt,     EventKind::Blocked,  EventKind::Correct,  EventKind::Plan,
                                     EventKind::Lost,     EventKind::Found,    EventKind::Fault,    EventKind::Battery,
                                     EventKind::Camera,   EventKind::Tracking, EventKind::Fidelity, EventKind::Operator,
                                     EventKind::Overflow, EventKind::Overrun};
constexpr PoseOrigin kPoseOrigins[] = {PoseOrigin::Sift, PoseOrigin::Model, PoseOrigin::GroundTruth, PoseOrigin::Start};
constexpr MoveEnd kMoveEnds[] = {MoveEnd::Arrived,    MoveEnd::Blocked, MoveEnd::Superseded,   MoveEnd::OperatorStop,
                                 MoveEnd::Bump,       MoveEnd::Cliff,   MoveEnd::WheelDrop,    MoveEnd::RobotFailed,
                                 MoveEnd::NoProgress, MoveEnd::Lost,    MoveEnd::CannotReplan, MoveEnd::KeptClear};

template <class E, size_t N, class Name>
std::string spellings(const E (&all)[N], Name name) {
  std::string out;
  for (size_t i = 0; i < N; ++i) out += std::string(i ? ", " : "") + name(all[i]);
  return out;
}

// The value of `all` whose name is `text`; else an error naming `what` and
// every spelling.
template <class E, size_t N, class Name>
E parse_spelled(const std::string& text, const E (&all)[N], Name name, const char* what) {
  for (E value : all)
    if (text == name(value)) return value;
  throw std::invalid_argument("unknown " + std::string(what) + " '" + text + "' (expected one of " +
                              spellings(all, name) + ")");
}

}  // namespace

const char* event_kind_name(EventKind kind) {
  switch (kind) {
    case EventKind::Step:
      return "step";
    case EventKind::Pause:
      return "pause";
    case EventKind::Resume:
      return "resume";
    case EventKind::Replan:
      return "replan";
    case EventKind::Halt:
      return "halt";
    case EventKind::Blocked:
      return "blocked";
    case EventKind::Correct:
      return "correct";
    case EventKind::Plan:
      return "plan";
    case EventKind::Lost:
      return "lost";
    case EventKind::Found:
      return "found";
    case EventKind::Fault:
      return "fault";
    case EventKind::Battery:
      return "battery";
    case EventKind::Camera:
      return "camera";
    case EventKind::Tracking:
      return "tracking";
    case EventKind::Fidelity:
      return "fidelity";
    case EventKind::Operator:
      return "operator";
    case EventKind::Overflow:
      return "overflow";
    case EventKind::Overrun:
      return "overrun";
  }
  throw std::invalid_argument("event kind " + std::to_string(static_cast<int>(kind)) + " has no name");
}

EventKind parse_event_kind(const std::string& text) {
  return parse_spelled(text, kEventKinds, event_kind_name, "event kind");
}

const char* pose_origin_name(PoseOrigin origin) {
  switch (origin) {
    case PoseOrigin::Sift:
      return "sift";
    case PoseOrigin::Model:
      return "model";
    case PoseOrigin::GroundTruth:
      return "ground-truth";
    case PoseOrigin::Start:
      return "start";
  }
  throw std::invalid_argument("pose origin " + std::to_string(static_cast<int>(origin)) + " has no name");
}

PoseOrigin parse_pose_origin(const std::string& text) {
  return parse_spelled(text, kPoseOrigins, pose_origin_name, "pose source");
}

const char* move_end_name(MoveEnd kind) {
  switch (kind) {
    case MoveEnd::Arrived:
      return "arrived";
    case MoveEnd::Blocked:
      return "blocked";
    case MoveEnd::Superseded:
      return "superseded";
    case MoveEnd::OperatorStop:
      return "operator stop";
    case MoveEnd::Bump:
      return "bump";
    case MoveEnd::Cliff:
      return "cliff";
    case MoveEnd::WheelDrop:
      return "wheel drop";
    case MoveEnd::RobotFailed:
      return "robot failed";
    case MoveEnd::NoProgress:
      return "no progress";
    case MoveEnd::Lost:
      return "lost";
    case MoveEnd::CannotReplan:
      return "cannot re-plan";
    case MoveEnd::KeptClear:
      return "kept clear";
  }
  throw std::invalid_argument("move end " + std::to_string(static_cast<int>(kind)) + " has no name");
}

std::string reason_text(const MoveReason& reason) {
  std::string text = move_end_name(reason.kind);
  if (!reason.detail.empty()) text += ": " + reason.detail;
  return text;
}

MoveReason parse_reason(const std::string& text) {
  for (MoveEnd k : kMoveEnds) {
    const std::string name = move_end_name(k);
    if (text == name) return {k, ""};
    if (text.size() > name.size() + 2 && text.compare(0, name.size() + 2, name + ": ") == 0)
      return {k, text.substr(name.size() + 2)};
  }
  throw std::invalid_argument("unknown move outcome reason '" + text + "' (expected one of " +
                              spellings(kMoveEnds, move_end_name) + ", then ': ' and a detail)");
}

}  // namespace mint::agent
