#include "mobility-agent/daemon/remote_agent.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <zmq.hpp>

#include "mobility-agent/daemon/agent_protocol.hpp"

namespace mint::agent {

RemoteAgent::RemoteAgent(std::string endpoint, RemoteAgentOptions options)
    : endpoint_(std::move(endpoint)), options_(std::move(options)), context_(std::make_unique<zmq::context_t>(1)) {
  try {
    requester_ =
        std::make_unique<zmqlink::Requester>(*context_, endpoint_,
                                             zmqlink::RequesterOptions{options_.timeout_ms, options_.server_public_z85,
                                                                       options_.curve, options_.max_reply_bytes});
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("mint-agent ") + e.what());
  }
  mint::v1::AgentRequest request;
  request.mutable_hello();
  const auto reply = call(request, mint::v1::AgentReply::kHello);
  const auto& hello = reply.hello();
  info_.server_version = hello.server_version();
  try {
    info_.pose_source = parse_pose_origin(hello.pose_source());
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(std::string("mint-agent's hello: ") + e.what());
  }
  info_.testbed_file = hello.testbed_file();
  info_.robots.assign(hello.robots().begin(), hello.robots().end());
  info_.cycle_s = hello.cycle_s();
}

RemoteAgent::~RemoteAgent() = default;

mint::v1::AgentReply RemoteAgent::call(mint::v1::AgentRequest& request, mint::v1::AgentReply::BodyCase expected) const {
  request.set_schema_version(wire::kSchemaVersion);
  request.set_request_id(next_request_id_++);
  std::string bytes, problem;
  request.SerializeToString(&bytes);
  const auto fail = [&](const std::string& why) { return std::runtime_error("mint-agent " + endpoint_ + ": " + why); };
  const std::optional<std::string> answer = requester_->round_trip(bytes, problem);
  if (!answer) throw fail(problem + " (is the agent running?)");
  mint::v1::AgentReply reply;
  if (!reply.ParseFromString(*answer)) throw fail("reply is not a mint.v1.AgentReply");
  if (reply.schema_version() != wire::kSchemaVersion)
    throw fail("reply speaks schema version " + std::to_string(reply.schema_version()) + ", this client " +
               std::to_string(wire::kSchemaVersion));
  if (reply.request_id() != request.request_id()) throw fail("reply to another request");
  if (reply.has_error() && reply.error().code() != mint::v1::Error::OK) {
    if (reply.error().code() == mint::v1::Error::INVALID_ARGUMENT) throw std::invalid_argument(reply.error().message());
    throw fail(reply.error().message());
  }
  if (reply.body_case() != expected) throw fail("reply does not answer the request sent");
  return reply;
}

void RemoteAgent::submit(const MoveRequest& move) {
  mint::v1::AgentRequest request;
  wire::to_proto(move, *request.mutable_submit());
  call(request, mint::v1::AgentReply::kSubmit);
}

bool RemoteAgent::stop_call(mint::v1::AgentStopRequest::Action action, const std::string& source) const {
  mint::v1::AgentRequest request;
  request.mutable_stop()->set_action(action);
  request.mutable_stop()->set_source(source);
  return call(request, mint::v1::AgentReply::kStop).stop().stopped();
}

void RemoteAgent::operator_stop(const std::string& source) { stop_call(mint::v1::AgentStopRequest::STOP, source); }

void RemoteAgent::operator_resume(const std::string& source) { stop_call(mint::v1::AgentStopRequest::RESUME, source); }

bool RemoteAgent::operator_stopped() const { return stop_call(mint::v1::AgentStopRequest::QUERY, ""); }

StepReport RemoteAgent::advance_to(double t_s) {
  StepReport report;
  do {  // the daemon takes at most kMaxAdvancePerRequestS per request
    const double step_to = std::isfinite(t_s) ? std::min(t_s, advanced_to_s_ + wire::kMaxAdvancePerRequestS) : t_s;
    mint::v1::AgentRequest request;
    request.mutable_advance()->set_t_s(step_to);
    const StepReport step = wire::from_proto(call(request, mint::v1::AgentReply::kStep).step());
    advanced_to_s_ = std::max(advanced_to_s_, step_to);
    append(report, step);
  } while (advanced_to_s_ < t_s);
  return report;
}

std::optional<PoseReport> RemoteAgent::last_pose(const std::string& robot) const {
  mint::v1::AgentRequest request;
  request.mutable_last_pose()->set_robot(robot);
  const auto reply = call(request, mint::v1::AgentReply::kLastPose);
  if (!reply.last_pose().has_pose()) return std::nullopt;
  return wire::from_proto(reply.last_pose().pose());
}

bool RemoteAgent::busy() const {
  mint::v1::AgentRequest request;
  request.mutable_busy();
  return call(request, mint::v1::AgentReply::kBusy).busy().busy();
}

}  // namespace mint::agent
