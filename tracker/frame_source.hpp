#pragma once
// Frame sources: where camera pixels come from. One capture per camera per
// tracking cycle; the caller says which ROIs it needs (an empty list means
// the whole frame), so a virtual camera renders only those.
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace mint::tracker {

// Any failure to deliver a frame; the message names the camera (and file).
class FrameSourceError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Frame {
  std::string camera_id;
  uint64_t index = 0;   // capture counter of this source
  double time_s = 0.0;  // capture time (injected clock)
  // Whether `index` (and `stamp_s`, when >= 0) come from the source itself
  // (a renderer's frame counter, a video's frame position, a V4L2 buffer
  // timestamp): a frame delivered again then repeats them. False: only
  // this process counted, and only the pixels show a repeat (a still image,
  // a device without timestamps). See tracker/camera_health.hpp.
  bool stamped = false;
  double stamp_s = -1;          // the source's own capture timestamp; -1: none
  cv::Size size;                // full frame size
  std::vector<cv::Rect> rois;   // what `images` hold (clipped to the frame)
  std::vector<cv::Mat> images;  // BGR CV_8UC3, one per ROI
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  virtual const std::string& id() const = 0;
  virtual cv::Size size() const = 0;
  // Captures the frame of time t (seconds on the injected clock) and returns
  // the requested ROIs clipped to the frame (empty ones dropped); no ROIs ->
  // one ROI, the whole frame. Throws FrameSourceError.
  virtual Frame capture(double t_s, const std::vector<cv::Rect>& rois) = 0;
  // The same capture in parts, for a caller that spreads the ROIs of every
  // camera over its threads: begin_capture() decides the frame (index, time,
  // the clipped ROIs; it throws what capture() would) and returns it either
  // complete (images.size() == rois.size()) or with no images, which the
  // caller then fills, images[i] = render_part(frame, i) for every ROI i
  // (images may be sized beforehand, the ones to render left empty).
  // render_part may run for different ROIs of the frame at once, and while
  // other sources render theirs; begin_capture is never called meanwhile.
  // The pixels are those capture() delivers. Default: capture(), complete.
  virtual Frame begin_capture(double t_s, const std::vector<cv::Rect>& rois) { return capture(t_s, rois); }
  virtual cv::Mat render_part(const Frame& frame, size_t i) { return frame.images.at(i); }
  // After a failed capture (a camera unplugged): gets the device again, so
  // that the next capture can answer. Throws FrameSourceError while it
  // cannot. Sources with nothing to reopen leave it to the next capture.
  virtual void reopen() {}
};

// The ROIs a source delivers when asked for `rois` (FrameSource::capture's
// contract, one place for it): each clipped to a frame of `size`, the empty
// ones dropped; none asked means the whole frame.
std::vector<cv::Rect> delivered_rois(const std::vector<cv::Rect>& rois, cv::Size size);

// Shared by the sources: crops a full frame into the ROIs of `rois`.
Frame crop_frame(const std::string& camera_id, uint64_t index, double t_s, const cv::Mat& full,
                 const std::vector<cv::Rect>& rois);

// Opens the source a testbed camera names: a V4L2 device, video file, image
// sequence pattern or still image (tracker/capture_sources.hpp, through the
// OpenCV I/O plug-in: see opencv_io.hpp). Virtual cameras are built directly
// from a Scene: see virtual_camera.hpp.
std::unique_ptr<FrameSource> open_capture_source(const std::string& id, const std::string& uri, cv::Size expected_size);

}  // namespace mint::tracker
