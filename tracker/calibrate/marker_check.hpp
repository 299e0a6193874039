#pragma once
// A knocked camera found by its floor markers: the ArUco markers the
// calibration was fitted from stay on the floor, so a camera's frame can be
// checked against them at any time, with no other camera and no parked
// robot needed. The markers its (believed) model puts inside the image are
// looked for in small ROIs around where the model projects them; their
// detected corners are compared with those projections. A median corner
// displacement above `moved_px` on `checks_to_report` conclusive checks in a
// row: the camera has moved. A marker a robot stands on is simply not found
// and not counted; with fewer than `min_markers` found the check says
// nothing. A knock larger than the ROIs' margin (about one marker edge)
// takes the markers out of their ROIs: after `inconclusive_to_search`
// inconclusive checks in a row the camera's next checks look over its whole
// frame (find_markers_anywhere), where a marker is known by its id wherever
// it is; they stay whole-frame while they find the camera displaced. A
// whole-frame check that finds none of `markers_per_check` or more expected
// markers anywhere says the camera is turned away or covered.
//
// MarkerWatch schedules the checks (one camera at a time, round-robin, one
// check every `interval_s`) and keeps each camera's record; the caller
// captures the ROIs and reports the fault (mobility-agent's closed-loop
// testbed: a `fault` event, the camera left out of the fit).
#include <array>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "tracker/calibrate/calibration.hpp"
#include "tracker/camera_model.hpp"
#include "tracker/frame_source.hpp"

namespace mint::tracker::calibrate {

struct MarkerCheckOptions {
  // Detection noise on a still, calibrated virtual camera is ~0.1-0.3 px
  // (median over corners; tests/marker_check_test.cc measures it).
  double moved_px = 3.0;         // median corner displacement above this: displaced
  int min_markers = 2;           // fewer expected markers found: the check says nothing
  int checks_to_report = 2;      // displaced checks in a row before the camera is called moved
  // Cost: ~0.8 ms CPU per marker (ROI render + detection, 640x480 virtual
  // camera): 4 markers every 2 s is ~1.5 % of a one-robot cycle's CPU.
  double interval_s = 2.0;       // one camera checked this often (round-robin over the cameras)
  int markers_per_check = 4;     // a check looks for this many of the camera's markers (taken in turn)
  double border_px = 6.0;        // a marker (with its quiet zone) this close to the border is not expected
  double min_marker_px = 20.0;   // markers imaged smaller than this (edge) are not expected
  double roi_margin_edges = 1.0;  // an ROI is the marker grown by this many of its edges each side
  // Inconclusive checks in a row (markers out of their ROIs, or covered)
  // before the next check renders and searches the whole frame (~20 ms for
  // a 640x480 virtual camera, once per interval at most).
  int inconclusive_to_search = 2;
};

// A marker the camera's model says it sees: where its corners (ArUco order)
// project, and the ROI it is looked for in.
struct ExpectedMarker {
  int id = -1;
  std::array<cv::Point2d, 4> corners_px;
  cv::Rect roi;
};

struct MarkerCheck {
  int expected = 0;       // markers looked for
  int found = 0;          // of those, detected in their ROI
  double median_px = 0;   // median corner displacement of the found ones
  double max_px = 0;
  bool conclusive = false;  // found >= min_markers (or, whole frame, the verdicts below)
  bool displaced = false;   // conclusive and median_px > moved_px (or, whole frame, the verdicts below)
  // Whole-frame checks only (find_markers_anywhere):
  bool whole_frame = false;
  int strangers = 0;   // layout markers found that the camera's model does not put in its view
  bool blind = false;  // none of >= markers_per_check expected markers anywhere in the frame
};

// The layout's markers `model` puts fully inside its image (quiet zone and
// `border_px` included) and large enough to detect.
std::vector<ExpectedMarker> markers_in_view(const MarkerLayout& layout, const tracker::CameraModel& model,
                                            const MarkerCheckOptions& options = {});

// The ROIs to capture for `expected` (one per marker, in order).
std::vector<cv::Rect> marker_rois(const std::vector<ExpectedMarker>& expected);

// Detects each expected marker in its ROI of `frame` (a capture of
// marker_rois(expected); a missing ROI counts as not found) and compares
// its corners with the expected ones.
MarkerCheck check_markers(const tracker::Frame& frame, const std::vector<ExpectedMarker>& expected,
                          const MarkerLayout& layout, const MarkerCheckOptions& options = {});

// The whole-frame check: every layout marker detected in `image` (a full
// frame) is compared, by its id, with where `expected` (the markers the
// camera's model puts in its view) says it is. Displaced also when
// min_markers or more markers the model does not see are found instead
// (strangers), or when none of markers_per_check or more expected markers
// is anywhere (blind: turned away, covered).
MarkerCheck find_markers_anywhere(const cv::Mat& image, const std::vector<ExpectedMarker>& expected,
                                  const MarkerLayout& layout, const MarkerCheckOptions& options = {});

class MarkerWatch {
 public:
  // `cameras`: each camera's believed model (calibration, or a virtual
  // camera's configured geometry). Throws CalibrationError naming the
  // option for a bad one, or a layout marker not in its dictionary.
  MarkerWatch(MarkerLayout layout, std::vector<tracker::CameraModel> cameras, MarkerCheckOptions options = {});

  // The camera to check at t_s (nullopt: none is due). Cameras that expect
  // fewer than min_markers markers, or already reported, are never due.
  std::optional<size_t> due(double t_s);
  // The markers the camera's current check looks for (the next
  // markers_per_check of those in its view, in turn, so a marker a robot
  // stands on does not keep a check from seeing the others).
  const std::vector<ExpectedMarker>& expected(size_t camera) const { return cameras_.at(camera).batch; }
  // What to capture for the camera's current check: marker_rois(expected),
  // or the whole frame when the check is a whole-frame search.
  std::vector<cv::Rect> rois(size_t camera) const;
  bool searching_whole_frame(size_t camera) const { return cameras_.at(camera).whole_frame; }
  // All the markers in the camera's view.
  const std::vector<ExpectedMarker>& in_view(size_t camera) const { return cameras_.at(camera).expected; }
  // Records a check of `camera`; returns the fault's text the first time the
  // camera is found moved ("camera CAM moved: its floor markers are N px
  // from where its calibration puts them ...", "camera CAM moved: ... where
  // its calibration puts none", "camera CAM moved or covered: none of its N
  // floor markers ..."), nullopt otherwise.
  std::optional<std::string> record(size_t camera, const MarkerCheck& check);
  // Checks `camera` in `frame` (a capture of rois(camera)) and records it.
  std::optional<std::string> check(size_t camera, const tracker::Frame& frame);
  const MarkerCheck& last(size_t camera) const { return cameras_.at(camera).last; }
  // Cameras whose position the markers cannot check, and why (for the log).
  std::vector<std::string> unchecked() const;
  const MarkerLayout& layout() const { return layout_; }

 private:
  struct Camera {
    std::string id;
    std::vector<ExpectedMarker> expected;
    std::vector<ExpectedMarker> batch;  // this check's
    cv::Size size;
    size_t next_marker = 0;
    MarkerCheck last;
    int displaced_in_row = 0;
    int inconclusive_in_row = 0;
    bool whole_frame = false;  // the current check searches the whole frame
    bool reported = false;
  };
  std::string fault_text(const Camera& c, const MarkerCheck& check) const;

  MarkerLayout layout_;
  MarkerCheckOptions options_;
  std::vector<Camera> cameras_;
  size_t next_camera_ = 0;
  double next_check_s_ = 0;
};

}  // namespace mint::tracker::calibrate
