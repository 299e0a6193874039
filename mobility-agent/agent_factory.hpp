#pragma once
// The one place that decides which MobilityAgent a testbed file gets.
#include <memory>

#include "mobility-agent/agent.hpp"
#include "mobility-agent/testbed_config.hpp"

namespace mint::agent {

// Throws TestbedError when the testbed asks for something this build cannot
// provide (naming what and why).
std::unique_ptr<MobilityAgent> make_agent(const TestbedConfig& config);

}  // namespace mint::agent
