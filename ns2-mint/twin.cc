#include "ns2-mint/twin.hpp"

#include <stdexcept>

namespace mint::ns2 {

agent::TestbedConfig virtual_twin(agent::TestbedConfig testbed) {
  for (auto& robot : testbed.robots) {
    if (!robot.noded.empty() && !robot.start_given)
      throw std::invalid_argument("robot " + robot.id + " has no start pose in " + testbed.file +
                                  ": its noded knows where it stands, the virtual twin does not (add start: [x, y, "
                                  "heading])");
    robot.link = "virtual";
    robot.noded.clear();
    robot.noded_public_key_file.clear();
    robot.noded_public_z85.clear();
    robot.radio.reset();  // the twin's nodes stay on ns-2's simulated channel
  }
  for (auto& camera : testbed.cameras) {
    camera.source = "virtual";
    camera.server.clear();
    camera.server_public_key_file.clear();
    camera.server_public_z85.clear();
  }
  testbed.agent = "embedded";
  testbed.agent_public_key_file.clear();
  testbed.agent_public_z85.clear();
  // The kinematic model: the fastest honest fidelity, and labelled as such
  // in every pose record.
  testbed.pose_source = "ground-truth";
  return testbed;
}

}  // namespace mint::ns2
