#include "mobility-agent/agent_factory.hpp"

#include "mobility-agent/kinematic_testbed.hpp"

namespace mint::agent {

std::unique_ptr<MobilityAgent> make_agent(const TestbedConfig& config) {
  if (config.agent != "embedded")
    throw TestbedError(config.file + ": agent '" + config.agent +
                       "': connecting to a remote mint-agent is not available in this build; use agent: embedded");
  for (const auto& robot : config.robots)
    if (robot.link != "virtual")
      throw TestbedError(config.file + ":" + std::to_string(robot.line) + ": robot " + robot.id + " link '" +
                         robot.link + "': real serial robots need the Roomba driver, not available in this build");
  if (config.pose_source != "ground-truth")
    throw TestbedError(config.file + ": pose_source '" + config.pose_source + "' is not available in this build");
  return std::make_unique<KinematicTestbed>(config);
}

}  // namespace mint::agent
