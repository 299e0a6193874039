#include "roomba/noded/noded_client.hpp"

#include <cmath>
#include <stdexcept>

#include "roomba/noded/noded_protocol.hpp"

namespace mint::roomba {

using mint::v1::Error;
using mint::v1::NodedCommandRequest;
using mint::v1::NodedReply;
using mint::v1::NodedRequest;

NodedClient::NodedClient(std::string endpoint, NodedClientOptions options)
    : endpoint_(std::move(endpoint)), options_(std::move(options)), context_(std::make_unique<zmq::context_t>(1)) {
  if (!(options_.timeout_ms > 0)) throw std::invalid_argument("noded " + endpoint_ + ": timeout must be > 0 ms");
  try {
    requester_ =
        std::make_unique<zmqlink::Requester>(*context_, endpoint_,
                                             zmqlink::RequesterOptions{options_.timeout_ms, options_.server_public_z85,
                                                                       options_.curve, options_.max_reply_bytes});
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("noded ") + e.what());
  }
  NodedRequest request;
  request.mutable_hello();
  stamp(request);
  std::string problem;
  const auto reply = exchange(request, problem);
  if (!reply) throw std::runtime_error(problem);
  if (reply->has_error() && reply->error().code() != Error::OK)
    throw std::runtime_error("driver process " + endpoint_ + ": " + reply->error().message());
  if (!reply->has_hello() || !reply->has_status())
    throw std::runtime_error("driver process " + endpoint_ + ": its Hello reply lacks the hello or the status");
  const auto& hello = reply->hello();
  virtual_time_ = hello.virtual_time();
  device_ = hello.device();
  try {
    protocol_ = parse_protocol(hello.protocol());
    apply(*reply);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error("driver process " + endpoint_ + ": " + e.what());
  }
}

NodedClient::~NodedClient() = default;

void NodedClient::stamp(NodedRequest& request) {
  request.set_schema_version(noded::kSchemaVersion);
  request.set_request_id(next_request_id_++);
}

std::optional<NodedReply> NodedClient::exchange(const NodedRequest& request, std::string& problem) {
  std::string bytes, why;
  request.SerializeToString(&bytes);
  const std::optional<std::string> answer = requester_->round_trip(bytes, why);
  if (!answer) {
    problem = "driver process " + endpoint_ + " not answering (" + why + ")";
    return std::nullopt;
  }
  const auto fail = [&](const std::string& message) -> std::optional<NodedReply> {
    problem = message;
    return std::nullopt;
  };
  NodedReply reply;
  if (!reply.ParseFromString(*answer))
    return fail("driver process " + endpoint_ + ": reply is not a mint.v1.NodedReply");
  if (reply.schema_version() != noded::kSchemaVersion)
    return fail("driver process " + endpoint_ + " speaks schema version " + std::to_string(reply.schema_version()) +
                ", this agent " + std::to_string(noded::kSchemaVersion));
  const bool error = reply.has_error() && reply.error().code() != Error::OK;
  if (!error && reply.request_id() != request.request_id())
    return fail("driver process " + endpoint_ + ": reply to another request");
  return reply;
}

bool NodedClient::try_rejoin() {
  // Virtual time cannot resume: the noded's clock and robot are gone.
  if (virtual_time_ || std::chrono::steady_clock::now() < next_rejoin_) return false;
  next_rejoin_ = std::chrono::steady_clock::now() + std::chrono::milliseconds(static_cast<int>(retry_lost_s * 1000));
  NodedRequest hello;
  hello.mutable_hello();
  stamp(hello);
  std::string problem;
  const auto reply = exchange(hello, problem);
  if (!reply || (reply->has_error() && reply->error().code() != Error::OK) || !reply->has_status()) return false;
  try {
    apply(*reply);
  } catch (const std::invalid_argument&) {
    return false;
  }
  lost_ = false;
  driver_events_.push_back(
      {DriverEvent::Kind::LinkRestored, status_.t_s, "driver process " + endpoint_ + " answers again"});
  return true;
}

std::optional<NodedReply> NodedClient::call(NodedRequest& request) {
  if (lost_ && !try_rejoin()) return std::nullopt;
  stamp(request);
  std::string problem;
  auto reply = exchange(request, problem);
  if (!reply) {
    lose(problem);
    return std::nullopt;
  }
  if (reply->has_error() && reply->error().code() != Error::OK) {
    if (reply->error().code() == Error::INVALID_ARGUMENT) throw std::invalid_argument(reply->error().message());
    lose("driver process " + endpoint_ + ": " + reply->error().message());
    return std::nullopt;
  }
  try {
    apply(*reply);
  } catch (const std::invalid_argument& e) {
    lose("driver process " + endpoint_ + ": " + e.what());
    return std::nullopt;
  }
  return reply;
}

void NodedClient::apply(const NodedReply& reply) {
  if (!reply.has_status()) throw std::invalid_argument("reply carries no driver status");
  const auto& s = reply.status();
  Status next;
  next.t_s = s.t_s();
  next.state = noded::from_proto(s.state());
  next.failure_reason = s.failure_reason();
  next.pose = noded::from_proto(s.odometry());
  next.pending_steps = s.pending_steps();
  next.speed_limit_mm_s = s.speed_limit_mm_s();
  if (s.battery_capacity_mah() > 0) {
    if (!std::isfinite(s.battery_capacity_mah()) || !std::isfinite(s.battery_charge_mah()) ||
        s.battery_charge_mah() < 0)
      throw std::invalid_argument("driver status carries a battery charge that is not a number of mAh");
    next.battery = BatteryLevel{s.battery_charge_mah(), s.battery_capacity_mah()};
  }
  std::vector<StepEvent> events;
  for (const auto& e : s.events()) events.push_back(noded::from_proto(e));
  std::vector<DriverEvent> driver_events;
  for (const auto& e : s.driver_events()) driver_events.push_back(noded::from_proto(e));
  status_ = next;
  events_.insert(events_.end(), events.begin(), events.end());
  driver_events_.insert(driver_events_.end(), driver_events.begin(), driver_events.end());
  if (reply.has_renderer_truth()) truth_ = noded::from_proto(reply.renderer_truth().true_pose());
}

void NodedClient::lose(const std::string& why) {
  if (!lost_) driver_events_.push_back({DriverEvent::Kind::LinkLost, status_.t_s, why});
  lost_ = true;
  next_rejoin_ = std::chrono::steady_clock::now() + std::chrono::milliseconds(static_cast<int>(retry_lost_s * 1000));
  status_.state = DriverState::Failed;
  status_.failure_reason = why;
  status_.pending_steps = 0;
}

StepId NodedClient::enqueue(bool rotate, double amount, double speed_mm_s) {
  NodedRequest request;
  auto& step = rotate ? *request.mutable_rotate() : *request.mutable_translate();
  step.set_amount(amount);
  step.set_speed_mm_s(speed_mm_s);
  const auto reply = call(request);
  return reply ? reply->step_id() : 0;
}

StepId NodedClient::enqueue_rotate(double radians, double speed_mm_s) { return enqueue(true, radians, speed_mm_s); }
StepId NodedClient::enqueue_translate(double inches, double speed_mm_s) { return enqueue(false, inches, speed_mm_s); }

void NodedClient::command(NodedCommandRequest::Kind kind) {
  NodedRequest request;
  request.mutable_command()->set_kind(kind);
  call(request);
}

void NodedClient::cancel_all() { command(NodedCommandRequest::CANCEL_ALL); }
void NodedClient::stop_now() { command(NodedCommandRequest::STOP_NOW); }
void NodedClient::pause() { command(NodedCommandRequest::PAUSE); }
void NodedClient::resume() { command(NodedCommandRequest::RESUME); }

void NodedClient::set_speed_limit(double mm_s) {
  NodedRequest request;
  request.mutable_set_speed_limit()->set_mm_s(mm_s);
  call(request);
}

void NodedClient::reset_pose(const Pose2& p) {
  NodedRequest request;
  noded::to_proto(p, *request.mutable_reset_pose());
  call(request);
}

void NodedClient::advance_to(double t_s) {
  NodedRequest request;
  request.mutable_advance()->set_t_s(t_s);
  call(request);
}

void NodedClient::refresh() {
  NodedRequest request;
  request.mutable_status();
  call(request);
}

std::vector<StepEvent> NodedClient::drain_events() {
  std::vector<StepEvent> out;
  out.swap(events_);
  return out;
}

std::vector<DriverEvent> NodedClient::drain_driver_events() {
  std::vector<DriverEvent> out;
  out.swap(driver_events_);
  return out;
}

}  // namespace mint::roomba
