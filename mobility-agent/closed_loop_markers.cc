// The closed-loop testbed's floor-marker check of its cameras' positions
// (tracker/calibrate/marker_check.hpp): the layout the testbed file names
// is painted into the virtual floor, and each cycle at most one local
// virtual camera (round-robin, one check every 2 s) photographs the ROIs
// around the markers its believed model says it sees (its whole frame when
// those checks were inconclusive: MarkerWatch::rois). A camera whose
// markers are away from where that model puts them is a fault, named once,
// and the tracker leaves it out of the fit as it does a camera the
// two-camera check found moved.
//
// Real cameras (and cameras of a camera server) are not checked here: a
// second capture between the tracker's would take a V4L2 buffer from it.
#include <utility>

#include "mobility-agent/closed_loop_testbed.hpp"
#include "tracker/calibrate/marker_check.hpp"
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

void ClosedLoopTestbed::watch_floor_markers(const std::vector<tracker::CameraModel>& believed,
                                            std::vector<tracker::VirtualCamera*> cameras) {
  if (!marker_layout_ || !tracker_) return;  // no markers, or pose_source: model (nothing is rendered)
  try {
    marker_watch_ = std::make_unique<tracker::calibrate::MarkerWatch>(std::move(*marker_layout_), believed);
  } catch (const std::exception& e) {
    throw TestbedError(config_.file + ":" + std::to_string(config_.markers_line) + ": markers: " + e.what());
  }
  marker_layout_.reset();
  marker_cameras_ = std::move(cameras);
  for (const auto& why : marker_watch_->unchecked()) pending_.events.push_back({0.0, "", EventKind::Camera, why});
}

void ClosedLoopTestbed::check_floor_markers(double t_s, StepReport& report) {
  if (!marker_watch_) return;
  const auto due = marker_watch_->due(t_s);
  if (!due) return;
  tracker::VirtualCamera& camera = *marker_cameras_[*due];
  tracker::Frame frame;
  try {
    frame = camera.capture(t_s, marker_watch_->rois(*due));
  } catch (const std::exception&) {
    return;  // unplugged: the tracker reports it; checked again on its next turn
  }
  const auto moved = marker_watch_->check(*due, frame);
  if (!moved) return;
  for (const auto& n : tracker_->camera_moved(camera.id(), t_s, *moved))
    report.events.push_back({t_s, "", EventKind::Fault, n.detail});
}

}  // namespace mint::agent
