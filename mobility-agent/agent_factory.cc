#include "mobility-agent/agent_factory.hpp"

#include "mobility-agent/kinematic_testbed.hpp"
#include "mobility-agent/virtual_testbed.hpp"

namespace mint::agent {

std::unique_ptr<MobilityAgent> make_agent(const TestbedConfig& config) {
  if (config.agent != "embedded")
    throw TestbedError(config.file + ": agent '" + config.agent +
                       "': connecting to a remote mint-agent is not available in this build; use agent: embedded");
  // The kinematic model is the reference without cameras or drivers.
  if (config.pose_source == "ground-truth") return std::make_unique<KinematicTestbed>(config);
  return std::make_unique<VirtualTestbed>(config);
}

}  // namespace mint::agent
