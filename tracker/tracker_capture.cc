// Where the tracker's pixels come from: the arena box each camera images, the
// pixels (or served pairs) of a robot's ROIs, one round to the camera
// servers, and its side of camera health (tracker/camera_health.hpp): which
// cameras a cycle asks, what their frames say about them, and whether the
// cameras that see a parked robot still agree where it is.
#include <algorithm>
#include <cmath>

#include "tracker/tracker.hpp"

namespace mint::tracker {

Tracker::ArenaBox Tracker::reach_of(const CameraModel& model) {
  // The arena box a camera images, from its border (sampled densely; the
  // slack covers a distorted border bulging between samples).
  // A border that does not map back into the image (the horizon in view)
  // bounds nothing: such a camera is never skipped.
  constexpr double kSlackIn = 1.0;
  const Polygon footprint = model.footprint(32);
  bool bounded = true;
  for (const auto& p : footprint) bounded = bounded && std::isfinite(p.x) && std::isfinite(p.y) && model.sees(p, -2.0);
  if (!bounded) return {-HUGE_VAL, HUGE_VAL, -HUGE_VAL, HUGE_VAL};
  ArenaBox box{footprint[0].x, footprint[0].x, footprint[0].y, footprint[0].y};
  for (const auto& p : footprint)
    box.x0 = std::min(box.x0, p.x), box.x1 = std::max(box.x1, p.x), box.y0 = std::min(box.y0, p.y),
    box.y1 = std::max(box.y1, p.y);
  return {box.x0 - kSlackIn, box.x1 + kSlackIn, box.y0 - kSlackIn, box.y1 + kSlackIn};
}

Tracker::RoiInputs Tracker::roi_inputs(size_t robot, const std::vector<RoiJob>& jobs,
                                       const std::vector<CameraCapture>& captures) const {
  // The pixels of each ROI: a captured ROI (or full frame) that contains it;
  // for a remote camera, the pairs its server matched there for this tag.
  const std::string& tag = robots_[robot].robot.tag_id;
  RoiInputs in;
  in.pixels.resize(jobs.size());
  in.served.resize(jobs.size());
  in.matched.assign(jobs.size(), nullptr);
  for (size_t j = 0; j < jobs.size(); ++j) {
    const CameraCapture& cap = captures[jobs[j].camera];
    if (!cap.ok) {
      in.failures += (in.failures.empty() ? "" : "; ") + cap.error;
      continue;
    }
    if (is_remote(jobs[j].camera)) {
      for (size_t i = 0; i < cap.rects.size(); ++i) {
        if ((jobs[j].rect & cap.rects[i]) != jobs[j].rect) continue;
        for (const auto& m : cap.served[i])
          if (m.tag_id == tag)
            for (const auto& p : m.pairs)
              if (jobs[j].rect.contains(cv::Point(cvFloor(p.image_px.x), cvFloor(p.image_px.y))))
                in.served[j].push_back(p);
        if (!in.served[j].empty()) break;
      }
      continue;
    }
    for (size_t i = 0; i < cap.frame.rois.size(); ++i)
      if ((jobs[j].rect & cap.frame.rois[i]) == jobs[j].rect) {
        in.pixels[j] = cap.frame.images[i](jobs[j].rect - cap.frame.rois[i].tl());
        in.any_pixels = true;
        if (i < cap.matched.size() && cap.matched[i] && cap.rects[i] == jobs[j].rect && cap.tags[i].size() == 1 &&
            cap.tags[i][0] == tag)
          in.matched[j] = &*cap.matched[i];
        break;
      }
  }
  return in;
}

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
