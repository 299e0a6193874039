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
#include <opencv2/videoio.hpp>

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
  // After a failed capture (a camera unplugged): gets the device again, so
  // that the next capture can answer. Throws FrameSourceError while it
  // cannot. Sources with nothing to reopen leave it to the next capture.
  virtual void reopen() {}
};

// Shared by the sources: crops a full frame into the ROIs of `rois`.
Frame crop_frame(const std::string& camera_id, uint64_t index, double t_s, const cv::Mat& full,
                 const std::vector<cv::Rect>& rois);

// V4L2 device ("/dev/video0" or "v4l2:0"), video file, or image sequence
// ("frames/img_%04d.png") through cv::VideoCapture. Frames must be
// `expected_size`, else FrameSourceError.
class CaptureSource final : public FrameSource {
 public:
  CaptureSource(std::string id, std::string uri, cv::Size expected_size);
  const std::string& id() const override { return id_; }
  cv::Size size() const override { return size_; }
  Frame capture(double t_s, const std::vector<cv::Rect>& rois) override;
  void reopen() override;

 private:
  void open();
  bool is_device() const;
  std::string id_, uri_;
  cv::Size size_;
  cv::VideoCapture capture_;
  uint64_t index_ = 0;
};

// One still image file, re-read on every capture (a camera replaced by a
// snapshot; also what a test points at a broken file).
class ImageFileSource final : public FrameSource {
 public:
  ImageFileSource(std::string id, std::string path, cv::Size expected_size);
  const std::string& id() const override { return id_; }
  cv::Size size() const override { return size_; }
  Frame capture(double t_s, const std::vector<cv::Rect>& rois) override;

 private:
  std::string id_, path_;
  cv::Size size_;
  uint64_t index_ = 0;
};

// Opens the source a testbed camera names: a V4L2 device, video file, image
// sequence pattern or still image. (Virtual cameras are built directly from
// a Scene: see virtual_camera.hpp.)
std::unique_ptr<FrameSource> open_capture_source(const std::string& id, const std::string& uri, cv::Size expected_size);

}  // namespace mint::tracker
