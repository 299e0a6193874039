#pragma once
// The virtual twin of a testbed, for `./mint check`: the same arena, scale,
// robots (ids, sizes, speed limits, start poses), obstacles and cycle, run
// embedded in virtual time on virtual Roombas with pose_source: model (the
// real drivers, controller and planner; the tracker's measured error model
// instead of cameras; the kinematic model when the file has no cameras), so
// that an experiment can be tried before anyone touches the hardware. What
// it cannot promise: real timing, the hardware's own tracking and wheel slip.
#include <string>

#include "testbed/testbed_config.hpp"

namespace mint::ns2 {

// Throws std::invalid_argument when a robot has no start pose to begin from
// (a noded robot may leave it out): the twin cannot guess where it stands.
// `why`, when given, gets the reason the twin falls back to the kinematic
// model ("" when it runs pose_source: model).
agent::TestbedConfig virtual_twin(agent::TestbedConfig testbed, std::string* why = nullptr);

}  // namespace mint::ns2
