#include "mobility-agent/daemon/agent_server.hpp"

namespace mint::agent {

AgentServer::AgentServer(AgentService& service, AgentServerOptions options, zmq::context_t* context)
    : service_(service),
      replier_(options.endpoint, options.curve, options.hard_max_message_bytes, context, " (give --curve-keys DIR)",
               options.allowed_clients) {}

bool AgentServer::serve_one(int timeout_ms) {
  return replier_.serve_one(timeout_ms, [this](const void* data, size_t size, bool multipart) {
    return multipart ? service_.reject(mint::v1::Error::MALFORMED, "multipart message: expected one AgentRequest frame")
                     : service_.handle(data, size);
  });
}

void AgentServer::serve(const std::atomic<bool>& stop) {
  while (!stop.load()) serve_one(100);
}

}  // namespace mint::agent
