#pragma once
// The camera server's request handling, free of any transport: request
// bytes in, reply bytes out (mint.v1.CameraRequest -> CameraReply). For each
// TrackRequest it captures one frame per camera named in the ROIs (only
// those ROIs) and runs the tracker core's per-camera ROI matching, returning
// matched feature pairs in image and tag coordinates.
//
// A TrackRequest's virtual_scene (the virtual robots' true poses at the
// frame's time) moves the robots of the scene the server's virtual cameras
// render, before they capture; a server without virtual cameras ignores it.
//
// Never throws on bad input: malformed, oversized, unknown-version or
// inconsistent requests get an error reply (and a log line); a camera that
// fails yields a CAMERA_FAILURE result for its ROIs while the others are
// served.
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "mint.pb.h"
#include "tracker/camera_health.hpp"
#include "tracker/camera_model.hpp"
#include "tracker/frame_source.hpp"
#include "tracker/scene.hpp"
#include "tracker/sift_features.hpp"
#include "tracker/tags.hpp"

namespace mint::tracker::server {

constexpr uint32_t kSchemaVersion = mint::v1::SCHEMA_VERSION_CURRENT;

struct ServedCamera {
  tracker::CameraModel model;                    // calibration, reported by Describe
  std::shared_ptr<tracker::FrameSource> source;  // pixels
};

struct ServiceOptions {
  std::string server_id = "camera-server";
  size_t max_request_bytes = 64 * 1024;
  int max_rois = 64;
  int max_tags_per_roi = 64;
  uint32_t max_features_per_roi = 4000;  // cap on an ROI's max_features (a whole-frame full scan asks ~1500)
  size_t max_scene_robots = 256;
  tracker::MatchOptions match;
};

using LogFn = std::function<void(const std::string&)>;

class CameraService {
 public:
  // Throws std::invalid_argument for no cameras, a camera without a source,
  // duplicate ids, or a model whose size differs from its source's.
  // `virtual_scene`: what the virtual cameras among `cameras` render (not
  // owned; it must outlive the service); null when none is virtual.
  CameraService(std::vector<ServedCamera> cameras, tracker::TagLibrary tags, ServiceOptions options = {},
                LogFn log = nullptr, tracker::Scene* virtual_scene = nullptr);

  // Serialized request -> serialized reply. Never throws.
  std::string handle(const void* data, size_t size);
  mint::v1::CameraReply handle(const mint::v1::CameraRequest& request);

  const ServiceOptions& options() const { return options_; }

 private:
  mint::v1::CameraReply error_reply(uint64_t request_id, mint::v1::Error::Code code, const std::string& message);
  void track(const mint::v1::TrackRequest& request, mint::v1::TrackReply& reply);
  // The steps of track(): validate each ROI (grouped by camera), then serve
  // each camera's ROIs from one capture.
  std::vector<std::vector<int>> validate_rois(const mint::v1::TrackRequest& request, mint::v1::TrackReply& reply,
                                              std::vector<cv::Rect>& clipped);
  void serve_camera(size_t cam, const mint::v1::TrackRequest& request, const std::vector<int>& rois,
                    const std::vector<cv::Rect>& clipped, mint::v1::TrackReply& reply);
  // One capture, judged by the camera's health (frozen: FrameSourceError;
  // unplugged: not asked until its reopen is due).
  tracker::Frame healthy_capture(size_t cam, double t_s, const std::vector<cv::Rect>& rects);
  // Checks a request's virtual scene against the scene rendered here: empty
  // string if it can be applied, else what is wrong.
  std::string check_virtual_scene(const mint::v1::VirtualScene& scene) const;
  void apply_virtual_scene(const mint::v1::VirtualScene& scene);
  void describe(mint::v1::DescribeReply& reply) const;
  int find_camera(const std::string& id) const;

  std::vector<ServedCamera> cameras_;
  tracker::TagLibrary tags_;
  ServiceOptions options_;
  LogFn log_;
  tracker::Scene* virtual_scene_;
  tracker::CameraHealth health_;  // frozen cameras refused, unplugged ones reopened every few seconds
  std::mutex mutex_;              // one request at a time (frame sources are not thread-safe)
};

// Fills a mint.v1.Error.
void set_error(mint::v1::Error& e, mint::v1::Error::Code code, const std::string& message);

}  // namespace mint::tracker::server
