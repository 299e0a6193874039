// The closed-loop testbed's floor-marker check of its cameras' positions
// (tracker/calibrate/marker_check.hpp): the layout the testbed file names
// is painted into the virtual floor, and each cycle at most one local
// camera (round-robin, one check every 2 s) photographs the ROIs
// around the markers its believed model says it sees (its whole frame when
// those checks were inconclusive: MarkerWatch::rois). A camera whose
// markers are away from where that model puts them is a fault, named once,
// and the tracker leaves it out of the fit as it does a camera the
// two-camera check found moved.
//
// A real camera's ROIs ride on the tracker's own capture of it
// (tracker/calibrate/piggyback_source.hpp): a second capture between the
// tracker's would take a V4L2 buffer from its stream. Cameras of a camera
// server are not checked here (their pixels stay on the server).
#include <utility>

#include "mobility-agent/closed_loop_testbed.hpp"
#include "tracker/calibrate/marker_check.hpp"
#include "tracker/calibrate/piggyback_source.hpp"
#include "tracker/calibrate/virtual_markers.hpp"

namespace mint::agent {

void ClosedLoopTestbed::lay_floor_markers() {
  if (config_.markers_file.empty()) return;
  const std::string where = config_.file + ":" + std::to_string(config_.markers_line) + ": markers: ";
  try {
    marker_layout_ = std::make_unique<tracker::calibrate::MarkerLayout>(
        tracker::calibrate::load_marker_layout(config_.markers_file));
    if (scene_) scene_->paint_floor(tracker::calibrate::marker_polygons(*marker_layout_));
  } catch (const std::exception& e) {
    throw TestbedError(where + e.what());
  }
}

std::vector<ClosedLoopTestbed::MarkerCamera> ClosedLoopTestbed::marker_cameras(
    std::vector<tracker::TrackerCamera>& cameras) const {
  std::vector<MarkerCamera> out;
  if (!marker_layout_) return out;
  for (auto& tc : cameras) {
    MarkerCamera m{tc.model, nullptr, nullptr};
    for (const auto& vc : cameras_)
      if (tc.source == vc) m.rendered = vc.get();
    if (!m.rendered) {  // a real camera: its checks ride on the tracker's captures
      m.real = std::make_shared<tracker::calibrate::PiggybackSource>(tc.source);
      tc.source = m.real;
    }
    out.push_back(std::move(m));
  }
  return out;
}

void ClosedLoopTestbed::watch_floor_markers(std::vector<MarkerCamera> cameras) {
  if (!marker_layout_ || !tracker_) return;  // no markers, or pose_source: model (nothing is rendered)
  std::vector<tracker::CameraModel> believed;
  for (const auto& c : cameras) believed.push_back(c.believed);
  try {
    marker_watch_ = std::make_unique<tracker::calibrate::MarkerWatch>(std::move(*marker_layout_), believed);
  } catch (const std::exception& e) {
    throw TestbedError(config_.file + ":" + std::to_string(config_.markers_line) + ": markers: " + e.what());
  }
  marker_layout_.reset();
  marker_cameras_ = std::move(cameras);
  for (const auto& why : marker_watch_->unchecked()) pending_.events.push_back({0.0, "", EventKind::Camera, why});
}

// After the cycle's tracking: a real camera's check asked for last cycle
// is done on the frame the tracker's capture carried it in (or, the tracker
// not having read that camera, on a capture of its own: the stream was
// idle); then the camera due now is captured (virtual) or asked for (real).
void ClosedLoopTestbed::check_floor_markers(double t_s, StepReport& report) {
  if (!marker_watch_) return;
  if (marker_waiting_) {
    const size_t c = *std::exchange(marker_waiting_, std::nullopt);
    if (const auto frame = marker_frame(c, t_s)) report_marker_check(c, t_s, *frame, report);
  }
  const auto due = marker_watch_->due(t_s);
  if (!due) return;
  MarkerCamera& camera = marker_cameras_[*due];
  if (camera.real) {
    camera.real->request(marker_watch_->rois(*due));
    marker_waiting_ = *due;
    return;
  }
  tracker::Frame frame;
  try {
    frame = camera.rendered->capture(t_s, marker_watch_->rois(*due));
  } catch (const std::exception&) {
    return;  // unplugged: the tracker reports it; checked again on its next turn
  }
  report_marker_check(*due, t_s, frame, report);
}

// The frame a real camera's check was asked for; nullopt when it cannot be
// had (unplugged: the tracker reports it; checked again on its next turn).
std::optional<tracker::Frame> ClosedLoopTestbed::marker_frame(size_t camera, double t_s) {
  tracker::calibrate::PiggybackSource& source = *marker_cameras_[camera].real;
  try {
    source.capture_pending(t_s);  // nothing to do when the tracker's capture carried it
  } catch (const std::exception&) {
    source.request({});
    return std::nullopt;
  }
  return source.take_delivered();
}

void ClosedLoopTestbed::report_marker_check(size_t camera, double t_s, const tracker::Frame& frame,
                                            StepReport& report) {
  const auto moved = marker_watch_->check(camera, frame);
  if (!moved) return;
  for (const auto& n : tracker_->camera_moved(marker_cameras_[camera].believed.id(), t_s, *moved))
    report.events.push_back({t_s, "", EventKind::Fault, n.detail});
}

}  // namespace mint::agent
