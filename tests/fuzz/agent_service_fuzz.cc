// mint-agent's request handler (bytes of a mint.v1.AgentRequest in, an
// AgentReply out) around the agent make_agent() picks for a two-robot
// testbed on ground truth. Input: requests, each [length lo][length hi]
// [bytes], handled in turn by one fresh agent.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "fuzz_support.hpp"
#include "mint.pb.h"
#include "mobility-agent/agent_factory.hpp"
#include "mobility-agent/daemon/agent_service.hpp"

using namespace mint;
using namespace mint::agent;

namespace {
TestbedConfig two_robots() {
  TestbedConfig tb;
  tb.file = "fuzz.yaml";
  tb.pose_source = "ground-truth";
  RobotConfig r0;
  r0.id = "r0";
  r0.start = {20, 20, 0};
  RobotConfig r1;
  r1.id = "r1";
  r1.start = {100, 80, 1.0};
  tb.robots = {r0, r1};
  return tb;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::Input in(data, size);
  const TestbedConfig testbed = two_robots();
  std::unique_ptr<MobilityAgent> agent = make_agent(testbed);
  AgentService service(*agent, testbed, {}, [](const std::string&) {});
  for (int i = 0; i < 8 && !in.empty(); ++i) {
    const std::size_t len = in.byte() | (in.byte() << 8);
    const std::uint8_t* req = nullptr;
    const std::size_t n = in.take(len, req);
    const std::string reply = service.handle(req, n);
    v1::AgentReply parsed;
    if (!parsed.ParseFromString(reply)) __builtin_trap();
  }
  return 0;
}
