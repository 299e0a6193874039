#include "tracker/frame_source.hpp"

namespace mint::tracker {

std::vector<cv::Rect> delivered_rois(const std::vector<cv::Rect>& rois, cv::Size size) {
  const cv::Rect all(cv::Point(0, 0), size);
  if (rois.empty()) return {all};
  std::vector<cv::Rect> clipped;
  for (const auto& r : rois)
    if (const cv::Rect c = r & all; !c.empty()) clipped.push_back(c);
  return clipped;
}

Frame crop_frame(const std::string& camera_id, uint64_t index, double t_s, const cv::Mat& full,
                 const std::vector<cv::Rect>& rois) {
  Frame f;
  f.camera_id = camera_id;
  f.index = index;
  f.time_s = t_s;
  f.size = full.size();
  f.rois = delivered_rois(rois, f.size);
  for (const auto& r : f.rois) f.images.push_back(full(r));
  return f;
}

}  // namespace mint::tracker
