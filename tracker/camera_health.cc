#include "tracker/camera_health.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace mint::tracker {

namespace {

std::string fmt(double v, int digits = 1) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

double dist(Point2 a, Point2 b) { return std::hypot(a.x - b.x, a.y - b.y); }

}  // namespace

const char* camera_state_name(CameraState state) {
  switch (state) {
    case CameraState::Ok:
      return "ok";
    case CameraState::Frozen:
      return "frozen";
    case CameraState::Unplugged:
      return "unplugged";
    case CameraState::Moved:
      return "moved";
  }
  return "?";
}

CameraHealth::CameraHealth(std::vector<std::string> camera_ids, CameraHealthOptions options) : options_(options) {
  if (!(options_.reopen_every_s > 0) || !std::isfinite(options_.reopen_every_s))
    throw std::invalid_argument("camera health: reopen_every_s must be a positive number of seconds");
  if (!(options_.disagree_in > 0) || !std::isfinite(options_.disagree_in))
    throw std::invalid_argument("camera health: disagree_in must be a positive distance in inches");
  if (options_.disagreements_to_report < 1)
    throw std::invalid_argument("camera health: disagreements_to_report must be >= 1");
  if (options_.min_overlap_px < 1) throw std::invalid_argument("camera health: min_overlap_px must be >= 1");
  for (auto& id : camera_ids) {
    Camera c;
    c.id = std::move(id);
    cameras_.push_back(std::move(c));
  }
}

bool CameraHealth::trusted(size_t camera) const {
  const CameraState s = cameras_.at(camera).state;
  return s != CameraState::Frozen && s != CameraState::Moved;
}

bool CameraHealth::should_capture(size_t camera, double t_s) const {
  const Camera& c = cameras_.at(camera);
  return c.state != CameraState::Unplugged || t_s >= c.next_reopen_s - 1e-9;
}

bool CameraHealth::reopen_due(size_t camera, double t_s) const {
  const Camera& c = cameras_.at(camera);
  return c.state == CameraState::Unplugged && t_s >= c.next_reopen_s - 1e-9;
}

void CameraHealth::set_state(size_t camera, double t_s, CameraState state, const std::string& detail) {
  Camera& c = cameras_[camera];
  if (c.state == state) return;
  // A moved camera stays out whatever its frames do: its calibration is wrong.
  if (c.state == CameraState::Moved) return;
  c.state = state;
  c.why = state == CameraState::Ok ? std::string() : detail;
  notices_.push_back({t_s, c.id, state, detail});
}

void CameraHealth::capture_failed(size_t camera, double t_s, const std::string& error) {
  Camera& c = cameras_.at(camera);
  const bool was = c.state == CameraState::Unplugged;
  c.next_reopen_s = t_s + options_.reopen_every_s;
  c.seen = false;  // a reopened device starts its sequence anew
  c.rects.clear(), c.images.clear();
  if (!was) c.failed_at_s = t_s;
  const std::string detail = "camera " + c.id + " unplugged (" + error + "): reopened every " +
                             fmt(options_.reopen_every_s) + " s until it answers";
  if (c.state == CameraState::Moved) {
    c.why = detail;  // stays out as moved; still retried
    return;
  }
  set_state(camera, t_s, CameraState::Unplugged, detail);
}

std::string CameraHealth::repeated_stamp(const Camera& c, const Frame& frame) const {
  if (!c.seen || !frame.stamped) return {};
  if (frame.index <= c.index)
    return "frame " + std::to_string(frame.index) + " delivered again (index not advancing past " +
           std::to_string(c.index) + ")";
  if (frame.stamp_s >= 0 && c.stamp_s >= 0 && frame.stamp_s <= c.stamp_s)
    return "frame stamped " + fmt(frame.stamp_s, 3) + " s delivered again (capture timestamp not advancing)";
  return {};
}

std::string CameraHealth::repeated_pixels(const Camera& c, const Frame& frame,
                                          const std::vector<cv::Rect>* only) const {
  // Identical to the last new frame wherever the two overlap enough to tell.
  bool compared = false;
  for (size_t i = 0; i < frame.rois.size() && i < frame.images.size(); ++i) {
    if (only &&
        std::none_of(only->begin(), only->end(), [&](const cv::Rect& m) { return (m & frame.rois[i]).area() > 0; }))
      continue;
    for (size_t k = 0; k < c.rects.size(); ++k) {
      const cv::Rect common = frame.rois[i] & c.rects[k];
      if (common.area() < options_.min_overlap_px) continue;
      const cv::Mat now = frame.images[i](common - frame.rois[i].tl());
      const cv::Mat before = c.images[k](common - c.rects[k].tl());
      if (now.size() != before.size() || now.type() != before.type()) return {};
      if (cv::norm(now, before, cv::NORM_INF) > 0) return {};  // sensor noise alone changes a live frame
      compared = true;
    }
  }
  if (!compared) return {};
  return only ? "its view of a robot commanded to move did not change (the same pixels again)"
              : "the same pixels delivered again (frame content not changing; this source has no timestamps)";
}

std::string CameraHealth::check_frame(size_t camera, double t_s, const Frame& frame,
                                      const std::vector<cv::Rect>& moving) {
  Camera& c = cameras_.at(camera);
  std::string why = repeated_stamp(c, frame);
  // Pixels where the stamps cannot tell: a source without them, a region
  // that must change (a robot driving in it), or a camera frozen by its pixels.
  bool by_pixels = false;
  if (why.empty() && c.seen) {
    by_pixels = true;
    if (!frame.stamped || c.frozen_by_pixels)
      why = repeated_pixels(c, frame, nullptr);
    else if (!moving.empty())
      why = repeated_pixels(c, frame, &moving);
  }
  if (!why.empty()) {
    if (c.state != CameraState::Frozen) c.frozen_by_pixels = by_pixels;
    set_state(camera, t_s, CameraState::Frozen, "camera " + c.id + " frozen: " + why + "; left out of the fit");
    return why;
  }
  const CameraState before = c.state;
  c.frozen_by_pixels = false;
  c.seen = true;
  c.index = frame.index;
  c.stamp_s = frame.stamp_s;
  c.rects = frame.rois;
  c.images = frame.images;  // shared, not copied: the frame is not written to again
  if (before == CameraState::Unplugged)
    set_state(camera, t_s, CameraState::Ok,
              "camera " + c.id + " answers again after " + fmt(t_s - c.failed_at_s) + " s: rejoined");
  else if (before == CameraState::Frozen)
    set_state(camera, t_s, CameraState::Ok, "camera " + c.id + " delivers new frames again: rejoined");
  return {};
}

void CameraHealth::mark_moved(double t_s, const std::string& robot, size_t camera, double off_in,
                              const std::string& other) {
  set_state(camera, t_s, CameraState::Moved,
            "camera " + cameras_[camera].id + " moved: it sees parked robot " + robot + " " + fmt(off_in) +
                " in from where the others (" + other + ") see it (calibration no longer agrees); left out of the fit");
}

void CameraHealth::compare_views(double t_s, const std::string& robot, const std::vector<CameraView>& views) {
  if (views.size() < 2) return;
  double worst = 0;
  size_t wa = 0, wb = 1;
  Point2 mean{0, 0};
  for (size_t a = 0; a < views.size(); ++a) {
    mean.x += views[a].position.x / views.size(), mean.y += views[a].position.y / views.size();
    for (size_t b = a + 1; b < views.size(); ++b)
      if (dist(views[a].position, views[b].position) > worst)
        worst = dist(views[a].position, views[b].position), wa = a, wb = b;
  }
  int& count = disagreeing_[robot];
  if (worst <= options_.disagree_in) {
    count = 0;
    agreed_[robot] = mean;
    return;
  }
  if (++count != options_.disagreements_to_report) return;  // reported once per episode
  // Which one moved: the view that left the agreed place, or the odd one out.
  std::vector<size_t> off;
  const auto agreed = agreed_.find(robot);
  if (agreed != agreed_.end()) {
    for (size_t v = 0; v < views.size(); ++v)
      if (dist(views[v].position, agreed->second) > options_.disagree_in) off.push_back(v);
  }
  if (off.empty() || off.size() == views.size()) {
    off.clear();
    for (size_t v = 0; v < views.size() && views.size() >= 3; ++v) {
      bool others_agree = true, far_from_all = true;
      for (size_t a = 0; a < views.size(); ++a) {
        if (a == v) continue;
        far_from_all = far_from_all && dist(views[a].position, views[v].position) > options_.disagree_in;
        for (size_t b = a + 1; b < views.size(); ++b)
          if (b != v) others_agree = others_agree && dist(views[a].position, views[b].position) <= options_.disagree_in;
      }
      if (others_agree && far_from_all) off.push_back(v);
    }
  }
  if (off.empty() || off.size() == views.size()) {
    // Cannot tell which: both named, both kept.
    const std::string a = cameras_[views[wa].camera].id, b = cameras_[views[wb].camera].id;
    const std::string detail = "cameras " + a + " and " + b + " see parked robot " + robot + " " + fmt(worst) +
                               " in apart: one of them has moved (calibration no longer agrees); which one cannot "
                               "be told, both kept";
    notices_.push_back({t_s, a, CameraState::Moved, detail});
    notices_.push_back({t_s, b, CameraState::Moved, detail});
    return;
  }
  std::string others;
  for (size_t v = 0; v < views.size(); ++v)
    if (std::find(off.begin(), off.end(), v) == off.end())
      others += (others.empty() ? "" : ", ") + cameras_[views[v].camera].id;
  for (size_t v : off) {
    double d = 0;
    for (size_t a = 0; a < views.size(); ++a)
      if (std::find(off.begin(), off.end(), a) == off.end())
        d = std::max(d, dist(views[v].position, views[a].position));
    mark_moved(t_s, robot, views[v].camera, d, others);
  }
}

std::vector<CameraNotice> CameraHealth::take_notices() {
  std::vector<CameraNotice> out;
  out.swap(notices_);
  return out;
}

}  // namespace mint::tracker
