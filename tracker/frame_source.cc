#include "tracker/frame_source.hpp"

namespace mint::tracker {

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

}  // namespace mint::tracker
