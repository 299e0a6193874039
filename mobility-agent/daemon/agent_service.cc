#include "mobility-agent/daemon/agent_service.hpp"

#include <iostream>
#include <stdexcept>

#include "proto/wire_checks.hpp"
#include "mobility-agent/daemon/agent_protocol.hpp"

namespace mint::agent {
namespace {

using mint::v1::Error;
using zmqlink::Rejected;
using zmqlink::require_finite;

std::string serialize(const mint::v1::AgentReply& reply) {
  std::string bytes;
  reply.SerializeToString(&bytes);
  return bytes;
}

}  // namespace

AgentService::AgentService(MobilityAgent& agent, const TestbedConfig& testbed, AgentServiceOptions options, LogFn log)
    : agent_(agent), testbed_(testbed), options_(options), log_(std::move(log)) {
  if (!log_) log_ = [](const std::string& line) { std::cerr << "mint-agent: " << line << "\n"; };
}

std::string AgentService::reject(Error::Code code, const std::string& message) {
  log_("rejected request: " + message);
  mint::v1::AgentReply reply;
  reply.set_schema_version(wire::kSchemaVersion);
  reply.mutable_error()->set_code(code);
  reply.mutable_error()->set_message(message);
  return serialize(reply);
}

std::string AgentService::handle(const void* data, size_t size) {
  if (size > options_.max_request_bytes)
    return reject(Error::OVERSIZED, "request of " + std::to_string(size) + " bytes exceeds the limit of " +
                                        std::to_string(options_.max_request_bytes) + " bytes");
  mint::v1::AgentRequest request;
  if (!request.ParseFromArray(data, static_cast<int>(size)))
    return reject(Error::MALFORMED, "bytes do not parse as a mint.v1.AgentRequest");
  if (request.schema_version() != wire::kSchemaVersion)
    return reject(Error::UNSUPPORTED_VERSION, "schema version " + std::to_string(request.schema_version()) +
                                                  " (this agent speaks " + std::to_string(wire::kSchemaVersion) + ")");
  mint::v1::AgentReply reply;
  reply.set_schema_version(wire::kSchemaVersion);
  reply.set_request_id(request.request_id());
  try {
    dispatch(request, reply);
  } catch (const Rejected& r) {
    reply.clear_body();
    reply.mutable_error()->set_code(r.code);
    reply.mutable_error()->set_message(r.message);
    log_("request " + std::to_string(request.request_id()) + " refused: " + r.message);
  } catch (const std::invalid_argument& e) {
    // The agent's own refusal (unknown robot, unreachable target, ...).
    reply.clear_body();
    reply.mutable_error()->set_code(Error::INVALID_ARGUMENT);
    reply.mutable_error()->set_message(e.what());
    log_("request " + std::to_string(request.request_id()) + " refused: " + e.what());
  } catch (const std::exception& e) {
    reply.clear_body();
    reply.mutable_error()->set_code(Error::INTERNAL);
    reply.mutable_error()->set_message(e.what());
    log_("request " + std::to_string(request.request_id()) + " failed: " + e.what());
  }
  return serialize(reply);
}

void AgentService::dispatch(const mint::v1::AgentRequest& request, mint::v1::AgentReply& reply) {
  switch (request.body_case()) {
    case mint::v1::AgentRequest::kHello: {
      auto& hello = *reply.mutable_hello();
      hello.set_server_version(wire::kServerVersion);
      hello.set_pose_source(pose_origin_name(agent_.pose_source()));
      hello.set_testbed_file(testbed_.file);
      hello.set_arena_width_in(testbed_.width_in);
      hello.set_arena_height_in(testbed_.height_in);
      hello.set_cycle_s(testbed_.cycle_s);
      for (const auto& r : testbed_.robots) hello.add_robots(r.id);
      return;
    }
    case mint::v1::AgentRequest::kSubmit: {
      const auto& s = request.submit();
      require_finite(s.target_x_in(), "submit.target_x_in");
      require_finite(s.target_y_in(), "submit.target_y_in");
      require_finite(s.speed_mm_s(), "submit.speed_mm_s");
      require_finite(s.issued_at_s(), "submit.issued_at_s");
      agent_.submit(wire::from_proto(s));
      reply.mutable_submit();
      return;
    }
    case mint::v1::AgentRequest::kAdvance: {
      const double t = request.advance().t_s();
      require_finite(t, "advance.t_s");
      if (t < now_s_)
        throw Rejected{Error::INVALID_ARGUMENT, "advance to t = " + std::to_string(t) +
                                                    " s goes back in time (agent is at " + std::to_string(now_s_) +
                                                    " s)"};
      if (t - now_s_ > wire::kMaxAdvancePerRequestS)
        throw Rejected{Error::INVALID_ARGUMENT, "advance to t = " + std::to_string(t) + " s is more than " +
                                                    std::to_string(static_cast<int>(wire::kMaxAdvancePerRequestS)) +
                                                    " s ahead of the agent (at " + std::to_string(now_s_) +
                                                    " s): advance in steps"};
      const StepReport step = agent_.advance_to(t);
      now_s_ = t;
      wire::to_proto(step, *reply.mutable_step());
      return;
    }
    case mint::v1::AgentRequest::kLastPose: {
      // An unknown robot has no pose, exactly as with the embedded agent.
      const auto& robot = request.last_pose().robot();
      auto& out = *reply.mutable_last_pose();
      if (const auto pose = agent_.last_pose(robot)) wire::to_proto(*pose, *out.mutable_pose());
      return;
    }
    case mint::v1::AgentRequest::kBusy:
      reply.mutable_busy()->set_busy(agent_.busy());
      return;
    case mint::v1::AgentRequest::kStop: {
      const auto& stop = request.stop();
      const std::string source = stop.source().empty() ? "a remote client" : stop.source();
      switch (stop.action()) {
        case mint::v1::AgentStopRequest::STOP:
          agent_.operator_stop(source);
          log_("operator stop by " + source);
          break;
        case mint::v1::AgentStopRequest::RESUME:
          agent_.operator_resume(source);
          log_("operator resume by " + source);
          break;
        case mint::v1::AgentStopRequest::QUERY:
          break;
        default:
          throw Rejected{Error::MALFORMED, "stop request without an action (STOP, RESUME or QUERY)"};
      }
      reply.mutable_stop()->set_stopped(agent_.operator_stopped());
      return;
    }
    case mint::v1::AgentRequest::BODY_NOT_SET:
      break;
  }
  throw Rejected{Error::MALFORMED, "request has no body (or one this agent does not know)"};
}

}  // namespace mint::agent
