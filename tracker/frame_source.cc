#include "tracker/frame_source.hpp"

#include <algorithm>
#include <cctype>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace mint::tracker {

namespace {

std::string size_text(cv::Size s) { return std::to_string(s.width) + "x" + std::to_string(s.height); }

cv::Mat to_bgr(const cv::Mat& m) {
  if (m.type() == CV_8UC3) return m;
  cv::Mat out;
  if (m.type() == CV_8UC1)
    cv::cvtColor(m, out, cv::COLOR_GRAY2BGR);
  else if (m.type() == CV_8UC4)
    cv::cvtColor(m, out, cv::COLOR_BGRA2BGR);
  else
    m.convertTo(out, CV_8U);
  return out.channels() == 3 ? out : to_bgr(out);
}

bool is_still_image(const std::string& uri) {
  if (uri.find('%') != std::string::npos) return false;
  std::string ext = uri.substr(uri.find_last_of('.') == std::string::npos ? uri.size() : uri.find_last_of('.'));
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".bmp" || ext == ".tif" || ext == ".tiff" ||
         ext == ".pgm" || ext == ".ppm";
}

}  // namespace

Frame crop_frame(const std::string& camera_id, uint64_t index, double t_s, const cv::Mat& full,
                 const std::vector<cv::Rect>& rois) {
  Frame f;
  f.camera_id = camera_id;
  f.index = index;
  f.time_s = t_s;
  f.size = full.size();
  const cv::Rect all(0, 0, full.cols, full.rows);
  if (rois.empty()) {
    f.rois.push_back(all);
    f.images.push_back(full);
    return f;
  }
  for (const auto& r : rois) {
    const cv::Rect c = r & all;
    if (c.empty()) continue;
    f.rois.push_back(c);
    f.images.push_back(full(c));
  }
  return f;
}

CaptureSource::CaptureSource(std::string id, std::string uri, cv::Size expected_size)
    : id_(std::move(id)), uri_(std::move(uri)), size_(expected_size) {
  open();
}

bool CaptureSource::is_device() const { return uri_.rfind("/dev/video", 0) == 0 || uri_.rfind("v4l2:", 0) == 0; }

void CaptureSource::open() {
  bool opened = false;
  capture_.release();
  if (uri_.rfind("v4l2:", 0) == 0) {
    const std::string num = uri_.substr(5);
    if (num.empty() || !std::all_of(num.begin(), num.end(), [](unsigned char c) { return std::isdigit(c); }))
      throw FrameSourceError("camera '" + id_ + "': '" + uri_ + "' is not v4l2:<index>");
    opened = capture_.open(std::stoi(num), cv::CAP_V4L2);
  } else if (uri_.rfind("/dev/video", 0) == 0) {
    opened = capture_.open(uri_, cv::CAP_V4L2);
  } else if (uri_.find('%') != std::string::npos) {
    opened = capture_.open(uri_, cv::CAP_IMAGES);  // OpenCV's own sequence reader
  } else {
    opened = capture_.open(uri_, cv::CAP_ANY);
  }
  if (!opened) throw FrameSourceError("camera '" + id_ + "': cannot open '" + uri_ + "'");
  if (is_device()) {
    capture_.set(cv::CAP_PROP_FOURCC, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'));
    capture_.set(cv::CAP_PROP_FRAME_WIDTH, size_.width);
    capture_.set(cv::CAP_PROP_FRAME_HEIGHT, size_.height);
  }
}

void CaptureSource::reopen() { open(); }

Frame CaptureSource::capture(double t_s, const std::vector<cv::Rect>& rois) {
  cv::Mat full;
  if (!capture_.read(full) || full.empty())
    throw FrameSourceError("camera '" + id_ + "' (" + uri_ + "): no frame (device gone or end of stream)");
  if (full.size() != size_)
    throw FrameSourceError("camera '" + id_ + "' (" + uri_ + "): frame is " + size_text(full.size()) + ", expected " +
                           size_text(size_));
  Frame f = crop_frame(id_, index_++, t_s, to_bgr(full), rois);
  if (is_device()) {
    // V4L2: the buffer's timestamp (0 where the driver gives none: then
    // only the pixels can show a repeated frame).
    const double ms = capture_.get(cv::CAP_PROP_POS_MSEC);
    if (ms > 0) f.stamped = true, f.stamp_s = ms / 1000.0;
  } else {
    // A file's frame position: the frame just read.
    const double next = capture_.get(cv::CAP_PROP_POS_FRAMES);
    if (next >= 1) f.stamped = true, f.index = static_cast<uint64_t>(next) - 1;
  }
  return f;
}

ImageFileSource::ImageFileSource(std::string id, std::string path, cv::Size expected_size)
    : id_(std::move(id)), path_(std::move(path)), size_(expected_size) {}

Frame ImageFileSource::capture(double t_s, const std::vector<cv::Rect>& rois) {
  const cv::Mat full = cv::imread(path_, cv::IMREAD_COLOR);
  if (full.empty())
    throw FrameSourceError("camera '" + id_ + "': cannot read image '" + path_ + "' (missing or not an image)");
  if (full.size() != size_)
    throw FrameSourceError("camera '" + id_ + "': image '" + path_ + "' is " + size_text(full.size()) + ", expected " +
                           size_text(size_));
  return crop_frame(id_, index_++, t_s, full, rois);
}

std::unique_ptr<FrameSource> open_capture_source(const std::string& id, const std::string& uri,
                                                 cv::Size expected_size) {
  if (uri.empty() || uri == "virtual")
    throw FrameSourceError("camera '" + id + "': '" + (uri.empty() ? std::string("(empty)") : uri) +
                           "' is not a capture source (virtual cameras need a Scene)");
  if (is_still_image(uri)) return std::make_unique<ImageFileSource>(id, uri, expected_size);
  return std::make_unique<CaptureSource>(id, uri, expected_size);
}

}  // namespace mint::tracker
