#pragma once
// The testbed of the suites that need one robot and nothing else (the
// kinematic model, real-time mode): robot r0 at (20, 20) in, facing +x, on
// the default arena.
#include "testbed/testbed_config.hpp"

namespace mint::agent::testing {

inline TestbedConfig one_robot() {
  TestbedConfig tb;
  RobotConfig r;
  r.id = "r0";
  r.start = {20, 20, 0};
  tb.robots.push_back(r);
  return tb;
}

}  // namespace mint::agent::testing
