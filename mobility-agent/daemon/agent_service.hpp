#pragma once
// The mint-agent request handler, transport-free: bytes of a
// mint.v1.AgentRequest in, bytes of a mint.v1.AgentReply out. Every request
// gets a reply; malformed, oversized, wrong-version or invalid requests get an
// error reply and a log line, and the agent is left as it was.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>

#include "mint.pb.h"
#include "mobility-agent/agent.hpp"
#include "testbed/testbed_config.hpp"

namespace mint::agent {

struct AgentServiceOptions {
  // Agent requests are a few hundred bytes; anything far larger is refused.
  size_t max_request_bytes = 64 * 1024;
};

class AgentService {
 public:
  using LogFn = std::function<void(const std::string&)>;

  // `agent` and `testbed` must outlive the service. `log` receives one line
  // per rejected request (default: std::cerr).
  AgentService(MobilityAgent& agent, const TestbedConfig& testbed, AgentServiceOptions options = {}, LogFn log = {});

  std::string handle(const void* data, size_t size);
  // The reply to a request that could not even be read as one frame.
  std::string reject(mint::v1::Error::Code code, const std::string& message);

 private:
  void dispatch(const mint::v1::AgentRequest& request, mint::v1::AgentReply& reply);

  MobilityAgent& agent_;
  const TestbedConfig& testbed_;
  AgentServiceOptions options_;
  LogFn log_;
  double now_s_ = 0.0;  // last time advanced to: lockstep time only moves forward
};

}  // namespace mint::agent
