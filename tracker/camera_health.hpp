#pragma once
// Camera health: which cameras the tracker may believe this cycle.
//
// * Frozen: a camera that delivers the same frame again. A stamped source
//   (Frame::stamped: a renderer, a video's frame position, a V4L2 buffer
//   timestamp) shows it by an index or stamp that does not advance; an
//   unstamped one (a still image, a device without timestamps) only by its
//   pixels: an ROI identical to the overlapping part of the last frame. A
//   live sensor's noise differs frame to frame, so an idle scene is never
//   identical; a stamped source is compared by pixels only where a robot is
//   commanded to move (a noise-free virtual camera may repeat an idle view).
//   A repeated frame is left out at once; the camera is usable again with
//   its first new frame.
// * Unplugged: a capture that threw. The camera is not asked again until
//   `reopen_every_s` has passed; then it is reopened (FrameSource::reopen)
//   and rejoins with its first frame.
// * Moved: the same parked robot seen more than `disagree_in` apart by two
//   cameras on `disagreements_to_report` rescans in a row. The camera that
//   moved is the one whose view left where the cameras last agreed the
//   robot was (or the odd one out of three); it is left out from then on.
//   When neither can be told (two cameras, no agreed place yet) both are
//   named and both stay in. Or found by its floor markers (report_moved,
//   tracker/calibrate/marker_check.hpp), which needs no other camera.
// Every change of state is a CameraNotice for the agent's event log.
// Not thread-safe (the tracker calls it between its parallel steps).
#include <cstddef>
#include <map>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "mint/geometry.hpp"
#include "tracker/frame_source.hpp"

namespace mint::tracker {

struct CameraHealthOptions {
  double reopen_every_s = 2.0;      // an unplugged camera is tried again this often
  double disagree_in = 1.5;         // two views of one parked robot further apart: a camera has moved
  int disagreements_to_report = 2;  // consecutive disagreeing rescans before a camera is called moved
  int min_overlap_px = 256;         // pixels two ROIs must share to compare their content
};

enum class CameraState { Ok, Frozen, Unplugged, Moved };
const char* camera_state_name(CameraState state);

// A change worth a line in the event log, naming the camera.
struct CameraNotice {
  double t_s = 0.0;
  std::string camera_id;
  CameraState state = CameraState::Ok;  // the new state (Ok: the camera is back)
  std::string detail;                   // human-readable, names the camera
};

// One camera's own fit of a robot (its features alone).
struct CameraView {
  size_t camera = 0;
  Point2 position;
  int inliers = 0;
};

class CameraHealth {
 public:
  // Throws std::invalid_argument naming the option for a bad one.
  explicit CameraHealth(std::vector<std::string> camera_ids = {}, CameraHealthOptions options = {});

  // Unplugged cameras are asked again only when reopen is due.
  bool should_capture(size_t camera, double t_s) const;
  // Unplugged and asked again now: the caller reopens the source first.
  bool reopen_due(size_t camera, double t_s) const;
  void capture_failed(size_t camera, double t_s, const std::string& error);
  // A frame delivered at t_s. `moving` are the ROIs (frame pixels) of
  // robots commanded to move. Returns why the frame is a repeat (then the
  // caller leaves it out), empty when it is new.
  std::string check_frame(size_t camera, double t_s, const Frame& frame, const std::vector<cv::Rect>& moving);
  // The views of one parked robot from the cameras that saw it (two or more).
  void compare_views(double t_s, const std::string& robot, const std::vector<CameraView>& views);
  // Moved, found by another check (its floor markers away from where its
  // calibration puts them): left out from then on, like a disagreeing camera.
  void report_moved(size_t camera, double t_s, const std::string& detail) {
    set_state(camera, t_s, CameraState::Moved, detail);
  }
  // A robot that moved (or was moved): where cameras last agreed it was no longer holds.
  void forget_place(const std::string& robot) { agreed_.erase(robot); }

  CameraState state(size_t camera) const { return cameras_.at(camera).state; }
  // May its pixels go into a fit (not frozen, not moved)?
  bool trusted(size_t camera) const;
  // Why not, for a track's reason; empty when trusted.
  const std::string& why_not(size_t camera) const { return cameras_.at(camera).why; }
  std::vector<CameraNotice> take_notices();

 private:
  struct Camera {
    std::string id;
    CameraState state = CameraState::Ok;
    std::string why;  // the state's detail
    bool seen = false;
    bool frozen_by_pixels = false;  // frozen because its pixels repeated: only new pixels clear it
    uint64_t index = 0;
    double stamp_s = -1;
    std::vector<cv::Rect> rects;  // the last new frame's ROIs and pixels
    std::vector<cv::Mat> images;
    double failed_at_s = 0;
    double next_reopen_s = 0;
  };
  void set_state(size_t camera, double t_s, CameraState state, const std::string& detail);
  std::string repeated_stamp(const Camera& c, const Frame& frame) const;
  std::string repeated_pixels(const Camera& c, const Frame& frame, const std::vector<cv::Rect>* only) const;
  void mark_moved(double t_s, const std::string& robot, size_t camera, double off_in, const std::string& other);

  std::vector<Camera> cameras_;
  CameraHealthOptions options_;
  std::map<std::string, Point2> agreed_;    // per parked robot: where its views last agreed
  std::map<std::string, int> disagreeing_;  // per parked robot: rescans in a row that disagreed
  std::vector<CameraNotice> notices_;
};

}  // namespace mint::tracker
