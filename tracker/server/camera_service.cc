#include "tracker/server/camera_service.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <limits>
#include <set>
#include <stdexcept>

namespace mint::tracker::server {
namespace {

using mint::v1::Error;

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

void set_error(Error& e, Error::Code code, const std::string& message) {
  e.set_code(code);
  e.set_message(message);
}

CameraService::CameraService(std::vector<ServedCamera> cameras, tracker::TagLibrary tags, ServiceOptions options,
                             LogFn log, tracker::Scene* virtual_scene)
    : cameras_(std::move(cameras)),
      tags_(std::move(tags)),
      options_(std::move(options)),
      log_(std::move(log)),
      virtual_scene_(virtual_scene) {
  if (!log_) log_ = [id = options_.server_id](const std::string& line) { std::cerr << id << ": " << line << "\n"; };
  if (cameras_.empty()) throw std::invalid_argument("camera server: no cameras to serve");
  std::set<std::string> ids;
  for (const auto& c : cameras_) {
    if (!c.source) throw std::invalid_argument("camera server: camera " + c.model.id() + " has no frame source");
    if (!ids.insert(c.model.id()).second)
      throw std::invalid_argument("camera server: camera id " + c.model.id() + " is used twice");
    if (c.source->size() != c.model.size())
      throw std::invalid_argument("camera server: camera " + c.model.id() + " delivers " +
                                  std::to_string(c.source->size().width) + "x" +
                                  std::to_string(c.source->size().height) + " frames but is calibrated for " +
                                  std::to_string(c.model.size().width) + "x" + std::to_string(c.model.size().height));
  }
  std::vector<std::string> camera_ids;
  for (const auto& c : cameras_) camera_ids.push_back(c.model.id());
  health_ = tracker::CameraHealth(camera_ids);
}

mint::v1::CameraReply CameraService::error_reply(uint64_t request_id, Error::Code code, const std::string& message) {
  log_("request " + std::to_string(request_id) + " rejected: " + message);
  mint::v1::CameraReply reply;
  reply.set_schema_version(kSchemaVersion);
  reply.set_request_id(request_id);
  reply.set_server_id(options_.server_id);
  set_error(*reply.mutable_error(), code, message);
  return reply;
}

std::string CameraService::handle(const void* data, size_t size) {
  mint::v1::CameraReply reply;
  if (size > options_.max_request_bytes) {
    reply = error_reply(0, Error::OVERSIZED,
                        "request of " + std::to_string(size) + " bytes exceeds the limit of " +
                            std::to_string(options_.max_request_bytes));
  } else {
    mint::v1::CameraRequest request;
    if (size > static_cast<size_t>(std::numeric_limits<int>::max()) ||
        !request.ParseFromArray(data, static_cast<int>(size))) {
      reply = error_reply(0, Error::MALFORMED,
                          "request of " + std::to_string(size) + " bytes is not a mint.v1.CameraRequest");
    } else {
      reply = handle(request);
    }
  }
  std::string out;
  reply.SerializeToString(&out);
  return out;
}

mint::v1::CameraReply CameraService::handle(const mint::v1::CameraRequest& request) {
  const uint64_t id = request.request_id();
  if (request.schema_version() != kSchemaVersion)
    return error_reply(id, Error::UNSUPPORTED_VERSION,
                       "schema version " + std::to_string(request.schema_version()) +
                           " not supported (this server speaks " + std::to_string(kSchemaVersion) + ")");
  mint::v1::CameraReply reply;
  reply.set_schema_version(kSchemaVersion);
  reply.set_request_id(id);
  reply.set_server_id(options_.server_id);
  switch (request.body_case()) {
    case mint::v1::CameraRequest::kDescribe:
      describe(*reply.mutable_describe());
      return reply;
    case mint::v1::CameraRequest::kTrack: {
      const auto& track_request = request.track();
      if (track_request.rois_size() > options_.max_rois)
        return error_reply(id, Error::OVERSIZED,
                           std::to_string(track_request.rois_size()) + " ROIs exceed the limit of " +
                               std::to_string(options_.max_rois));
      if (virtual_scene_ && track_request.has_virtual_scene()) {
        const std::string problem = check_virtual_scene(track_request.virtual_scene());
        if (!problem.empty()) return error_reply(id, Error::INVALID_ARGUMENT, "virtual scene: " + problem);
      }
      try {
        std::lock_guard<std::mutex> lock(mutex_);
        if (virtual_scene_ && track_request.has_virtual_scene()) apply_virtual_scene(track_request.virtual_scene());
        track(track_request, *reply.mutable_track());
      } catch (const std::exception& e) {
        return error_reply(id, Error::INTERNAL, std::string("tracking failed: ") + e.what());
      }
      return reply;
    }
    case mint::v1::CameraRequest::BODY_NOT_SET:
      break;
  }
  return error_reply(id, Error::INVALID_ARGUMENT, "request has no body (track or describe)");
}

int CameraService::find_camera(const std::string& id) const {
  for (size_t i = 0; i < cameras_.size(); ++i)
    if (cameras_[i].model.id() == id) return static_cast<int>(i);
  return -1;
}

std::string CameraService::check_virtual_scene(const mint::v1::VirtualScene& scene) const {
  if (static_cast<size_t>(scene.robots_size()) > options_.max_scene_robots)
    return std::to_string(scene.robots_size()) + " robots exceed the limit of " +
           std::to_string(options_.max_scene_robots);
  for (const auto& r : scene.robots()) {
    const bool known = std::any_of(virtual_scene_->robots().begin(), virtual_scene_->robots().end(),
                                   [&](const tracker::SceneRobot& s) { return s.id == r.robot_id(); });
    if (!known) return "robot '" + r.robot_id() + "' is not in this server's testbed";
    for (double v : {r.x_in(), r.y_in(), r.theta_rad(), r.vx_in_s(), r.vy_in_s(), r.omega_rad_s()})
      if (!std::isfinite(v)) return "robot '" + r.robot_id() + "' has a non-finite pose or velocity";
  }
  return "";
}

void CameraService::apply_virtual_scene(const mint::v1::VirtualScene& scene) {
  for (const auto& r : scene.robots())
    virtual_scene_->set_robot_state(r.robot_id(), {r.x_in(), r.y_in(), r.theta_rad()}, {r.vx_in_s(), r.vy_in_s()},
                                    r.omega_rad_s());
}

void CameraService::describe(mint::v1::DescribeReply& reply) const {
  for (const auto& c : cameras_) {
    auto* d = reply.add_cameras();
    d->set_camera_id(c.model.id());
    d->set_width(c.model.size().width);
    d->set_height(c.model.size().height);
    for (int i = 0; i < 9; ++i) d->add_image_to_arena(c.model.image_to_arena_homography()(i / 3, i % 3));
    if (const auto& lens = c.model.lens()) {
      for (int i = 0; i < 9; ++i) d->add_camera_matrix(lens->camera_matrix(i / 3, i % 3));
      for (double k : lens->coefficients) d->add_distortion_coefficients(k);
    }
  }
  for (const auto& t : tags_.tags()) reply.add_tag_ids(t.id);
}

void CameraService::track(const mint::v1::TrackRequest& request, mint::v1::TrackReply& reply) {
  reply.set_frame_id(request.frame_id());
  reply.set_frame_time_s(request.frame_time_s());
  if (!std::isfinite(request.frame_time_s())) {
    // Answer every ROI with the same error rather than capture at a bogus time.
    for (const auto& roi : request.rois()) {
      auto* r = reply.add_results();
      r->set_roi_id(roi.roi_id());
      r->set_camera_id(roi.camera_id());
      set_error(*r->mutable_error(), Error::INVALID_ARGUMENT, "frame_time_s is not finite");
    }
    log_("frame " + std::to_string(request.frame_id()) + ": frame_time_s is not finite");
    return;
  }
  std::vector<cv::Rect> clipped;
  const std::vector<std::vector<int>> by_camera = validate_rois(request, reply, clipped);
  for (size_t cam = 0; cam < cameras_.size(); ++cam)
    if (!by_camera[cam].empty()) serve_camera(cam, request, by_camera[cam], clipped, reply);
}

std::vector<std::vector<int>> CameraService::validate_rois(const mint::v1::TrackRequest& request,
                                                           mint::v1::TrackReply& reply,
                                                           std::vector<cv::Rect>& clipped) {
  // Validate each ROI; group the valid ones by camera.
  std::vector<std::vector<int>> by_camera(cameras_.size());
  clipped.assign(request.rois_size(), cv::Rect());
  for (int i = 0; i < request.rois_size(); ++i) {
    const auto& roi = request.rois(i);
    auto* r = reply.add_results();
    r->set_roi_id(roi.roi_id());
    r->set_camera_id(roi.camera_id());
    const int cam = find_camera(roi.camera_id());
    std::string problem;
    Error::Code code = Error::INVALID_ARGUMENT;
    if (cam < 0) {
      code = Error::UNKNOWN_CAMERA;
      problem = "camera '" + roi.camera_id() + "' is not served here";
    } else if (roi.width() <= 0 || roi.height() <= 0) {
      problem = "ROI " + std::to_string(roi.roi_id()) + " has a non-positive size";
    } else if (roi.tag_ids_size() > options_.max_tags_per_roi) {
      code = Error::OVERSIZED;
      problem = "ROI " + std::to_string(roi.roi_id()) + " lists " + std::to_string(roi.tag_ids_size()) + " tags";
    } else if (roi.max_features() > options_.max_features_per_roi) {
      code = Error::OVERSIZED;
      problem = "ROI " + std::to_string(roi.roi_id()) + " asks for " + std::to_string(roi.max_features()) +
                " features (at most " + std::to_string(options_.max_features_per_roi) + ")";
    } else {
      const cv::Rect frame(cv::Point(0, 0), cameras_[cam].model.size());
      // 64-bit arithmetic: x + width must not overflow.
      const int64_t x0 = std::max<int64_t>(roi.x(), 0), y0 = std::max<int64_t>(roi.y(), 0);
      const int64_t x1 = std::min<int64_t>(int64_t(roi.x()) + roi.width(), frame.width);
      const int64_t y1 = std::min<int64_t>(int64_t(roi.y()) + roi.height(), frame.height);
      if (x1 <= x0 || y1 <= y0) {
        problem = "ROI " + std::to_string(roi.roi_id()) + " lies outside the " + std::to_string(frame.width) + "x" +
                  std::to_string(frame.height) + " frame of " + roi.camera_id();
      } else {
        clipped[i] = cv::Rect(int(x0), int(y0), int(x1 - x0), int(y1 - y0));
        for (const auto& tag : roi.tag_ids())
          if (!tags_.contains(tag)) {
            code = Error::UNKNOWN_TAG;
            problem = "tag '" + tag + "' is not known to this server";
            break;
          }
      }
    }
    if (!problem.empty()) {
      set_error(*r->mutable_error(), code, problem);
      log_("frame " + std::to_string(request.frame_id()) + ": " + problem);
      continue;
    }
    by_camera[cam].push_back(i);
  }

  return by_camera;
}

void CameraService::serve_camera(size_t cam, const mint::v1::TrackRequest& request, const std::vector<int>& rois,
                                 const std::vector<cv::Rect>& clipped, mint::v1::TrackReply& reply) {
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<cv::Rect> rects;
  std::vector<tracker::RoiRequest> jobs;
  for (int i : rois) {
    rects.push_back(clipped[i]);
    const auto& ids = request.rois(i).tag_ids();
    jobs.push_back({clipped[i], std::vector<std::string>(ids.begin(), ids.end())});
  }
  try {
    tracker::Frame frame = healthy_capture(cam, request.frame_time_s(), rects);
    if (frame.images.size() != rects.size())
      throw tracker::FrameSourceError("camera " + cameras_[cam].model.id() + " returned " +
                                      std::to_string(frame.images.size()) + " ROI images for " +
                                      std::to_string(rects.size()) + " ROIs");
    // One ROI at a time: each may ask for its own number of features.
    std::vector<std::vector<tracker::TagMatches>> matches;
    for (size_t k = 0; k < jobs.size(); ++k) {
      tracker::MatchOptions mo = options_.match;
      if (const uint32_t n = request.rois(rois[k]).max_features()) mo.sift.max_features = static_cast<int>(n);
      matches.push_back(tracker::match_features_in_rois({frame.images[k]}, {jobs[k]}, tags_, mo).at(0));
    }
    const double per_roi_ms = ms_since(t0) / rects.size();
    for (size_t k = 0; k < rois.size(); ++k) {
      auto* r = reply.mutable_results(rois[k]);
      r->set_process_ms(per_roi_ms);
      r->mutable_error()->set_code(Error::OK);
      for (const auto& tm : matches[k]) {
        auto* m = r->add_matches();
        m->set_tag_id(tm.tag_id);
        for (const auto& p : tm.pairs) {
          auto* fp = m->add_pairs();
          fp->set_image_x(p.image_px.x);
          fp->set_image_y(p.image_px.y);
          fp->set_tag_x(p.tag_in.x);
          fp->set_tag_y(p.tag_in.y);
          fp->set_response(p.response);
        }
      }
    }
  } catch (const std::exception& e) {
    for (int i : rois) set_error(*reply.mutable_results(i)->mutable_error(), Error::CAMERA_FAILURE, e.what());
    log_("frame " + std::to_string(request.frame_id()) + ": camera " + cameras_[cam].model.id() + ": " + e.what());
  }
}

tracker::Frame CameraService::healthy_capture(size_t cam, double t_s, const std::vector<cv::Rect>& rects) {
  const auto log_notices = [&] {
    for (const auto& n : health_.take_notices())
      if (n.state != tracker::CameraState::Unplugged) log_(n.detail);  // a failure is logged where it is caught
  };
  if (!health_.should_capture(cam, t_s)) throw tracker::FrameSourceError(health_.why_not(cam));
  tracker::Frame frame;
  try {
    if (health_.reopen_due(cam, t_s)) cameras_[cam].source->reopen();
    frame = cameras_[cam].source->capture(t_s, rects);
  } catch (const std::exception& e) {
    health_.capture_failed(cam, t_s, e.what());
    log_notices();
    throw;
  }
  // A frame delivered again is not this request's frame.
  const bool repeated = !health_.check_frame(cam, t_s, frame, {}).empty();
  log_notices();
  if (repeated) throw tracker::FrameSourceError(health_.why_not(cam));
  return frame;
}

}  // namespace mint::tracker::server
