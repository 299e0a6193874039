#pragma once
// The virtual twin of a testbed, for `./mint check`: the same arena, scale,
// robots (ids, sizes, speed limits, start poses), obstacles and cycle, run on
// the embedded kinematic model in virtual time instead of on cameras and
// Roombas, so that an experiment can be tried before anyone touches the
// hardware. What it cannot promise: real timing, tracking and wheel slip.
#include "testbed/testbed_config.hpp"

namespace mint::ns2 {

// Throws std::invalid_argument when a robot has no start pose to begin from
// (a noded robot may leave it out): the twin cannot guess where it stands.
agent::TestbedConfig virtual_twin(agent::TestbedConfig testbed);

}  // namespace mint::ns2
