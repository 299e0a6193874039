#include "tracker/calibrate/marker_floor.hpp"

#include <cmath>
#include <vector>

#include <opencv2/aruco.hpp>
#include <opencv2/imgproc.hpp>

namespace mint::tracker::calibrate {

cv::Matx33d arena_to_floor_px(double arena_height_in, double px_per_in) {
  return cv::Matx33d(px_per_in, 0, -0.5, 0, -px_per_in, arena_height_in * px_per_in - 0.5, 0, 0, 1);
}

cv::Mat draw_marker_floor(const MarkerLayout& layout, double arena_width_in, double arena_height_in, double px_per_in) {
  if (!(arena_width_in > 0) || !(arena_height_in > 0) || !(px_per_in > 0))
    throw CalibrationError("marker floor: arena size and resolution must be positive");
  const cv::Size size(static_cast<int>(std::ceil(arena_width_in * px_per_in)),
                      static_cast<int>(std::ceil(arena_height_in * px_per_in)));
  cv::Mat floor(size, CV_8UC1, cv::Scalar(255));
  const auto dictionary = cv::aruco::getPredefinedDictionary(aruco_dictionary_id(layout.dictionary));
  const int cells = dictionary->markerSize + 2;  // data bits plus the black border
  const int marker_px = cells * 16;
  const cv::Matx33d to_floor = arena_to_floor_px(arena_height_in, px_per_in);
  for (const auto& [id, corners] : layout.corners_in) {
    if (id >= dictionary->bytesList.rows)
      throw CalibrationError("marker id " + std::to_string(id) + " is not in " + layout.dictionary);
    cv::Mat marker;
    cv::aruco::drawMarker(dictionary, id, marker_px, marker, 1);
    // Outer pixel edges of the marker image -> its arena corners.
    const float e = static_cast<float>(marker_px) - 0.5f;
    const cv::Point2f src[4] = {{-0.5f, -0.5f}, {e, -0.5f}, {e, e}, {-0.5f, e}};
    cv::Point2f dst[4];
    for (int k = 0; k < 4; ++k) {
      const cv::Vec3d p = to_floor * cv::Vec3d(corners[k].x, corners[k].y, 1.0);
      dst[k] = cv::Point2f(static_cast<float>(p[0] / p[2]), static_cast<float>(p[1] / p[2]));
    }
    // Work only on the marker's bounding box of the floor.
    const cv::Rect box = cv::boundingRect(std::vector<cv::Point2f>(dst, dst + 4)) & cv::Rect(cv::Point(0, 0), size);
    if (box.empty()) continue;  // entirely off the arena
    for (auto& d : dst) d -= cv::Point2f(static_cast<float>(box.x), static_cast<float>(box.y));
    const cv::Mat m = cv::getPerspectiveTransform(src, dst);
    cv::Mat warped, coverage;
    cv::warpPerspective(marker, warped, m, box.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(255));
    cv::warpPerspective(cv::Mat(marker.size(), CV_8UC1, cv::Scalar(255)), coverage, m, box.size(), cv::INTER_LINEAR,
                        cv::BORDER_CONSTANT, cv::Scalar(0));
    // Blend by coverage so marker edges stay anti-aliased on the floor.
    cv::Mat region = floor(box), f32, w32, c32;
    region.convertTo(f32, CV_32F);
    warped.convertTo(w32, CV_32F);
    coverage.convertTo(c32, CV_32F, 1.0 / 255);
    const cv::Mat blended = f32.mul(1.0 - c32) + w32.mul(c32);
    blended.convertTo(region, CV_8U);
  }
  return floor;
}

}  // namespace mint::tracker::calibrate
