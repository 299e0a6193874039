#include "roomba/noded/noded_protocol.hpp"

#include <stdexcept>
#include <string>

namespace mint::roomba::noded {

using mint::v1::NodedDriverStatus;
using mint::v1::NodedStepEvent;

void to_proto(const Pose2& in, mint::v1::AgentPose& out) {
  out.set_x_in(in.x);
  out.set_y_in(in.y);
  out.set_theta_rad(in.theta);
}

Pose2 from_proto(const mint::v1::AgentPose& in) { return {in.x_in(), in.y_in(), in.theta_rad()}; }

NodedDriverStatus::State to_proto(DriverState s) {
  switch (s) {
    case DriverState::Starting:
      return NodedDriverStatus::STARTING;
    case DriverState::Idle:
      return NodedDriverStatus::IDLE;
    case DriverState::Moving:
      return NodedDriverStatus::MOVING;
    case DriverState::Paused:
      return NodedDriverStatus::PAUSED;
    case DriverState::Failed:
      return NodedDriverStatus::FAILED;
  }
  return NodedDriverStatus::STATE_UNSPECIFIED;
}

DriverState from_proto(NodedDriverStatus::State s) {
  switch (s) {
    case NodedDriverStatus::STARTING:
      return DriverState::Starting;
    case NodedDriverStatus::IDLE:
      return DriverState::Idle;
    case NodedDriverStatus::MOVING:
      return DriverState::Moving;
    case NodedDriverStatus::PAUSED:
      return DriverState::Paused;
    case NodedDriverStatus::FAILED:
      return DriverState::Failed;
    default:
      break;
  }
  throw std::invalid_argument("driver state " + std::to_string(static_cast<int>(s)) + " is not a known state");
}

void to_proto(const StepEvent& in, NodedStepEvent& out) {
  out.set_step_id(in.id);
  switch (in.kind) {
    case StepEvent::Kind::Started:
      out.set_kind(NodedStepEvent::STARTED);
      break;
    case StepEvent::Kind::Completed:
      out.set_kind(NodedStepEvent::COMPLETED);
      break;
    case StepEvent::Kind::Failed:
      out.set_kind(NodedStepEvent::FAILED);
      break;
    case StepEvent::Kind::Cancelled:
      out.set_kind(NodedStepEvent::CANCELLED);
      break;
  }
  out.set_t_s(in.t_s);
  out.set_residual(in.residual);
  out.set_lateral_in(in.lateral_in);
  to_proto(in.pose, *out.mutable_pose());
  out.set_reason(in.reason);
}

StepEvent from_proto(const NodedStepEvent& in) {
  StepEvent e;
  e.id = in.step_id();
  switch (in.kind()) {
    case NodedStepEvent::STARTED:
      e.kind = StepEvent::Kind::Started;
      break;
    case NodedStepEvent::COMPLETED:
      e.kind = StepEvent::Kind::Completed;
      break;
    case NodedStepEvent::FAILED:
      e.kind = StepEvent::Kind::Failed;
      break;
    case NodedStepEvent::CANCELLED:
      e.kind = StepEvent::Kind::Cancelled;
      break;
    default:
      throw std::invalid_argument("step event kind " + std::to_string(static_cast<int>(in.kind())) +
                                  " is not a known kind");
  }
  e.t_s = in.t_s();
  e.residual = in.residual();
  e.lateral_in = in.lateral_in();
  e.pose = from_proto(in.pose());
  e.reason = in.reason();
  return e;
}

void to_proto(const DriverEvent& in, mint::v1::NodedDriverEvent& out) {
  using P = mint::v1::NodedDriverEvent;
  switch (in.kind) {
    case DriverEvent::Kind::WatchdogStop:
      out.set_kind(P::WATCHDOG_STOP);
      break;
    case DriverEvent::Kind::LinkLost:
      out.set_kind(P::LINK_LOST);
      break;
    case DriverEvent::Kind::LinkRestored:
      out.set_kind(P::LINK_RESTORED);
      break;
  }
  out.set_t_s(in.t_s);
  out.set_detail(in.detail);
}

DriverEvent from_proto(const mint::v1::NodedDriverEvent& in) {
  using P = mint::v1::NodedDriverEvent;
  DriverEvent e;
  switch (in.kind()) {
    case P::WATCHDOG_STOP:
      e.kind = DriverEvent::Kind::WatchdogStop;
      break;
    case P::LINK_LOST:
      e.kind = DriverEvent::Kind::LinkLost;
      break;
    case P::LINK_RESTORED:
      e.kind = DriverEvent::Kind::LinkRestored;
      break;
    default:
      throw std::invalid_argument("driver event kind " + std::to_string(static_cast<int>(in.kind())) +
                                  " is not a known kind");
  }
  e.t_s = in.t_s();
  e.detail = in.detail();
  return e;
}

}  // namespace mint::roomba::noded
