#include "roomba/noded/noded_service.hpp"

#include <iostream>
#include <sstream>
#include <stdexcept>

#include "proto/wire_checks.hpp"
#include "roomba/noded/noded_protocol.hpp"

namespace mint::roomba::noded {
namespace {

using mint::v1::Error;
using zmqlink::Rejected;
using zmqlink::require_finite;

std::string seconds(double s) {
  std::ostringstream out;
  out.precision(3);
  out << std::fixed << s << " s";
  return out.str();
}

std::string serialize(const mint::v1::NodedReply& reply) {
  std::string bytes;
  reply.SerializeToString(&bytes);
  return bytes;
}

}  // namespace

// ---- NodedRobot --------------------------------------------------------------

std::unique_ptr<NodedRobot> NodedRobot::open_virtual(const VirtualRoombaConfig& robot, const DriverConfig& driver,
                                                     VirtualRobotLink::Medium medium) {
  std::unique_ptr<NodedRobot> r(new NodedRobot);
  r->protocol_ = driver.protocol;
  r->poll_period_s_ = driver.poll_period_s;
  r->virtual_clock_ = std::make_unique<VirtualClock>();
  // Over a pty the driver opens the slave like a serial device (real bytes).
  r->link_ = std::make_unique<VirtualRobotLink>(*r->virtual_clock_, robot, driver, medium);
  r->device_ = medium == VirtualRobotLink::Medium::Pty ? r->link_->slave_path() : std::string("(in-process link)");
  r->driver_ = &r->link_->driver();
  return r;
}

std::unique_ptr<NodedRobot> NodedRobot::open_serial_robot(const std::string& device, int baud,
                                                          const DriverConfig& driver) {
  std::unique_ptr<NodedRobot> r(new NodedRobot);
  r->protocol_ = driver.protocol;
  r->poll_period_s_ = driver.poll_period_s;
  r->device_ = device;
  r->baud_ = baud;
  r->wall_clock_ = std::make_unique<WallClock>();
  r->serial_driver_ = std::make_unique<Driver>(*r->wall_clock_, open_serial(device, baud), driver);
  r->driver_ = r->serial_driver_.get();
  r->watchdog_ = std::make_unique<DriverWatchdog>(*r->serial_driver_);
  return r;
}

NodedRobot::~NodedRobot() = default;

const Clock& NodedRobot::clock() const {
  if (virtual_clock_) return *virtual_clock_;
  return *wall_clock_;
}

void NodedRobot::advance_to(double t_s) {
  if (!link_) throw std::logic_error("advance_to: this noded's robot runs on the wall clock");
  link_->advance_to(t_s);
}

std::optional<Pose2> NodedRobot::true_pose() const {
  if (!link_) return std::nullopt;
  return link_->robot().true_pose();
}

double NodedRobot::poll_if_due() {
  if (link_) throw std::logic_error("poll_if_due: this noded's robot runs on virtual time");
  const double now = wall_clock_->now();
  if (driver_->link_lost() && now >= next_reopen_s_) {
    next_reopen_s_ = now + reopen_period_s;
    try {
      driver_->reconnect(open_serial(device_, baud_));
    } catch (const TransportError&) {  // not back yet
    }
  }
  if (now >= next_poll_s_) {
    driver_->poll();
    // A late poll does not make the next ones come faster.
    next_poll_s_ = std::max(next_poll_s_ + poll_period_s_, now);
  }
  return std::max(0.0, next_poll_s_ - wall_clock_->now());
}

// ---- NodedService ------------------------------------------------------------

NodedService::NodedService(NodedRobot& robot, NodedServiceOptions options, LogFn log)
    : robot_(robot), options_(options), log_(std::move(log)), last_request_s_(robot.now()) {
  if (!log_) log_ = [](const std::string& line) { std::cerr << "mint-noded: " << line << "\n"; };
}

std::string NodedService::reject(Error::Code code, const std::string& message) {
  log_("rejected request: " + message);
  mint::v1::NodedReply reply;
  reply.set_schema_version(kSchemaVersion);
  reply.mutable_error()->set_code(code);
  reply.mutable_error()->set_message(message);
  return serialize(reply);
}

std::string NodedService::handle(const void* data, std::size_t size) {
  if (size > options_.max_request_bytes)
    return reject(Error::OVERSIZED, "request of " + std::to_string(size) + " bytes exceeds the limit of " +
                                        std::to_string(options_.max_request_bytes) + " bytes");
  mint::v1::NodedRequest request;
  if (!request.ParseFromArray(data, static_cast<int>(size)))
    return reject(Error::MALFORMED, "bytes do not parse as a mint.v1.NodedRequest");
  if (request.schema_version() != kSchemaVersion)
    return reject(Error::UNSUPPORTED_VERSION, "schema version " + std::to_string(request.schema_version()) +
                                                  " (this noded speaks " + std::to_string(kSchemaVersion) + ")");
  // Only a request that parsed and speaks this schema is the agent's
  // (garbage, a stranger's bytes or a Hello probe renew nothing); off
  // loopback the ZAP allow-list has already admitted only the agent's key.
  if (request.body_case() != mint::v1::NodedRequest::kHello) {
    last_request_s_ = robot_.now();
    robot_.driver().renew_lease();
  }
  mint::v1::NodedReply reply;
  reply.set_schema_version(kSchemaVersion);
  reply.set_request_id(request.request_id());
  const auto refuse = [&](Error::Code code, const std::string& message, const char* verb) {
    reply.Clear();
    reply.set_schema_version(kSchemaVersion);
    reply.set_request_id(request.request_id());
    reply.mutable_error()->set_code(code);
    reply.mutable_error()->set_message(message);
    log_("request " + std::to_string(request.request_id()) + " " + verb + ": " + message);
  };
  try {
    dispatch(request, reply);
    // A Hello (a probe, perhaps from another connection) leaves the events
    // for the agent's control loop.
    fill_status(reply, request.body_case() != mint::v1::NodedRequest::kHello);
  } catch (const Rejected& r) {
    refuse(r.code, r.message, "refused");
  } catch (const std::invalid_argument& e) {  // the driver's own refusal (speed out of range, ...)
    refuse(Error::INVALID_ARGUMENT, e.what(), "refused");
  } catch (const std::exception& e) {
    refuse(Error::INTERNAL, e.what(), "failed");
  }
  return serialize(reply);
}

void NodedService::dispatch(const mint::v1::NodedRequest& request, mint::v1::NodedReply& reply) {
  Driver& driver = robot_.driver();
  using R = mint::v1::NodedRequest;
  switch (request.body_case()) {
    case R::kHello: {
      auto& hello = *reply.mutable_hello();
      hello.set_server_version(kServerVersion);
      hello.set_virtual_time(robot_.virtual_time());
      hello.set_protocol(to_string(robot_.protocol()));
      hello.set_device(robot_.device());
      return;
    }
    case R::kAdvance: {
      const double t = request.advance().t_s();
      require_finite(t, "advance.t_s");
      if (!robot_.virtual_time())
        throw Rejected{Error::INVALID_ARGUMENT, "advance: this noded drives a serial robot on the wall clock"};
      const double now = robot_.now();
      if (t < now - 1e-9)
        throw Rejected{Error::INVALID_ARGUMENT,
                       "advance to t = " + seconds(t) + " goes back in time (the noded is at " + seconds(now) + ")"};
      if (t - now > options_.max_advance_s)
        throw Rejected{Error::INVALID_ARGUMENT, "advance by " + seconds(t - now) + " exceeds the limit of " +
                                                    seconds(options_.max_advance_s) + " per request"};
      robot_.advance_to(t);
      return;
    }
    case R::kStatus:
      return;
    case R::kRotate:
    case R::kTranslate: {
      const bool rotate = request.body_case() == R::kRotate;
      const auto& step = rotate ? request.rotate() : request.translate();
      require_finite(step.amount(), rotate ? "rotate.amount" : "translate.amount");
      require_finite(step.speed_mm_s(), rotate ? "rotate.speed_mm_s" : "translate.speed_mm_s");
      reply.set_step_id(rotate ? driver.enqueue_rotate(step.amount(), step.speed_mm_s())
                               : driver.enqueue_translate(step.amount(), step.speed_mm_s()));
      return;
    }
    case R::kCommand:
      switch (request.command().kind()) {
        case mint::v1::NodedCommandRequest::CANCEL_ALL:
          driver.cancel_all();
          return;
        case mint::v1::NodedCommandRequest::STOP_NOW:
          driver.stop_now();
          return;
        case mint::v1::NodedCommandRequest::PAUSE:
          driver.pause();
          return;
        case mint::v1::NodedCommandRequest::RESUME:
          driver.resume();
          return;
        default:
          throw Rejected{Error::INVALID_ARGUMENT,
                         "command kind " + std::to_string(static_cast<int>(request.command().kind())) + " is unknown"};
      }
    case R::kSetSpeedLimit: {
      const double v = request.set_speed_limit().mm_s();
      require_finite(v, "set_speed_limit.mm_s");
      driver.set_speed_limit(v);
      return;
    }
    case R::kResetPose: {
      const auto& p = request.reset_pose();
      require_finite(p.x_in(), "reset_pose.x_in");
      require_finite(p.y_in(), "reset_pose.y_in");
      require_finite(p.theta_rad(), "reset_pose.theta_rad");
      driver.reset_pose(from_proto(p));
      return;
    }
    case R::BODY_NOT_SET:
      break;
  }
  throw Rejected{Error::MALFORMED, "request carries no body"};
}

void NodedService::fill_status(mint::v1::NodedReply& reply, bool with_events) {
  Driver& driver = robot_.driver();
  auto& status = *reply.mutable_status();
  status.set_t_s(robot_.now());
  status.set_state(to_proto(driver.state()));
  status.set_failure_reason(driver.failure_reason());
  to_proto(driver.pose(), *status.mutable_odometry());
  status.set_pending_steps(static_cast<uint32_t>(driver.pending_steps()));
  status.set_speed_limit_mm_s(driver.speed_limit());
  if (const auto battery = driver.battery()) {
    status.set_battery_charge_mah(battery->charge_mah);
    status.set_battery_capacity_mah(battery->capacity_mah);
  }
  if (with_events) {
    for (const StepEvent& e : driver.drain_events()) to_proto(e, *status.add_events());
    for (const DriverEvent& e : driver.drain_driver_events()) to_proto(e, *status.add_driver_events());
  }
  if (const auto truth = robot_.true_pose()) to_proto(*truth, *reply.mutable_renderer_truth()->mutable_true_pose());
}

bool NodedService::check_agent_silence() {
  if (robot_.virtual_time()) return false;
  const long stops = robot_.driver().counters().lease_stops;
  if (stops == lease_stops_seen_) return false;
  lease_stops_seen_ = stops;
  log_("agent silent for " + seconds(robot_.now() - last_request_s_) +
       " (no valid request renewed the command lease): robot stopped, its steps cancelled");
  return true;
}

}  // namespace mint::roomba::noded
