#include "tracker/calibrate/marker_check.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

#include <opencv2/aruco.hpp>

namespace mint::tracker::calibrate {
namespace {

std::string fmt(double v, int decimals = 1) {
  char text[32];
  std::snprintf(text, sizeof text, "%.*f", decimals, v);
  return text;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  if (v.size() % 2) return *mid;
  return 0.5 * (*mid + *std::max_element(v.begin(), mid));
}

// Appends the displacement of each detected corner of marker `m` (image
// coordinates + `origin`) from where the model projects it.
void add_corner_offsets(const std::vector<CornerCorrespondence>& detected, const ExpectedMarker& m,
                        const MarkerLayout& layout, cv::Point2d origin, std::vector<double>& offsets) {
  const auto& layout_corners = layout.corners_in.at(m.id);
  for (const auto& c : detected) {
    if (c.marker_id != m.id) continue;
    int k = 0;  // which corner (detect_marker_corners pairs each with its surveyed one)
    while (k < 4 && !(layout_corners[k].x == c.arena_in.x && layout_corners[k].y == c.arena_in.y)) ++k;
    if (k >= 4) continue;
    offsets.push_back(cv::norm(c.image_px + origin - m.corners_px[k]));
  }
}

// found, median and max from the corner offsets; conclusive and displaced
// as a windowed check decides them.
void summarise(const std::vector<double>& offsets, const MarkerCheckOptions& options, MarkerCheck& check) {
  check.found = static_cast<int>(offsets.size() / 4);
  check.conclusive = check.found >= options.min_markers;
  if (!offsets.empty()) {
    check.median_px = median(offsets);
    check.max_px = *std::max_element(offsets.begin(), offsets.end());
  }
  check.displaced = check.conclusive && check.median_px > options.moved_px;
}

// The image `frame` holds for exactly `roi`; empty when it did not come.
cv::Mat image_of(const tracker::Frame& frame, const cv::Rect& roi) {
  const auto at = std::find(frame.rois.begin(), frame.rois.end(), roi);
  const size_t i = static_cast<size_t>(at - frame.rois.begin());
  return at == frame.rois.end() || i >= frame.images.size() ? cv::Mat() : frame.images[i];
}

}  // namespace

std::vector<ExpectedMarker> markers_in_view(const MarkerLayout& layout, const tracker::CameraModel& model,
                                            const MarkerCheckOptions& options) {
  const cv::Size size = model.size();
  std::vector<ExpectedMarker> out;
  for (const auto& [id, corners] : layout.corners_in) {
    ExpectedMarker m;
    m.id = id;
    bool imaged = true;
    cv::Point2d centre(0, 0);
    for (int k = 0; k < 4 && imaged; ++k) {
      const auto px = model.arena_to_image(corners[k]);
      imaged = px.has_value();
      if (imaged) m.corners_px[k] = *px, centre += 0.25 * *px;
    }
    if (!imaged) continue;
    double edge = HUGE_VAL;
    for (int k = 0; k < 4; ++k) edge = std::min(edge, cv::norm(m.corners_px[k] - m.corners_px[(k + 1) % 4]));
    if (!(edge >= options.min_marker_px)) continue;
    // The marker with its quiet zone (a cell each side: 1/3 of the edge
    // for 4x4 codes, less for larger ones) must be inside the image.
    bool inside = true;
    double x0 = HUGE_VAL, y0 = HUGE_VAL, x1 = -HUGE_VAL, y1 = -HUGE_VAL;
    for (const auto& c : m.corners_px) {
      const cv::Point2d q = centre + 1.4 * (c - centre);
      inside = inside && q.x >= options.border_px && q.y >= options.border_px &&
               q.x <= size.width - 1 - options.border_px && q.y <= size.height - 1 - options.border_px;
      x0 = std::min(x0, c.x), y0 = std::min(y0, c.y), x1 = std::max(x1, c.x), y1 = std::max(y1, c.y);
    }
    if (!inside) continue;
    const double grow = options.roi_margin_edges * edge;
    const cv::Rect box(cv::Point(static_cast<int>(std::floor(x0 - grow)), static_cast<int>(std::floor(y0 - grow))),
                       cv::Point(static_cast<int>(std::ceil(x1 + grow)) + 1, static_cast<int>(std::ceil(y1 + grow)) + 1));
    m.roi = box & cv::Rect(cv::Point(0, 0), size);
    out.push_back(m);
  }
  return out;
}

std::vector<cv::Rect> marker_rois(const std::vector<ExpectedMarker>& expected) {
  std::vector<cv::Rect> rois;
  for (const auto& m : expected) rois.push_back(m.roi);
  return rois;
}

MarkerCheck check_markers(const tracker::Frame& frame, const std::vector<ExpectedMarker>& expected,
                          const MarkerLayout& layout, const MarkerCheckOptions& options) {
  MarkerCheck check;
  check.expected = static_cast<int>(expected.size());
  std::vector<double> offsets;
  for (const auto& m : expected) {
    const cv::Mat image = image_of(frame, m.roi);
    if (image.empty()) continue;
    // A neighbour reaching into this ROI is checked in its own.
    add_corner_offsets(detect_marker_corners(image, layout), m, layout, cv::Point2d(m.roi.x, m.roi.y),
                       offsets);
  }
  summarise(offsets, options, check);
  return check;
}

MarkerCheck find_markers_anywhere(const cv::Mat& image, const std::vector<ExpectedMarker>& expected,
                                  const MarkerLayout& layout, const MarkerCheckOptions& options) {
  MarkerCheck check;
  check.whole_frame = true;
  check.expected = static_cast<int>(expected.size());
  const auto detected = detect_marker_corners(image, layout);
  std::set<int> seen, in_view;
  for (const auto& c : detected) seen.insert(c.marker_id);
  std::vector<double> offsets;
  for (const auto& m : expected) {
    in_view.insert(m.id);
    add_corner_offsets(detected, m, layout, cv::Point2d(0, 0), offsets);
  }
  summarise(offsets, options, check);
  for (int id : seen) check.strangers += in_view.count(id) ? 0 : 1;
  check.blind = seen.empty() && check.expected >= options.markers_per_check;
  if (check.conclusive) return check;  // enough of its own markers: the distance decides
  check.conclusive = check.displaced = check.strangers >= options.min_markers || check.blind;
  return check;
}

MarkerWatch::MarkerWatch(MarkerLayout layout, std::vector<tracker::CameraModel> cameras, MarkerCheckOptions options)
    : layout_(std::move(layout)), options_(options) {
  if (!(options_.moved_px > 0)) throw CalibrationError("marker check: moved_px must be a positive distance in px");
  if (options_.min_markers < 1) throw CalibrationError("marker check: min_markers must be >= 1");
  if (options_.markers_per_check < options_.min_markers)
    throw CalibrationError("marker check: markers_per_check must be >= min_markers");
  if (options_.checks_to_report < 1) throw CalibrationError("marker check: checks_to_report must be >= 1");
  if (!(options_.interval_s > 0)) throw CalibrationError("marker check: interval_s must be positive");
  if (options_.inconclusive_to_search < 1) throw CalibrationError("marker check: inconclusive_to_search must be >= 1");
  if (!(options_.roi_margin_edges >= 0.5))
    throw CalibrationError("marker check: roi_margin_edges must be >= 0.5 (the quiet zone must be in the ROI)");
  // A marker id its dictionary does not have could never be found.
  const auto dictionary = cv::aruco::getPredefinedDictionary(aruco_dictionary_id(layout_.dictionary));
  for (const auto& entry : layout_.corners_in)
    if (entry.first < 0 || entry.first >= dictionary->bytesList.rows)
      throw CalibrationError("marker id " + std::to_string(entry.first) + " is not in " + layout_.dictionary);
  for (const auto& model : cameras) {
    Camera c;
    c.id = model.id();
    c.expected = markers_in_view(layout_, model, options_);
    c.size = model.size();
    cameras_.push_back(std::move(c));
  }
}

std::optional<size_t> MarkerWatch::due(double t_s) {
  if (t_s < next_check_s_ - 1e-9) return std::nullopt;
  for (size_t k = 0; k < cameras_.size(); ++k) {
    const size_t c = (next_camera_ + k) % cameras_.size();
    const Camera& cam = cameras_[c];
    if (cam.reported || static_cast<int>(cam.expected.size()) < options_.min_markers) continue;
    next_camera_ = c + 1;
    next_check_s_ = t_s + options_.interval_s;
    Camera& chosen = cameras_[c];
    // Markers out of their ROIs (or covered) for a while, or the last
    // whole-frame search found the camera displaced: search the whole frame.
    chosen.whole_frame = chosen.inconclusive_in_row >= options_.inconclusive_to_search ||
                         (chosen.last.whole_frame && chosen.last.displaced);
    if (chosen.whole_frame) {
      chosen.batch = chosen.expected;
      return c;
    }
    chosen.batch.clear();
    const size_t n = std::min(chosen.expected.size(), static_cast<size_t>(options_.markers_per_check));
    for (size_t k = 0; k < n; ++k)
      chosen.batch.push_back(chosen.expected[(chosen.next_marker + k) % chosen.expected.size()]);
    chosen.next_marker = (chosen.next_marker + n) % chosen.expected.size();
    return c;
  }
  return std::nullopt;
}

std::optional<std::string> MarkerWatch::record(size_t camera, const MarkerCheck& check) {
  Camera& c = cameras_.at(camera);
  c.last = check;
  if (!check.conclusive) {  // robots on the markers, or markers out of their ROIs
    ++c.inconclusive_in_row;
    return std::nullopt;
  }
  c.inconclusive_in_row = 0;
  c.displaced_in_row = check.displaced ? c.displaced_in_row + 1 : 0;
  if (c.reported || c.displaced_in_row < options_.checks_to_report) return std::nullopt;
  c.reported = true;
  return fault_text(c, check);
}

std::string MarkerWatch::fault_text(const Camera& c, const MarkerCheck& check) const {
  const std::string in_row = std::to_string(c.displaced_in_row) + " checks in a row";
  const std::string searched = check.whole_frame ? "whole-frame search, " : "";
  if (check.found >= options_.min_markers)
    return "camera " + c.id + " moved: its floor markers are " + fmt(check.median_px) +
           " px from where its calibration puts them (" + searched + "median of " + std::to_string(check.found * 4) +
           " corners of " + std::to_string(check.found) + " markers, " + in_row + "; threshold " +
           fmt(options_.moved_px) + " px); left out of the fit";
  if (check.strangers >= options_.min_markers)
    return "camera " + c.id + " moved: it sees " + std::to_string(check.strangers) +
           " floor markers where its calibration puts none (" + searched + in_row + "); left out of the fit";
  return "camera " + c.id + " moved or covered: none of its " + std::to_string(check.expected) +
         " floor markers is anywhere in its frame (" + searched + in_row + "); left out of the fit";
}

std::vector<cv::Rect> MarkerWatch::rois(size_t camera) const {
  const Camera& c = cameras_.at(camera);
  if (c.whole_frame) return {cv::Rect(cv::Point(0, 0), c.size)};
  return marker_rois(c.batch);
}

std::optional<std::string> MarkerWatch::check(size_t camera, const tracker::Frame& frame) {
  const Camera& c = cameras_.at(camera);
  if (!c.whole_frame) return record(camera, check_markers(frame, c.expected, layout_, options_));
  const cv::Mat whole = image_of(frame, cv::Rect(cv::Point(0, 0), c.size));
  MarkerCheck nothing;  // the frame did not come: inconclusive
  nothing.whole_frame = true;
  nothing.expected = static_cast<int>(c.expected.size());
  if (whole.empty()) return record(camera, nothing);
  return record(camera, find_markers_anywhere(whole, c.expected, layout_, options_));
}

std::vector<std::string> MarkerWatch::unchecked() const {
  std::vector<std::string> out;
  for (const auto& c : cameras_)
    if (static_cast<int>(c.expected.size()) < options_.min_markers)
      out.push_back("camera " + c.id + " sees " + std::to_string(c.expected.size()) + " floor marker(s), " +
                    std::to_string(options_.min_markers) + " needed: its position is not checked by markers");
  return out;
}

}  // namespace mint::tracker::calibrate
