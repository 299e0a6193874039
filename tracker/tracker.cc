#include "tracker/tracker.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <future>
#include <map>
#include <optional>
#include <set>

#include <time.h>

#include <opencv2/core/utility.hpp>

namespace mint::tracker {

namespace {

double process_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

double thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

std::string pose_text(const Pose2& p) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "(%.1f, %.1f)", p.x, p.y);
  return buf;
}

}  // namespace

template <class F>
void Tracker::for_each_index(size_t n, F&& f) const {
  std::vector<std::exception_ptr> errors(n);
  auto guarded = [&](size_t i) {
    try {
      f(i);
    } catch (...) {
      errors[i] = std::current_exception();
    }
  };
  if (options_.parallel && n > 1) {
    cv::parallel_for_(
        cv::Range(0, static_cast<int>(n)),
        [&](const cv::Range& r) {
          for (int i = r.start; i < r.end; ++i) guarded(static_cast<size_t>(i));
        },
        static_cast<double>(n));
  } else {
    for (size_t i = 0; i < n; ++i) guarded(i);
  }
  for (auto& e : errors)
    if (e) std::rethrow_exception(e);
}

Tracker::Tracker(std::vector<TrackerCamera> cameras, TagLibrary tags, std::vector<TrackedRobot> robots,
                 TrackerOptions options, std::shared_ptr<RemoteCameras> remote)
    : cameras_(std::move(cameras)), remote_(std::move(remote)), tags_(std::move(tags)), options_(options) {
  std::set<std::string> ids;
  for (const auto& c : cameras_) {
    if (!c.source) throw TrackerError("tracker: camera '" + c.model.id() + "' has no frame source");
    if (c.source->size() != c.model.size())
      throw TrackerError("tracker: camera '" + c.model.id() + "' delivers " + std::to_string(c.source->size().width) +
                         "x" + std::to_string(c.source->size().height) + " frames but is calibrated for " +
                         std::to_string(c.model.size().width) + "x" + std::to_string(c.model.size().height));
    if (!ids.insert(c.model.id()).second) throw TrackerError("tracker: camera '" + c.model.id() + "' listed twice");
  }
  if (remote_)
    for (auto& model : remote_->models()) {
      if (!ids.insert(model.id()).second)
        throw TrackerError("tracker: camera '" + model.id() +
                           "' is both local and served by a camera server (or served twice)");
      cameras_.push_back({std::move(model), nullptr});
    }
  if (cameras_.empty()) throw TrackerError("tracker: no cameras");
  for (const auto& c : cameras_) camera_reach_.push_back(reach_of(c.model));
  camera_failing_.assign(cameras_.size(), false);
  std::vector<std::string> camera_ids;
  for (const auto& c : cameras_) camera_ids.push_back(c.model.id());
  try {
    health_ = CameraHealth(camera_ids, options_.health);
  } catch (const std::invalid_argument& e) {
    throw TrackerError(std::string("tracker: ") + e.what());
  }
  ids.clear();
  std::map<std::string, std::string> tag_owner;
  for (auto& r : robots) {
    if (!ids.insert(r.id).second) throw TrackerError("tracker: robot '" + r.id + "' listed twice");
    if (!tags_.contains(r.tag_id))
      throw TrackerError("tracker: robot '" + r.id + "' carries unknown tag '" + r.tag_id + "'");
    // One tag, one robot: the tag is the identity.
    if (!tag_owner.emplace(r.tag_id, r.id).second)
      throw TrackerError("tracker: robots '" + tag_owner[r.tag_id] + "' and '" + r.id + "' carry the same tag '" +
                         r.tag_id + "'");
    RobotState s;
    s.robot = r;
    s.last.robot_id = r.id;
    s.last.reason = "not yet found";
    robots_.push_back(std::move(s));
  }
  if (options_.max_cameras_per_robot < 1) throw TrackerError("tracker: max_cameras_per_robot must be >= 1");
  if (options_.max_cameras_per_static_robot < 1)
    throw TrackerError("tracker: max_cameras_per_static_robot must be >= 1");
  // Train the tags at the scale SIFT will see them.
  double ppi = 0;
  for (const auto& c : cameras_) {
    const cv::Size s = c.model.size();
    ppi += c.model.px_per_in_at(c.model.image_to_arena(cv::Point2d((s.width - 1) / 2.0, (s.height - 1) / 2.0)));
  }
  ppi /= static_cast<double>(cameras_.size());
  if (!(ppi > 0.5))
    throw TrackerError("tracker: cameras' ground resolution cannot be determined from their homographies");
  auto needs = [&](const TagLibrary& lib, double want) {
    for (const auto& t : lib.tags())
      if (std::abs(t.trained_px_per_in - want) > 0.03 * want) return true;
    return false;
  };
  const TagTrainingOptions roi_training =
      training_for(ppi, options_.match.sift.roi_scale, options_.match.sift.octave_layers);
  if (needs(tags_, roi_training.px_per_in) || options_.match.sift.octave_layers != 3)
    tags_ = tags_.retrained(roi_training);
  scan_tags_ =
      tags_.retrained(training_for(ppi, options_.full_scan_sift.roi_scale, options_.full_scan_sift.octave_layers));
  if (options_.fallback_roi_scale > 0 && std::abs(options_.fallback_roi_scale - options_.match.sift.roi_scale) > 1e-6)
    fallback_tags_ = tags_.retrained(training_for(ppi, options_.fallback_roi_scale, options_.match.sift.octave_layers));
}

void Tracker::reset() {
  for (auto& r : robots_) {
    r.known = false;
    r.failed_searches = 0;
    r.last.lost = true;
    r.last.reason = "reset";
  }
  last_full_scan_s_ = -1e300;
}

std::vector<CameraNotice> Tracker::camera_moved(const std::string& camera_id, double t_s,
                                               const std::string& detail) {
  for (size_t c = 0; c < cameras_.size(); ++c)
    if (cameras_[c].model.id() == camera_id) {
      health_.report_moved(c, t_s, detail);
      return health_.take_notices();
    }
  throw TrackerError("tracker: unknown camera '" + camera_id + "'");
}

Tracker::CaptureTiming Tracker::capture_local(double t_s, std::vector<CameraCapture>& captures,
                                              const std::vector<size_t>& local, bool match_rois) {
  // Frames are begun in turn (a source's counters), then every ROI of every
  // camera is one task: rendered, and in a predictive cycle matched against
  // the tag it was asked for at once, so both cores stay busy through
  // rendering and SIFT. What a task computes does not depend on where it ran.
  const double cpu0 = process_cpu_ms();
  std::vector<std::pair<size_t, size_t>> parts;  // (camera, frame ROI)
  std::vector<bool> pending(captures.size(), false);
  for (size_t c : local) {
    CameraCapture& cap = captures[c];
    try {
      if (health_.reopen_due(c, t_s)) cameras_[c].source->reopen();
      cap.frame = cameras_[c].source->begin_capture(t_s, cap.rects);
      cap.ok = true;
    } catch (const std::exception& e) {
      cap.ok = false;
      cap.error = e.what();
      continue;
    }
    pending[c] = cap.frame.images.size() != cap.frame.rois.size();
    if (pending[c]) cap.frame.images.assign(cap.frame.rois.size(), cv::Mat());
    // Matched at capture only where the frame's ROIs are the rects asked for.
    const bool match = match_rois && cap.frame.rois == cap.rects && cap.tags.size() == cap.rects.size();
    cap.matched.assign(match ? cap.rects.size() : 0, std::nullopt);
    for (size_t i = 0; i < cap.frame.rois.size(); ++i)
      if (pending[c] || match) parts.emplace_back(c, i);
  }
  CaptureTiming timing;
  timing.cpu_ms = process_cpu_ms() - cpu0;
  std::vector<std::string> errors(parts.size());
  std::vector<double> render_cpu(parts.size(), 0.0);
  const auto begun = std::chrono::steady_clock::now();  // a source that was not rendered in parts: its frame is in hand
  std::vector<std::chrono::steady_clock::time_point> rendered(parts.size(), begun);
  for_each_index(parts.size(), [&](size_t k) {
    const auto [c, i] = parts[k];
    CameraCapture& cap = captures[c];
    try {
      if (pending[c]) {
        const double cpu = thread_cpu_ms();
        cap.frame.images[i] = cameras_[c].source->render_part(cap.frame, i);
        render_cpu[k] = thread_cpu_ms() - cpu;
        rendered[k] = std::chrono::steady_clock::now();
      }
      if (i < cap.matched.size() && !cap.frame.images[i].empty() && cap.frame.images[i].size() == cap.rects[i].size())
        cap.matched[i] = match_features_in_rois({cap.frame.images[i]}, {RoiRequest{cap.rects[i], cap.tags[i]}}, tags_,
                                                options_.match)[0][0].pairs;
    } catch (const std::exception& e) {
      errors[k] = e.what();
    }
  });
  timing.frames_at = parts.empty() ? begun : *std::max_element(rendered.begin(), rendered.end());
  for (size_t k = 0; k < parts.size(); ++k) {
    timing.cpu_ms += render_cpu[k];
    CameraCapture& cap = captures[parts[k].first];
    if (!errors[k].empty() && cap.ok) cap.ok = false, cap.error = errors[k];
  }
  for (size_t c : local) {
    CameraCapture& cap = captures[c];
    if (!cap.ok) continue;
    if (cap.frame.size != cameras_[c].model.size()) {
      cap.ok = false;
      cap.error = "camera '" + cameras_[c].model.id() + "': frame size changed to " +
                  std::to_string(cap.frame.size.width) + "x" + std::to_string(cap.frame.size.height);
    }
    for (size_t i = 0; cap.ok && i < cap.frame.images.size(); ++i)
      if (i >= cap.frame.rois.size() || cap.frame.images[i].size() != cap.frame.rois[i].size() ||
          cap.frame.images[i].empty())
        cap.ok = false, cap.error = "camera '" + cameras_[c].model.id() + "': delivered an ROI of the wrong size";
  }
  return timing;
}

Tracker::CaptureTiming Tracker::capture_all(double t_s, std::vector<CameraCapture>& captures, bool match_rois) {
  std::vector<size_t> wanted, wanted_local;
  for (size_t c = 0; c < captures.size(); ++c)
    if (captures[c].wanted) wanted.push_back(c);
  skip_unhealthy(t_s, captures, wanted);
  for (size_t c : wanted)
    if (!is_remote(c) && !captures[c].skipped) wanted_local.push_back(c);
  // The camera servers work while the local cameras capture.
  std::future<void> remote;
  if (remote_) remote = std::async(std::launch::async, [&] { ask_remote(t_s, captures); });
  const CaptureTiming timing = capture_local(t_s, captures, wanted_local, match_rois);
  if (remote.valid()) remote.get();
  if (remote_)  // a camera server that came back re-calibrated: its new model from now on
    for (auto& model : remote_->take_changed_models())
      for (size_t c = 0; c < cameras_.size(); ++c)
        if (is_remote(c) && cameras_[c].model.id() == model.id()) {
          camera_reach_[c] = reach_of(model);
          cameras_[c].model = std::move(model);
          break;
        }
  judge_frames(t_s, captures, wanted);
  for (size_t c : wanted) camera_failing_[c] = !captures[c].ok;
  for (auto& n : health_.take_notices()) stats_.camera_notices.push_back(std::move(n));  // a retry round adds
  int ok = 0;
  std::string all;
  for (size_t c : wanted) {
    if (captures[c].ok) {
      ++ok;
      ++stats_.cameras_captured;
    } else {
      if (!captures[c].skipped) stats_.camera_errors.push_back(captures[c].error);
      all += (all.empty() ? "" : "; ") + captures[c].error;
    }
  }
  if (!wanted.empty() && ok == 0) throw TrackerError("tracker: no camera delivered a frame: " + all);
  return timing;
}

void Tracker::full_scan(std::vector<CameraCapture>& captures, const std::vector<size_t>& robots,
                        std::vector<Pose2>& found, std::vector<bool>& ok,
                        std::vector<std::optional<Pose2>>& candidates) {
  std::vector<std::string> tag_ids;
  for (size_t r : robots) tag_ids.push_back(robots_[r].robot.tag_id);
  // Per camera: whole-frame SIFT, matched against every lost robot's tag at once.
  std::vector<std::vector<TagMatches>> per_camera(cameras_.size());
  for_each_index(cameras_.size(), [&](size_t c) {
    if (!captures[c].ok) return;
    if (is_remote(c)) {
      // The server matched its whole frame: its pairs of each lost robot's tag.
      for (const auto& tag : tag_ids) {
        per_camera[c].push_back({tag, {}});
        for (const auto& m : captures[c].served.at(0))
          if (m.tag_id == tag) per_camera[c].back().pairs = m.pairs;
      }
      return;
    }
    if (captures[c].frame.images.empty()) return;
    const Features f = detect_sift(captures[c].frame.images[0], cv::Point2f(0, 0), options_.full_scan_sift);
    per_camera[c] = match_features(f, tag_ids, scan_tags_, options_.match);
  });
  // Coarser features when the frame was downscaled: widen the inlier band.
  PoseFitOptions fo = options_.fit;
  fo.inlier_tolerance_in /= std::min(1.0, options_.full_scan_sift.roi_scale);
  found.assign(robots.size(), Pose2{});
  ok.assign(robots.size(), false);
  candidates.assign(robots.size(), std::nullopt);
  for (size_t k = 0; k < robots.size(); ++k) {
    std::vector<cv::Point2f> tag_pts;
    std::vector<cv::Point2d> arena_pts;
    for (size_t c = 0; c < cameras_.size(); ++c) {
      if (per_camera[c].size() <= k) continue;
      const auto& pairs = per_camera[c][k].pairs;
      std::vector<cv::Point2f> img;
      for (const auto& p : pairs) img.push_back(p.image_px), tag_pts.push_back(p.tag_in);
      const auto arena = cameras_[c].model.image_to_arena(img);
      arena_pts.insert(arena_pts.end(), arena.begin(), arena.end());
    }
    const PoseFit fit = fit_tag_pose(tag_pts, arena_pts, fo);
    if (fit.ok) {
      found[k] = fit.pose, ok[k] = true;
    } else if (arena_pts.size() >= 4) {
      // Too few for a pose (a tag split over four downscaled frames), but
      // the matches say roughly where it is: the median of where they were seen.
      std::vector<double> xs, ys;
      for (const auto& p : arena_pts) xs.push_back(p.x), ys.push_back(p.y);
      std::nth_element(xs.begin(), xs.begin() + xs.size() / 2, xs.end());
      std::nth_element(ys.begin(), ys.begin() + ys.size() / 2, ys.end());
      candidates[k] = Pose2{xs[xs.size() / 2], ys[ys.size() / 2], 0.0};
    }
  }
}

PoseFit Tracker::fit_rois(size_t robot, const std::vector<RoiJob>& jobs, const RoiInputs& in, const TagLibrary& lib,
                          const MatchOptions& mo, PooledPairs& pooled) const {
  // SIFT in every ROI (the ROIs of a lone robot in parallel: nested in the
  // per-robot workers they run serially), then the pairs pooled in ROI order
  // -- the same pool whatever ran where -- and mapped to the arena.
  const std::string& tag = robots_[robot].robot.tag_id;
  std::vector<std::vector<FeaturePair>> local(jobs.size());
  // The ROI SIFT of a predictive cycle was done at capture (same call, same pairs).
  const bool primary = &lib == &tags_;
  for_each_index(jobs.size(), [&](size_t j) {
    if (primary && in.matched[j])
      local[j] = *in.matched[j];
    else if (!in.pixels[j].empty())
      local[j] = match_features_in_rois({in.pixels[j]}, {RoiRequest{jobs[j].rect, {tag}}}, lib, mo)[0][0].pairs;
  });
  pooled = PooledPairs{};
  pooled.matched.resize(jobs.size());
  for (size_t j = 0; j < jobs.size(); ++j) {
    const std::vector<FeaturePair>& pairs = in.pixels[j].empty() ? in.served[j] : local[j];
    std::vector<cv::Point2f>& img = pooled.matched[j];
    for (const auto& p : pairs) img.push_back(p.image_px), pooled.tag_pts.push_back(p.tag_in);
    const auto arena = cameras_[jobs[j].camera].model.image_to_arena(img);
    pooled.arena_pts.insert(pooled.arena_pts.end(), arena.begin(), arena.end());
    pooled.camera_of.insert(pooled.camera_of.end(), img.size(), jobs[j].camera);
  }
  return fit_tag_pose(pooled.tag_pts, pooled.arena_pts, options_.fit);
}

RobotTrack Tracker::track_from_fit(size_t robot, const PoseFit& fit, const PooledPairs& pooled,
                                   const std::string& failures, double t_s) const {
  RobotTrack track;
  track.robot_id = robots_[robot].robot.id;
  track.features = static_cast<int>(pooled.tag_pts.size());
  track.inliers = fit.inliers;
  if (!fit.ok) {
    track.lost = true;
    track.reason = fit.reason + (failures.empty() ? "" : " (camera failures: " + failures + ")");
    return track;
  }
  track.lost = false;
  track.measured = true;
  track.measured_at_s = t_s;
  track.pose = fit.pose;
  track.covariance = fit.covariance;
  track.error_in = std::sqrt(fit.covariance(0, 0) + fit.covariance(1, 1));
  track.error_deg = std::sqrt(fit.covariance(2, 2)) * 180.0 / kPi;
  std::vector<bool> used(cameras_.size(), false);
  for (size_t i = 0; i < pooled.camera_of.size(); ++i)
    if (fit.inlier_mask[i]) used[pooled.camera_of[i]] = true;
  for (size_t c = 0; c < cameras_.size(); ++c)
    if (used[c]) track.cameras.push_back(cameras_[c].model.id());
  return track;
}

RobotTrack Tracker::measure(size_t robot, const std::vector<RoiJob>& jobs, const std::vector<CameraCapture>& captures,
                            double t_s, std::vector<KeptRoi>* keep, std::vector<CameraView>* views) const {
  const RoiInputs in = roi_inputs(robot, jobs, captures);
  PooledPairs pooled;
  PoseFit fit = fit_rois(robot, jobs, in, tags_, options_.match, pooled);
  if (keep) {
    for (size_t j = 0; j < jobs.size(); ++j)
      keep->push_back({cameras_[jobs[j].camera].model.id(), robots_[robot].robot.id, t_s, jobs[j].rect,
                       in.pixels[j].clone(), pooled.matched[j]});
  }
  bool fallback = false;
  if (!fit.ok && fallback_tags_.size() > 0 && in.any_pixels) {
    // Too little at the fast scale (heavy blur, a sliver at a seam): the same
    // pixels once more at the fallback scale before calling it lost (the
    // camera servers' pairs, at their scale, are pooled again as they are).
    MatchOptions mo = options_.match;
    mo.sift.roi_scale = options_.fallback_roi_scale;
    PooledPairs second_pooled;
    const PoseFit second = fit_rois(robot, jobs, in, fallback_tags_, mo, second_pooled);
    fallback = true;
    if (second.ok || second.inliers >= fit.inliers) fit = second, pooled = std::move(second_pooled);
  }
  RobotTrack track = track_from_fit(robot, fit, pooled, in.failures, t_s);
  track.fallback = fallback;
  // Each camera on its own, whatever the pooled fit made of it: a moved
  // camera's features are the pooled fit's outliers.
  if (views) *views = views_per_camera(pooled.tag_pts, pooled.arena_pts, pooled.camera_of);
  return track;
}

std::vector<const Prediction*> Tracker::index_predictions(const std::vector<Prediction>& predictions) const {
  std::vector<const Prediction*> pred(robots_.size(), nullptr);
  for (const auto& p : predictions) {
    size_t k = 0;
    while (k < robots_.size() && robots_[k].robot.id != p.robot_id) ++k;
    if (k == robots_.size()) throw TrackerError("tracker: prediction for unknown robot '" + p.robot_id + "'");
    if (!std::isfinite(p.pose.x) || !std::isfinite(p.pose.y) || !std::isfinite(p.pose.theta))
      throw TrackerError("tracker: prediction for robot '" + p.robot_id + "' is not finite");
    pred[k] = &p;
  }
  return pred;
}

double Tracker::edge_of(size_t robot) const { return tags_.at(robots_[robot].robot.tag_id).edge_in; }

void Tracker::choose_robots(double t_s, CyclePlan& plan) const {
  // Known robots from their prediction; lost ones first searched (wider)
  // around the caller's prediction, then by full scans of every camera.
  const auto& pred = plan.pred;
  std::vector<size_t> search_robots;
  for (size_t k = 0; k < robots_.size(); ++k) {
    const RobotState& s = robots_[k];
    const bool rescan = pred[k] && pred[k]->rescan;
    if (!s.known || rescan) {
      if (pred[k] && !rescan && s.failed_searches < options_.lost_searches_before_scan)
        search_robots.push_back(k);
      else
        plan.scan_robots.push_back(k);
      continue;
    }
    if (pred[k] && pred[k]->moving)
      plan.roi_robots.push_back(k);
    else if (t_s - s.last.measured_at_s >= options_.static_rescan_s - 1e-9)
      plan.static_due.push_back(k);
  }
  std::stable_sort(plan.static_due.begin(), plan.static_due.end(),
                   [&](size_t a, size_t b) { return robots_[a].last.measured_at_s < robots_[b].last.measured_at_s; });
  if (options_.static_rescans_per_cycle > 0 &&
      plan.static_due.size() > static_cast<size_t>(options_.static_rescans_per_cycle))
    plan.static_due.resize(static_cast<size_t>(options_.static_rescans_per_cycle));
  plan.roi_robots.insert(plan.roi_robots.end(), plan.static_due.begin(), plan.static_due.end());
  plan.full_scan = !plan.scan_robots.empty() && t_s - last_full_scan_s_ >= options_.full_scan_retry_s - 1e-9;

  for (size_t k : plan.roi_robots) {
    const Pose2 at = pred[k] ? pred[k]->pose : robots_[k].last.pose;
    auto& js = plan.jobs[k] =
        rois_for(at, edge_of(k), options_.roi_margin_in, true, pred[k] ? pred[k]->velocity_in_s : Point2{});
    // A static robot's rescan only confirms it is still there: its best views suffice.
    const bool static_rescan = std::find(plan.static_due.begin(), plan.static_due.end(), k) != plan.static_due.end();
    if (static_rescan && js.size() > static_cast<size_t>(options_.max_cameras_per_static_robot))
      js.resize(static_cast<size_t>(options_.max_cameras_per_static_robot));
    if (!static_rescan) plan.spare[k] = keep_one_whole_view(js);
  }
  for (size_t k : search_robots) {
    plan.jobs[k] = rois_for(pred[k]->pose, edge_of(k), options_.lost_search_margin_in, false);
    plan.roi_robots.push_back(k);
  }
  // Between full scans, robots waiting for one are still looked for around
  // a prediction if there is one.
  if (!plan.full_scan)
    for (size_t k : plan.scan_robots)
      if (pred[k] && !pred[k]->rescan) {
        plan.jobs[k] = rois_for(pred[k]->pose, edge_of(k), options_.lost_search_margin_in, false);
        plan.roi_robots.push_back(k);
      }
}

std::vector<Tracker::CameraCapture> Tracker::captures_for(const CyclePlan& plan) const {
  std::vector<CameraCapture> captures(cameras_.size());
  if (plan.full_scan) {
    // Whole frames; a camera server matches its whole frame against every tag.
    std::vector<std::string> all_tags;
    for (const auto& r : robots_) all_tags.push_back(r.robot.tag_id);
    for (size_t c = 0; c < captures.size(); ++c) {
      captures[c].wanted = true;
      if (is_remote(c))
        captures[c].rects = {cv::Rect(cv::Point(0, 0), cameras_[c].model.size())}, captures[c].tags = {all_tags};
    }
  } else {
    for (const auto& [k, js] : plan.jobs)
      for (const auto& j : js) {
        captures[j.camera].wanted = true;
        captures[j.camera].rects.push_back(j.rect);
        captures[j.camera].tags.push_back({robots_[k].robot.tag_id});
        if (plan.pred[k] && plan.pred[k]->moving) captures[j.camera].moving.push_back(j.rect);
      }
  }
  return captures;
}

void Tracker::refine_full_scan(double t_s, std::vector<CameraCapture>& captures, CyclePlan& plan) {
  last_full_scan_s_ = t_s;
  std::vector<Pose2> found;
  std::vector<bool> ok;
  std::vector<std::optional<Pose2>> candidates;
  full_scan(captures, plan.scan_robots, found, ok, candidates);
  for (size_t i = 0; i < plan.scan_robots.size(); ++i) {
    const size_t k = plan.scan_robots[i];
    if (ok[i]) {
      // Refine from the full frame's pixels exactly as a predictive cycle would.
      plan.jobs[k] = rois_for(found[i], edge_of(k), options_.roi_margin_in, true);
      plan.roi_robots.push_back(k);
    } else if (candidates[i] || (plan.pred[k] && !plan.pred[k]->rescan)) {
      // Too little of it in any one downscaled frame (a 4-camera corner):
      // full-resolution ROIs around where its matches were, or else around
      // the caller's prediction.
      plan.jobs[k] = rois_for(candidates[i] ? *candidates[i] : plan.pred[k]->pose, edge_of(k),
                              options_.lost_search_margin_in, false);
      plan.roi_robots.push_back(k);
    } else {
      plan.scan_failure[k] = "not found in a full scan of every camera";
    }
  }
}

std::vector<size_t> Tracker::measure_planned(double t_s, const CyclePlan& plan,
                                             const std::vector<CameraCapture>& captures,
                                             std::vector<RobotTrack>& result, std::vector<KeptRoi>* keep,
                                             std::vector<std::vector<CameraView>>& views) const {
  std::vector<size_t> measured(plan.roi_robots.begin(), plan.roi_robots.end());
  std::sort(measured.begin(), measured.end());
  std::vector<std::vector<KeptRoi>> kept(keep ? measured.size() : 0);  // one per worker: no sharing
  for_each_index(measured.size(), [&](size_t i) {
    const size_t k = measured[i];
    const auto& js = plan.jobs.at(k);
    if (js.empty()) {
      RobotTrack t;
      t.robot_id = robots_[k].robot.id;
      t.reason = "predicted pose " + pose_text(plan.pred[k] ? plan.pred[k]->pose : robots_[k].last.pose) +
                 " is outside every camera";
      result[k] = t;
      return;
    }
    const bool parked = !plan.pred[k] || !plan.pred[k]->moving;
    result[k] = measure(k, js, captures, t_s, keep ? &kept[i] : nullptr, parked ? &views[k] : nullptr);
  });
  if (!keep) return measured;
  for (auto& rois : kept)
    for (auto& roi : rois) {
      // The latest ROIs of each camera and robot replace the ones before.
      keep->erase(std::remove_if(keep->begin(), keep->end(),
                                 [&](const KeptRoi& k) {
                                   return k.camera_id == roi.camera_id && k.robot_id == roi.robot_id && k.t_s < t_s;
                                 }),
                  keep->end());
    }
  for (auto& rois : kept)
    for (auto& roi : rois) keep->push_back(std::move(roi));
  // A camera the robot left long ago no longer shows it.
  constexpr double kKeepForS = 2.0;
  keep->erase(std::remove_if(keep->begin(), keep->end(), [&](const KeptRoi& k) { return k.t_s < t_s - kKeepForS; }),
              keep->end());
  return measured;
}

void Tracker::update_states(const std::vector<size_t>& measured, const CyclePlan& plan,
                            std::vector<RobotTrack>& result) {
  std::vector<bool> is_measured(robots_.size(), false);
  for (size_t k : measured) is_measured[k] = true;
  for (size_t k = 0; k < robots_.size(); ++k) {
    RobotState& s = robots_[k];
    if (is_measured[k]) {
      ++stats_.robots_measured;
      if (result[k].fallback) ++stats_.fallbacks;
      if (result[k].lost) {
        // Keep the last good pose for the caller's information; flag the loss.
        result[k].pose = s.last.pose, result[k].measured_at_s = s.last.measured_at_s;
        if (!s.known) ++s.failed_searches;
        s.known = false;
      } else {
        s.known = true;
        s.failed_searches = 0;
      }
      s.last = result[k];
    } else {
      // Not due (static between rescans) or lost awaiting a full scan.
      result[k] = s.last;
      result[k].measured = false;
      if (!s.known) {
        result[k].lost = true;
        if (!plan.scan_failure[k].empty()) result[k].reason = plan.scan_failure[k];
        s.last.reason = result[k].reason;
      }
    }
  }
}

std::vector<RobotTrack> Tracker::track(double t_s, const std::vector<Prediction>& predictions) {
  stats_ = CycleStats{};
  ++cycle_;
  // The tracker's cost is the whole cycle (ROI planning included) minus
  // getting the pixels, which a real camera delivers at no CPU cost to us.
  const auto t_cycle = std::chrono::steady_clock::now();
  const double cpu_cycle = process_cpu_ms();

  CyclePlan plan;
  plan.pred = index_predictions(predictions);
  plan.scan_failure.assign(robots_.size(), {});
  choose_robots(t_s, plan);
  stats_.full_scan = plan.full_scan;
  std::vector<CameraCapture> captures = captures_for(plan);
  for (const auto& c : captures) stats_.rois += static_cast<int>(c.rects.size());

  const auto t_capture = std::chrono::steady_clock::now();
  // Rendering and matching overlap: capture is the rendering (until the last
  // ROI was in hand, and its CPU), the matching done meanwhile is process.
  const CaptureTiming timing = capture_all(t_s, captures, !plan.full_scan);
  bool served = false;
  for (size_t c = 0; c < captures.size(); ++c) served = served || (captures[c].wanted && is_remote(c));
  stats_.frames_at = served ? t_capture : timing.frames_at;
  // With camera servers, capture lasts until their replies are in.
  stats_.capture_ms = served ? ms_since(t_capture)
                             : std::chrono::duration<double, std::milli>(timing.frames_at - t_capture).count();
  const double capture_cpu_ms = timing.cpu_ms;

  if (plan.full_scan) refine_full_scan(t_s, captures, plan);
  std::vector<RobotTrack> result(robots_.size());
  std::vector<std::vector<CameraView>> views(robots_.size());
  const std::vector<size_t> measured =
      measure_planned(t_s, plan, captures, result, keep_rois_ ? &kept_ : nullptr, views);
  retry_spare_views(t_s, plan, captures, result);
  update_states(measured, plan, result);
  if (plan.full_scan)
    for (size_t k : plan.scan_robots) result[k].full_scan = result[k].measured && !result[k].lost;
  compare_views(t_s, plan, views);
  stats_.process_ms = ms_since(t_cycle) - stats_.capture_ms;
  stats_.process_cpu_ms = process_cpu_ms() - cpu_cycle - capture_cpu_ms;
  return result;
}

void Tracker::keep_rois(bool on) {
  keep_rois_ = on;
  if (!on) kept_.clear();
}

}  // namespace mint::tracker
