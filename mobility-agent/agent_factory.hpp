#pragma once
// The one place that decides which MobilityAgent a testbed file gets.
#include <memory>

#include "mobility-agent/agent.hpp"
#include "testbed/testbed_config.hpp"

namespace mint::agent {

// The testbed itself, advanced by its caller: a running mint-agent
// (RemoteAgent) when the file names one, else the kinematic model
// (pose_source: ground-truth) or the closed-loop testbed on `time`'s clock.
// Throws TestbedError when the testbed asks for something this build cannot
// provide (naming what and why).
std::unique_ptr<MobilityAgent> make_stepped_testbed(const TestbedConfig& config,
                                                    TestbedTime time = TestbedTime::Virtual);

// What a simulation gets: in virtual time the testbed, in lockstep; in
// real time the testbed run on its own thread on the wall clock
// (RealTimeAgent).
std::unique_ptr<MobilityAgent> make_agent(const TestbedConfig& config, TestbedTime time = TestbedTime::Virtual);

}  // namespace mint::agent
