#include "ns2-mint/twin.hpp"

#include <fstream>
#include <stdexcept>

namespace mint::ns2 {

namespace {

// Why the tracker's views cannot be modelled on this testbed ("" if they can):
// the error model needs each camera's footprint, which a real camera has
// only from its calibration file.
std::string unmodelled_views(const agent::TestbedConfig& testbed) {
  if (testbed.cameras.empty()) return "the testbed file has no cameras to model the tracker over";
  for (const auto& camera : testbed.cameras) {
    if (camera.calibration_file.empty()) continue;
    std::ifstream probe(camera.calibration_file);
    if (!probe)
      return "camera " + camera.id + "'s calibration file " + camera.calibration_file +
             " cannot be read (./mint calibrate writes it), so its view cannot be modelled";
  }
  return "";
}

}  // namespace

agent::TestbedConfig virtual_twin(agent::TestbedConfig testbed, std::string* why) {
  const std::string fallback = unmodelled_views(testbed);
  if (why) *why = fallback;
  for (auto& robot : testbed.robots) {
    if (!robot.noded.empty() && !robot.start_given)
      throw std::invalid_argument("robot " + robot.id + " has no start pose in " + testbed.file +
                                  ": its noded knows where it stands, the virtual twin does not (add start: [x, y, "
                                  "heading])");
    robot.link = agent::LinkKind::Virtual;
    robot.serial_device.clear();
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
  testbed.agent = agent::AgentKind::Embedded;
  testbed.agent_endpoint.clear();
  testbed.agent_public_key_file.clear();
  testbed.agent_public_z85.clear();
  // The fastest honest fidelity that keeps the closed loop: drivers,
  // virtual Roombas, controller and planner real, poses from the tracker's
  // measured error model over the cameras' views (labelled "model" in every
  // pose record). A testbed without cameras has no views to model: the
  // kinematic model, labelled "ground-truth"; so is one whose cameras'
  // views are unknown (a real camera not calibrated yet).
  testbed.pose_source = fallback.empty() ? agent::PoseSource::Model : agent::PoseSource::GroundTruth;
  return testbed;
}

}  // namespace mint::ns2
