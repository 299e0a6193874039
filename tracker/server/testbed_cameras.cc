#include "tracker/server/testbed_cameras.hpp"

#include <algorithm>
#include <stdexcept>

#include "tracker/calibrate/calibration_file.hpp"
#include "tracker/server/zmq_transport.hpp"
#include "tracker/virtual_camera.hpp"

namespace mint::tracker::server {

TestbedCameras open_testbed_cameras(const testbed::TestbedConfig& testbed, const std::vector<std::string>& only) {
  for (const auto& id : only) {
    const bool known = std::any_of(testbed.cameras.begin(), testbed.cameras.end(),
                                   [&](const testbed::CameraConfig& c) { return c.id == id; });
    if (!known) throw std::runtime_error(testbed.file + ": no camera '" + id + "'");
  }
  TestbedCameras out;
  std::vector<const testbed::CameraConfig*> chosen;
  for (const auto& c : testbed.cameras)
    if (only.empty() || std::find(only.begin(), only.end(), c.id) != only.end()) chosen.push_back(&c);
  if (chosen.empty()) throw std::runtime_error(testbed.file + ": no cameras to serve");
  if (testbed.robots.empty()) throw std::runtime_error(testbed.file + ": no robots, so no tags to track");

  const bool any_virtual = std::any_of(chosen.begin(), chosen.end(), [](auto* c) { return c->source == "virtual"; });
  if (any_virtual) {
    out.scene = std::make_unique<tracker::Scene>(testbed.width_in, testbed.height_in, testbed.obstacles, testbed.seed);
    for (size_t i = 0; i < testbed.robots.size(); ++i) {
      const auto& r = testbed.robots[i];
      out.scene->add_robot(r.id, tracker::load_tag_image(r.tag_image()), r.tag_in, static_cast<int>(i), r.start);
    }
  }
  double ppi_sum = 0;
  for (size_t k = 0; k < chosen.size(); ++k) {
    const testbed::CameraConfig& c = *chosen[k];
    const cv::Size size(c.width_px, c.height_px);
    tracker::CameraPose pose;
    pose.center_in = c.center_in;
    pose.px_per_in = c.px_per_in;
    pose.yaw_deg = c.yaw_deg;
    pose.tilt_deg = c.tilt_deg;
    pose.size = size;
    std::optional<tracker::CameraModel> model;
    if (!c.calibration_file.empty()) {
      tracker::calibrate::CameraCalibration cal = tracker::calibrate::load_calibration_file(c.calibration_file);
      cal.camera_id = c.id;
      if (cal.image_size != size)
        throw std::runtime_error(c.calibration_file + ": calibrated for " + std::to_string(cal.image_size.width) + "x" +
                                 std::to_string(cal.image_size.height) + " but camera " + c.id + " is " +
                                 std::to_string(size.width) + "x" + std::to_string(size.height));
      model = tracker::calibrate::to_camera_model(cal);
    } else if (c.homography) {
      const auto& h = *c.homography;
      model = tracker::CameraModel(c.id, size, cv::Matx33d(h.data()));
    } else {
      model = tracker::CameraModel(c.id, size, tracker::homography_from_pose(pose));
    }
    std::shared_ptr<tracker::FrameSource> source;
    if (c.source == "virtual") {
      tracker::VirtualCameraConfig vc;
      vc.id = c.id;
      vc.size = size;
      vc.image_to_arena = tracker::homography_from_pose(pose);  // the truth the renderer uses
      source = std::make_shared<tracker::VirtualCamera>(vc, *out.scene, testbed.seed * 100 + k);
    } else {
      source = tracker::open_capture_source(c.id, c.source, size);
    }
    ppi_sum += model->px_per_in_at(model->image_to_arena(cv::Point2d(0.5 * (size.width - 1), 0.5 * (size.height - 1))));
    out.cameras.push_back({std::move(*model), std::move(source)});
  }
  // One library trained at the cameras' mean ground resolution; each tag
  // named as the testbed file writes it (the agent asks for that name,
  // wherever each machine keeps the file).
  const double tag_in = testbed.robots.front().tag_in;
  const double ppi = ppi_sum / out.cameras.size();
  const tracker::TagTrainingOptions training = tracker::training_for(ppi, tracker::MatchOptions{}.sift.roi_scale);
  for (const auto& r : testbed.robots) {
    if (std::abs(r.tag_in - tag_in) > 1e-9)
      throw std::runtime_error(testbed.file + ": robot " + r.id + " has a " + std::to_string(r.tag_in) +
                               " in tag but others " + std::to_string(tag_in) + " in; one tag size per server");
    if (!out.tags.contains(r.tag))
      out.tags.add(tracker::train_tag(r.tag, tracker::load_tag_image(r.tag_image()), tag_in, training));
  }
  return out;
}

std::string default_bind_endpoint(const testbed::TestbedConfig& testbed, const std::vector<std::string>& only) {
  std::string endpoint;
  for (const auto& c : testbed.cameras) {
    if (!only.empty() && std::find(only.begin(), only.end(), c.id) == only.end()) continue;
    if (c.server.empty()) continue;
    if (!endpoint.empty() && c.server != endpoint)
      throw std::runtime_error(testbed.file + ":" + std::to_string(c.line) + ": camera " + c.id + " is served by " +
                               c.server + " but another served camera by " + endpoint +
                               ": start one server per endpoint (--cameras) or give --bind");
    endpoint = c.server;
  }
  return endpoint.empty() ? kDefaultEndpoint : endpoint;
}

}  // namespace mint::tracker::server
