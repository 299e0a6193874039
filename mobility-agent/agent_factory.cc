#include "mobility-agent/agent_factory.hpp"

#include "mobility-agent/daemon/remote_agent.hpp"
#include "mobility-agent/kinematic_agent.hpp"
#include "mobility-agent/realtime_agent.hpp"
#include "mobility-agent/closed_loop_testbed.hpp"

namespace mint::agent {

std::unique_ptr<MobilityAgent> make_stepped_testbed(const TestbedConfig& config, TestbedTime time) {
  if (config.agent == AgentKind::Remote) {
    try {
      RemoteAgentOptions options;
      options.server_public_z85 = config.agent_public_z85;
      options.curve = config.client_keys;
      return std::make_unique<RemoteAgent>(config.agent_endpoint, options);
    } catch (const std::runtime_error& e) {
      throw TestbedError(config.file + ": " + e.what());
    }
  }
  // The kinematic model is the reference without cameras or drivers.
  if (config.pose_source == PoseSource::GroundTruth) return std::make_unique<KinematicAgent>(config);
  return std::make_unique<ClosedLoopTestbed>(config, ControllerConfig{}, time);
}

std::unique_ptr<MobilityAgent> make_agent(const TestbedConfig& config, TestbedTime time) {
  auto testbed = make_stepped_testbed(config, time);
  if (time == TestbedTime::Wall) return std::make_unique<RealTimeAgent>(std::move(testbed), config.cycle_s);
  return testbed;
}

}  // namespace mint::agent
