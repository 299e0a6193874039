#include "view/camera_image.hpp"

#include <algorithm>
#include <cstdio>
#include <stdexcept>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "tracker/jpeg_codec.hpp"

namespace mint::view {

std::string camera_jpeg(const agent::CameraRois& rois) {
  if (rois.frame_width <= 0 || rois.frame_height <= 0)
    throw std::invalid_argument("camera image: no frame size (" + std::to_string(rois.frame_width) + " x " +
                                std::to_string(rois.frame_height) + ")");
  cv::Mat frame(rois.frame_height, rois.frame_width, CV_8UC3, cv::Scalar(24, 24, 24));
  const cv::Rect whole(0, 0, rois.frame_width, rois.frame_height);
  for (const auto& roi : rois.rois) {
    const cv::Rect rect(roi.x, roi.y, roi.width, roi.height);
    const std::string name = "ROI of " + roi.robot_id + " in " + roi.camera_id;
    if ((rect & whole) != rect) throw std::invalid_argument(name + " lies outside the frame");
    if (!roi.bgr.empty()) {
      if (roi.bgr.size() != static_cast<std::size_t>(roi.width) * roi.height * 3)
        throw std::invalid_argument(name + ": " + std::to_string(roi.bgr.size()) + " bytes of pixels for " +
                                    std::to_string(roi.width) + " x " + std::to_string(roi.height));
      cv::Mat(roi.height, roi.width, CV_8UC3, const_cast<unsigned char*>(roi.bgr.data())).copyTo(frame(rect));
    }
  }
  // Outlines and features over every ROI's pixels, so overlapping ROIs hide none.
  for (const auto& roi : rois.rois) {
    const cv::Rect rect(roi.x, roi.y, roi.width, roi.height);
    cv::rectangle(frame, rect, cv::Scalar(0, 200, 255), 1);
    for (const auto& p : roi.matched_px)
      cv::circle(frame, cv::Point2d(p.x, p.y), 4, cv::Scalar(40, 220, 40), 2, cv::LINE_AA);
    char label[160];
    std::snprintf(label, sizeof label, "%s t=%.2f s, %zu matched", roi.robot_id.c_str(), roi.t_s,
                  roi.matched_px.size());
    cv::putText(frame, label, {rect.x, std::max(10, rect.y - 4)}, cv::FONT_HERSHEY_SIMPLEX, 0.4,
                cv::Scalar(0, 200, 255), 1, cv::LINE_AA);
  }
  const std::vector<std::uint8_t> jpeg = tracker::encode_jpeg(frame, 80);
  return std::string(jpeg.begin(), jpeg.end());
}

}  // namespace mint::view
