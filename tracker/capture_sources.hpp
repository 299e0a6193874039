#pragma once
// The frame sources that read real pixels through OpenCV's videoio and
// imgcodecs. Built into the plug-in libmint_opencv_io.so (see opencv_io.hpp);
// everything else reaches them through open_capture_source().
#include <cstdint>
#include <string>

#include <opencv2/videoio.hpp>

#include "tracker/frame_source.hpp"

namespace mint::tracker {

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

}  // namespace mint::tracker
