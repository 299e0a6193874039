// ROI planning: where a robot's tag can be in each camera that sees it, and
// which of those views a cycle measures it from.
#include <algorithm>
#include <cmath>

#include "tracker/tracker.hpp"

namespace mint::tracker {

std::vector<Tracker::RoiJob> Tracker::rois_for(const Pose2& predicted, double edge_in, double margin_in,
                                               bool heading_known, Point2 velocity_in_s) const {
  // Where the tag can be: its square at the predicted heading (and at the
  // heading margin either side) grown by the position margin -- or, heading
  // unknown, its circumcircle grown by the margin.
  std::vector<Point2> outline;
  if (heading_known) {
    const double dh = options_.heading_margin_deg * kPi / 180.0;
    for (double th : {predicted.theta - dh, predicted.theta, predicted.theta + dh})
      for (double cx : {-0.5, 0.5})
        for (double cy : {-0.5, 0.5}) {
          const double c = std::cos(th), s = std::sin(th);
          const Point2 corner{predicted.x + edge_in * (c * cx - s * cy), predicted.y + edge_in * (s * cx + c * cy)};
          for (int k = 0; k < 8; ++k)
            outline.push_back(
                {corner.x + margin_in * std::cos(k * kPi / 4), corner.y + margin_in * std::sin(k * kPi / 4)});
        }
  } else {
    const double radius = edge_in * std::sqrt(0.5) + margin_in;
    for (int k = 0; k < 24; ++k)
      outline.push_back({predicted.x + radius * std::cos(k * kPi / 12), predicted.y + radius * std::sin(k * kPi / 12)});
  }
  // A timing error of the prediction moves the robot along its velocity.
  const Point2 reach{velocity_in_s.x * options_.velocity_margin_s, velocity_in_s.y * options_.velocity_margin_s};
  if (std::hypot(reach.x, reach.y) > 0.05) {
    const size_t n = outline.size();
    for (size_t i = 0; i < n; ++i) {
      outline.push_back({outline[i].x + reach.x, outline[i].y + reach.y});
      outline.push_back({outline[i].x - reach.x, outline[i].y - reach.y});
    }
  }
  double x0 = outline[0].x, x1 = x0, y0 = outline[0].y, y1 = y0;
  for (const auto& p : outline)
    x0 = std::min(x0, p.x), x1 = std::max(x1, p.x), y0 = std::min(y0, p.y), y1 = std::max(y1, p.y);
  std::vector<RoiJob> jobs;
  for (size_t c = 0; c < cameras_.size(); ++c) {
    // Cameras looking elsewhere are not worth projecting the outline into.
    const ArenaBox& seen = camera_reach_[c];
    if (x1 < seen.x0 || x0 > seen.x1 || y1 < seen.y0 || y0 > seen.y1) continue;
    const cv::Rect r = cameras_[c].model.roi_for_points(outline);
    if (r.width >= options_.min_roi_px && r.height >= options_.min_roi_px) jobs.push_back({c, r});
  }
  // Up to N cameras, those seeing most of the robot first.
  std::stable_sort(jobs.begin(), jobs.end(),
                   [](const RoiJob& a, const RoiJob& b) { return a.rect.area() > b.rect.area(); });
  if (jobs.size() > static_cast<size_t>(options_.max_cameras_per_robot)) jobs.resize(options_.max_cameras_per_robot);
  return jobs;
}

std::vector<Tracker::RoiJob> Tracker::keep_one_whole_view(std::vector<RoiJob>& jobs) const {
  // A moving robot that one healthy camera sees whole (its ROI not clipped
  // by that image's border) is measured from that camera alone: a second
  // view of the same tag costs a rendered ROI and a SIFT pass for little
  // accuracy, and in a rig with wide overlaps most robots would have two.
  // The largest such view wins (jobs are sorted largest first). A robot
  // across a seam, which no camera sees whole, keeps every view; views of
  // cameras in trouble are kept too, so that one coming back is asked and seen.
  if (!options_.one_view_when_whole || jobs.size() < 2) return {};
  const auto ok = [&](const RoiJob& j) {
    return health_.state(j.camera) == CameraState::Ok && !camera_failing_[j.camera];
  };
  for (size_t i = 0; i < jobs.size(); ++i) {
    const cv::Size s = cameras_[jobs[i].camera].model.size();
    const cv::Rect& r = jobs[i].rect;
    if (!ok(jobs[i]) || r.x <= 0 || r.y <= 0 || r.br().x >= s.width || r.br().y >= s.height) continue;
    std::vector<RoiJob> kept, spare;
    for (size_t k = 0; k < jobs.size(); ++k) (k == i || !ok(jobs[k]) ? kept : spare).push_back(jobs[k]);
    jobs = std::move(kept);
    return spare;
  }
  return {};
}

void Tracker::retry_spare_views(double t_s, const CyclePlan& plan, const std::vector<CameraCapture>& captures,
                                std::vector<RobotTrack>& result) {
  // The one camera failed this cycle (or its view did not suffice): the
  // other views at once, so a camera lost mid-move costs no lost pose.
  // Cameras captured already this cycle are not asked twice (a second frame
  // of the same instant would look frozen): their pixels serve if they hold the view.
  CyclePlan retry;
  retry.pred = plan.pred;
  for (const auto& [k, spare] : plan.spare)
    if (result[k].lost && !spare.empty()) retry.jobs[k] = spare, retry.roi_robots.push_back(k);
  if (retry.roi_robots.empty()) return;
  std::vector<CameraCapture> again = captures_for(retry);
  for (size_t c = 0; c < again.size(); ++c)
    if (captures[c].wanted) again[c] = CameraCapture{};
  for (const auto& c : again) stats_.rois += static_cast<int>(c.rects.size());
  try {
    capture_all(t_s, again, false);
  } catch (const TrackerError&) {
    return;  // every other camera failed too: the robots stay lost
  }
  for (size_t c = 0; c < again.size(); ++c)
    if (captures[c].wanted) again[c] = captures[c];
  std::vector<std::vector<CameraView>> views(robots_.size());
  std::vector<RobotTrack> retried(robots_.size());
  measure_planned(t_s, retry, again, retried, nullptr, views);
  for (size_t k : retry.roi_robots)
    if (!retried[k].lost) result[k] = retried[k];
}

std::vector<Tracker::PlannedRoi> Tracker::plan_rois(const std::string& robot_id, const Pose2& predicted) const {
  for (const auto& r : robots_)
    if (r.robot.id == robot_id) {
      std::vector<PlannedRoi> out;
      for (const auto& j : rois_for(predicted, tags_.at(r.robot.tag_id).edge_in, options_.roi_margin_in, true))
        out.push_back({cameras_[j.camera].model.id(), j.rect});
      return out;
    }
  throw TrackerError("tracker: unknown robot '" + robot_id + "'");
}

}  // namespace mint::tracker
