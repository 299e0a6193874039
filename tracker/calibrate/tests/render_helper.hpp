#pragma once
// Test-only: a camera image of the marker floor through a known homography
// (and optional lens distortion), rendered supersampled then averaged down.
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "tracker/calibrate/calibration.hpp"
#include "tracker/calibrate/marker_floor.hpp"

namespace mint::tracker::calibrate::testing {

// Arena -> pixel homography of an overhead camera centred on `center`,
// `px_per_in` ground resolution, rotated by `yaw_deg`, with a slight
// projective term (a tilted camera).
inline cv::Matx33d overhead_camera(Point2 center, double px_per_in, double yaw_deg, double tilt = 0.0,
                                   cv::Size size = {640, 480}) {
  const double a = yaw_deg * kPi / 180.0;
  const double c = std::cos(a), s = std::sin(a);
  // Arena (x right, y up) -> image (x right, y down), centred.
  const cv::Matx33d shift(1, 0, -center.x, 0, 1, -center.y, 0, 0, 1);
  const cv::Matx33d rot_scale(px_per_in * c, px_per_in * s, 0, px_per_in * s, -px_per_in * c, 0, 0, 0, 1);
  const cv::Matx33d persp(1, 0, 0, 0, 1, 0, tilt, 0.5 * tilt, 1);
  const cv::Matx33d to_centre(1, 0, 0.5 * (size.width - 1), 0, 1, 0.5 * (size.height - 1), 0, 0, 1);
  return to_centre * persp * rot_scale * shift;
}

// OpenCV's default of 5 iterations is not enough for strong barrel distortion.
inline const cv::TermCriteria kExactUndistort(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-12);

struct FloorTexture {
  cv::Mat image;
  double height_in = 0;
  double px_per_in = 0;
};

inline FloorTexture marker_floor(const MarkerLayout& layout, double width_in, double height_in, double px_per_in = 24) {
  return {draw_marker_floor(layout, width_in, height_in, px_per_in), height_in, px_per_in};
}

// Renders `size` pixels; `lens` (optional) distorts the view radially.
inline cv::Mat render_view(const FloorTexture& floor, const cv::Matx33d& arena_to_px, cv::Size size,
                           const LensDistortion* lens = nullptr, int supersample = 3) {
  const int k = supersample;
  const cv::Size big(size.width * k, size.height * k);
  // Supersampled pixel -> camera pixel: centre of sub-pixel.
  const cv::Matx33d sub_to_px(1.0 / k, 0, 0.5 / k - 0.5, 0, 1.0 / k, 0.5 / k - 0.5, 0, 0, 1);
  const cv::Matx33d px_to_floor = arena_to_floor_px(floor.height_in, floor.px_per_in) * arena_to_px.inv();
  cv::Mat big_img;
  if (!lens) {
    cv::warpPerspective(floor.image, big_img, px_to_floor * sub_to_px, big, cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                        cv::BORDER_CONSTANT, cv::Scalar(128));
  } else {
    std::vector<cv::Point2f> sub;
    sub.reserve(static_cast<size_t>(big.area()));
    for (int y = 0; y < big.height; ++y)
      for (int x = 0; x < big.width; ++x)
        sub.emplace_back(static_cast<float>((x + 0.5) / k - 0.5), static_cast<float>((y + 0.5) / k - 0.5));
    std::vector<cv::Point2f> undist;
    cv::undistortPoints(sub, undist, lens->camera_matrix, cv::Vec4d(lens->k1, lens->k2, 0, 0), cv::noArray(),
                        lens->camera_matrix, kExactUndistort);
    std::vector<cv::Point2f> on_floor;
    cv::perspectiveTransform(undist, on_floor, cv::Mat(px_to_floor));
    cv::Mat map(big, CV_32FC2, on_floor.data());
    cv::remap(floor.image, big_img, map, cv::noArray(), cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(128));
  }
  cv::Mat out;
  cv::resize(big_img, out, size, 0, 0, cv::INTER_AREA);
  return out;
}

inline cv::Mat add_noise(const cv::Mat& img, double sigma, unsigned seed) {
  cv::RNG rng(seed);
  cv::Mat noise(img.size(), CV_32F), f;
  rng.fill(noise, cv::RNG::NORMAL, 0, sigma);
  img.convertTo(f, CV_32F);
  cv::Mat out;
  cv::Mat(f + noise).convertTo(out, CV_8U);
  return out;
}

// A grid of `cols` x `rows` markers of edge `size_in` spanning the rectangle.
inline MarkerLayout marker_grid(Point2 lo, Point2 hi, int cols, int rows, double size_in, int first_id = 0,
                                double yaw_step_deg = 0) {
  MarkerLayout layout;
  int id = first_id;
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      const Point2 centre{lo.x + (hi.x - lo.x) * (c + 0.5) / cols, lo.y + (hi.y - lo.y) * (r + 0.5) / rows};
      layout.corners_in[id] = square_marker_corners(centre, size_in, (id * yaw_step_deg) * kPi / 180.0);
      ++id;
    }
  return layout;
}

}  // namespace mint::tracker::calibrate::testing
