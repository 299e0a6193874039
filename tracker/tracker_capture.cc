// Where the tracker's pixels come from besides its local cameras (one
// round to the camera servers), and its side of camera health
// (tracker/camera_health.hpp): which cameras a cycle asks, what their
// frames say about them, and whether the cameras that see a parked robot
// still agree where it is.
#include <algorithm>

#include "tracker/tracker.hpp"

namespace mint::tracker {

void Tracker::ask_remote(double t_s, std::vector<CameraCapture>& captures) {
  std::vector<RemoteCameras::Roi> rois;
  std::vector<std::pair<size_t, size_t>> slot;  // (camera, rect) of each ROI
  for (size_t c = 0; c < captures.size(); ++c) {
    if (!captures[c].wanted || !is_remote(c) || captures[c].skipped) continue;
    for (size_t i = 0; i < captures[c].rects.size(); ++i) {
      const bool whole = captures[c].rects[i] == cv::Rect(cv::Point(0, 0), cameras_[c].model.size());
      rois.push_back({cameras_[c].model.id(), captures[c].rects[i], captures[c].tags[i],
                      whole ? options_.full_scan_sift.max_features : 0});
      slot.emplace_back(c, i);
    }
    captures[c].served.assign(captures[c].rects.size(), {});
    captures[c].ok = true;
  }
  if (rois.empty()) return;
  std::vector<RemoteCameras::Result> results;
  try {
    results = remote_->match(cycle_, t_s, rois);
    if (results.size() != rois.size())
      throw TrackerError("camera servers returned " + std::to_string(results.size()) + " results for " +
                         std::to_string(rois.size()) + " ROIs");
  } catch (const std::exception& e) {
    results.assign(rois.size(), RemoteCameras::Result{false, e.what(), {}});
  }
  for (size_t k = 0; k < rois.size(); ++k) {
    CameraCapture& cap = captures[slot[k].first];
    if (!results[k].ok) {
      // One failed ROI and the camera is missing this cycle (its server did not answer, or the camera failed).
      if (cap.ok) cap.error = "camera '" + rois[k].camera_id + "': " + results[k].error;
      cap.ok = false;
      continue;
    }
    cap.served[slot[k].second] = std::move(results[k].matches);
  }
}

void Tracker::skip_unhealthy(double t_s, std::vector<CameraCapture>& captures, const std::vector<size_t>& wanted) {
  // A moved camera's pixels would give wrong poses; an unplugged one is
  // asked again only when its reopen is due.
  for (size_t c : wanted) {
    const bool moved = health_.state(c) == CameraState::Moved;
    if (!moved && (is_remote(c) || health_.should_capture(c, t_s))) continue;
    captures[c].skipped = true;
    captures[c].ok = false;
    captures[c].error = health_.why_not(c);
  }
}

void Tracker::judge_frames(double t_s, std::vector<CameraCapture>& captures, const std::vector<size_t>& wanted) {
  for (size_t c : wanted) {
    CameraCapture& cap = captures[c];
    if (cap.skipped || is_remote(c)) continue;
    if (!cap.ok) {
      health_.capture_failed(c, t_s, cap.error);
      continue;
    }
    // A frame delivered again is not a measurement of now.
    if (!health_.check_frame(c, t_s, cap.frame, cap.moving).empty()) {
      cap.ok = false;
      cap.skipped = true;
      cap.error = health_.why_not(c);
    }
  }
}

std::vector<CameraView> Tracker::views_per_camera(const std::vector<cv::Point2f>& tag_pts,
                                                  const std::vector<cv::Point2d>& arena_pts,
                                                  const std::vector<size_t>& camera_of) const {
  std::vector<CameraView> views;
  std::vector<size_t> cams(camera_of);
  std::sort(cams.begin(), cams.end());
  cams.erase(std::unique(cams.begin(), cams.end()), cams.end());
  if (cams.size() < 2) return views;
  for (size_t c : cams) {
    std::vector<cv::Point2f> tag;
    std::vector<cv::Point2d> arena;
    for (size_t i = 0; i < camera_of.size(); ++i)
      if (camera_of[i] == c) tag.push_back(tag_pts[i]), arena.push_back(arena_pts[i]);
    if (static_cast<int>(tag.size()) < options_.fit.min_inliers) continue;
    const PoseFit fit = fit_tag_pose(tag, arena, options_.fit);
    if (fit.ok) views.push_back({c, {fit.pose.x, fit.pose.y}, fit.inliers});
  }
  return views;
}

void Tracker::compare_views(double t_s, const CyclePlan& plan, const std::vector<std::vector<CameraView>>& views) {
  for (size_t k = 0; k < robots_.size(); ++k) {
    if (plan.pred[k] && plan.pred[k]->moving)
      health_.forget_place(robots_[k].robot.id);  // where it was parked no longer holds
    else if (views[k].size() >= 2)
      health_.compare_views(t_s, robots_[k].robot.id, views[k]);
  }
  for (auto& n : health_.take_notices()) stats_.camera_notices.push_back(std::move(n));
}

}  // namespace mint::tracker
