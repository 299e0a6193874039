#include "mobility-agent/daemon/remote_agent.hpp"

#include <cerrno>
#include <chrono>
#include <stdexcept>

#include <zmq.hpp>

#include "mobility-agent/daemon/agent_protocol.hpp"

namespace mint::agent {

RemoteAgent::RemoteAgent(std::string endpoint, RemoteAgentOptions options)
    : endpoint_(std::move(endpoint)), options_(std::move(options)), context_(std::make_unique<zmq::context_t>(1)) {
  if (!options_.server_public_z85.empty()) {
    if (options_.server_public_z85.size() != 40)
      throw std::invalid_argument("mint-agent " + endpoint_ + ": server key is not a 40-character Z85 key");
    if (!options_.curve) options_.curve = zmqlink::generate_curve_keypair();
  }
  mint::v1::AgentRequest request;
  request.mutable_hello();
  const auto reply = call(request, mint::v1::AgentReply::kHello);
  const auto& hello = reply.hello();
  info_.server_version = hello.server_version();
  info_.pose_source = hello.pose_source();
  info_.testbed_file = hello.testbed_file();
  info_.robots.assign(hello.robots().begin(), hello.robots().end());
  info_.cycle_s = hello.cycle_s();
}

RemoteAgent::~RemoteAgent() = default;

void RemoteAgent::connect() const {
  auto s = std::make_unique<zmq::socket_t>(*context_, zmq::socket_type::req);
  s->set(zmq::sockopt::linger, 0);
  s->set(zmq::sockopt::maxmsgsize, options_.max_reply_bytes);
  if (!options_.server_public_z85.empty()) {
    zmqlink::apply_client_curve(*s, options_.server_public_z85, *options_.curve);
  }
  try {
    s->connect(endpoint_);
  } catch (const zmq::error_t& e) {
    throw std::runtime_error("mint-agent " + endpoint_ + ": cannot connect: " + e.what());
  }
  socket_ = std::move(s);
}

mint::v1::AgentReply RemoteAgent::call(mint::v1::AgentRequest& request,
                                       mint::v1::AgentReply::BodyCase expected) const {
  if (!socket_) connect();
  request.set_schema_version(wire::kSchemaVersion);
  request.set_request_id(next_request_id_++);
  std::string bytes;
  request.SerializeToString(&bytes);
  const auto fail = [&](const std::string& why) -> std::runtime_error {
    socket_.reset();  // never reuse a REQ socket that is out of step
    return std::runtime_error("mint-agent " + endpoint_ + ": " + why);
  };
  if (!socket_->send(zmq::buffer(bytes), zmq::send_flags::dontwait))
    throw fail("not connected (is the agent running?)");

  using Clock = std::chrono::steady_clock;
  const auto deadline = Clock::now() + std::chrono::milliseconds(options_.timeout_ms);
  zmq::message_t message;
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
    if (left.count() <= 0)
      throw fail("no reply within " + std::to_string(options_.timeout_ms) + " ms (is the agent running?)");
    zmq::pollitem_t item{static_cast<void*>(*socket_), 0, ZMQ_POLLIN, 0};
    try {
      zmq::poll(&item, 1, left);
    } catch (const zmq::error_t& e) {
      if (e.num() == EINTR) continue;
      throw fail(std::string("poll failed: ") + e.what());
    }
    if (!(item.revents & ZMQ_POLLIN)) continue;
    if (!socket_->recv(message, zmq::recv_flags::dontwait)) continue;
    break;
  }
  mint::v1::AgentReply reply;
  if (!reply.ParseFromArray(message.data(), static_cast<int>(message.size())))
    throw fail("reply is not a mint.v1.AgentReply");
  if (reply.schema_version() != wire::kSchemaVersion)
    throw fail("reply speaks schema version " + std::to_string(reply.schema_version()) + ", this client " +
               std::to_string(wire::kSchemaVersion));
  if (reply.request_id() != request.request_id()) throw fail("reply to another request");
  if (reply.has_error() && reply.error().code() != mint::v1::Error::OK) {
    if (reply.error().code() == mint::v1::Error::INVALID_ARGUMENT)
      throw std::invalid_argument(reply.error().message());
    throw std::runtime_error("mint-agent " + endpoint_ + ": " + reply.error().message());
  }
  if (reply.body_case() != expected) throw fail("reply does not answer the request sent");
  return reply;
}

void RemoteAgent::submit(const MoveRequest& move) {
  mint::v1::AgentRequest request;
  wire::to_proto(move, *request.mutable_submit());
  call(request, mint::v1::AgentReply::kSubmit);
}

StepReport RemoteAgent::advance_to(double t_s) {
  mint::v1::AgentRequest request;
  request.mutable_advance()->set_t_s(t_s);
  const auto reply = call(request, mint::v1::AgentReply::kStep);
  return wire::from_proto(reply.step());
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
