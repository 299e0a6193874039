// The camera server's request handler (bytes of a mint.v1.CameraRequest in,
// a CameraReply out) over one virtual camera watching one robot: describe,
// grab and track requests reach the real tracker. The world is built once
// (tag training is slow); each input is one request.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "mint.pb.h"
#include "tracker/camera_model.hpp"
#include "tracker/pose_fit.hpp"
#include "tracker/scene.hpp"
#include "tracker/server/camera_service.hpp"
#include "tracker/tags.hpp"
#include "tracker/virtual_camera.hpp"

using namespace mint;
using namespace mint::tracker::server;

namespace {
struct World {
  tracker::Scene scene{80, 60, {}, 3};
  std::shared_ptr<tracker::VirtualCamera> camera;
  tracker::CameraModel model;
  tracker::TagLibrary tags;
  std::unique_ptr<CameraService> service;

  static tracker::CameraPose pose() {
    tracker::CameraPose p;
    p.center_in = {40, 30};
    p.px_per_in = 8.89;
    return p;
  }
  World() : model("cam0", {640, 480}, tracker::homography_from_pose(pose())) {
    scene.add_robot("r0", tracker::load_tag_image("builtin:0"), 8.0, 0, {40.0, 30.0, 0.6});
    tracker::VirtualCameraConfig cfg;
    cfg.id = "cam0";
    cfg.image_to_arena = model.image_to_arena_homography();
    cfg.render = tracker::clean_render_options();
    camera = std::make_shared<tracker::VirtualCamera>(cfg, scene, 11);
    tags = tracker::TagLibrary({"builtin:0", "builtin:1"}, 8.0,
                               tracker::training_for(8.89, tracker::MatchOptions{}.sift.roi_scale));
    service = std::make_unique<CameraService>(std::vector<ServedCamera>{{model, camera}}, tags, ServiceOptions{},
                                              [](const std::string&) {}, &scene);
  }
};
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static World* world = new World();  // built once per process, never freed (not a leak: still reachable)
  const std::string reply = world->service->handle(data, size);
  v1::CameraReply parsed;
  if (!parsed.ParseFromString(reply)) __builtin_trap();
  return 0;
}
