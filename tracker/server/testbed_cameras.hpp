#pragma once
// The cameras and tags a camera server owns, built from a testbed file:
// calibration from the camera's calibration file or inline homography
// (virtual cameras without either use their configured pose); pixels from
// V4L2 / video / image files, or, for virtual cameras, a renderer looking at
// the testbed's robots (at their start poses until a request's virtual scene
// moves them: give `scene` to the CameraService).
#include <memory>
#include <string>
#include <vector>

#include "testbed/testbed_config.hpp"
#include "tracker/scene.hpp"
#include "tracker/server/camera_service.hpp"

namespace mint::tracker::server {

struct TestbedCameras {
  std::unique_ptr<tracker::Scene> scene;  // only when some camera is virtual; outlives the cameras
  std::vector<ServedCamera> cameras;
  tracker::TagLibrary tags;
};

// `only` restricts to those camera ids (empty = all). Throws
// std::runtime_error naming the camera / robot / file of a problem.
TestbedCameras open_testbed_cameras(const testbed::TestbedConfig& testbed, const std::vector<std::string>& only = {});

// Where a server of those cameras binds when not told: their common
// `server:` endpoint in the testbed file, else kDefaultEndpoint. Throws
// std::runtime_error when they name different servers.
std::string default_bind_endpoint(const testbed::TestbedConfig& testbed, const std::vector<std::string>& only = {});

}  // namespace mint::tracker::server
