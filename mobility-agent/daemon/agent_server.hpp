#pragma once
// The mint-agent's ZeroMQ REP endpoint around an AgentService. Security as
// the camera server's (tracker/server/zmq_transport.hpp, whose key helpers
// it uses): loopback (tcp://127.x, localhost, [::1], ipc://, inproc://)
// without keys; any other address only with CURVE keys.
#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <zmq.hpp>

#include "mobility-agent/daemon/agent_service.hpp"
#include "mint/zmq_link.hpp"

namespace mint::agent {

struct AgentServerOptions {
  std::string endpoint = "tcp://127.0.0.1:5570";
  std::optional<zmqlink::CurveKeyPair> curve;  // required for a non-loopback endpoint
  // Transport cap: ZeroMQ drops larger messages (and the peer) outright.
  // Requests between the service's limit and this get an OVERSIZED reply.
  int64_t hard_max_message_bytes = 1024 * 1024;
  std::vector<std::string> allowed_clients = {};  // CURVE: serve only these client keys (Z85; empty: any)
};

class AgentServer {
 public:
  // Binds. Throws std::runtime_error for a non-loopback endpoint without
  // CURVE keys, or when the bind fails (naming the endpoint).
  AgentServer(AgentService& service, AgentServerOptions options, zmq::context_t* context = nullptr);
  // The bound endpoint (with the real port when bound to port '*').
  const std::string& endpoint() const { return replier_.endpoint(); }
  // Answers at most one request, waiting up to timeout_ms for it.
  bool serve_one(int timeout_ms);
  // Serves until `stop` becomes true (checked every 100 ms).
  void serve(const std::atomic<bool>& stop);

 private:
  AgentService& service_;
  zmqlink::ZmqReplier replier_;
};

}  // namespace mint::agent
