#pragma once
// Camera model: image pixels <-> arena inches through a homography, with
// optional lens distortion (OpenCV's k1 k2 p1 p2 [k3] model). Pixel
// convention everywhere: OpenCV's, pixel centres at integer coordinates,
// x right, y down; the image spans [-0.5, W - 0.5) x [-0.5, H - 0.5).
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "mint/geometry.hpp"

namespace mint::tracker {

class CameraModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct LensDistortion {
  cv::Matx33d camera_matrix = cv::Matx33d::eye();
  std::vector<double> coefficients;  // k1 k2 p1 p2 [k3]
};

class CameraModel {
 public:
  // image_to_arena maps *undistorted* pixels to arena inches. Throws
  // CameraModelError naming the camera when the homography is singular or
  // not finite, or the distortion parameters are malformed.
  CameraModel(std::string id, cv::Size size, const cv::Matx33d& image_to_arena,
              std::optional<LensDistortion> lens = std::nullopt);

  const std::string& id() const { return id_; }
  cv::Size size() const { return size_; }
  const cv::Matx33d& image_to_arena_homography() const { return h_; }
  const std::optional<LensDistortion>& lens() const { return lens_; }

  // Captured (distorted) pixels -> arena inches.
  std::vector<cv::Point2d> image_to_arena(const std::vector<cv::Point2f>& px) const;
  std::vector<cv::Point2d> image_to_arena(const std::vector<cv::Point2d>& px) const;
  Point2 image_to_arena(cv::Point2d px) const;
  // Arena inches -> captured pixels; nullopt for a point the camera cannot
  // image (behind it / beyond its horizon). Not clipped to the image.
  std::optional<cv::Point2d> arena_to_image(const Point2& p) const;
  std::vector<std::optional<cv::Point2d>> arena_to_image(const std::vector<Point2>& points) const;
  // Undistorted pixels -> captured pixels (identity without a lens model).
  std::vector<cv::Point2d> distort(const std::vector<cv::Point2d>& ideal_px) const;

  bool sees(const Point2& p, double margin_px = 0) const;
  // Bounding rectangle (clipped to the image) of an arena disc; empty when
  // the camera does not see any of it.
  cv::Rect roi_for_disc(const Point2& centre, double radius_in) const;
  // Bounding rectangle (clipped to the image) of arena points; empty when
  // none of them can be imaged or the box misses the image.
  cv::Rect roi_for_points(const std::vector<Point2>& points) const;
  // The arena polygon the image covers (its border, sampled along each edge).
  Polygon footprint(int samples_per_edge = 8) const;
  // Ground resolution (px per inch) around an arena point.
  double px_per_in_at(const Point2& p) const;

 private:
  std::string id_;
  cv::Size size_;
  cv::Matx33d h_;      // undistorted px -> arena
  cv::Matx33d h_inv_;  // arena -> undistorted px
  double visible_sign_ = 1.0;
  std::optional<LensDistortion> lens_;
  cv::Mat lens_k_, lens_d_;
};

// Captured (distorted) pixels -> undistorted pixels (cv::undistortPoints,
// iterated to convergence).
std::vector<cv::Point2d> undistort_image_points(const std::vector<cv::Point2d>& px, const LensDistortion& lens);

// Where a virtual (or planned) camera hangs: the arena point under the image
// centre, ground resolution there, rotation about the optical axis, and a
// tilt of the optical axis from vertical (towards the image's top edge).
struct CameraPose {
  Point2 center_in;
  double px_per_in = 8.89;
  double yaw_deg = 0.0;  // CCW rotation of the image x axis from arena +x
  double tilt_deg = 0.0;
  double height_in = 100.0;  // lens above the floor (perspective strength)
  cv::Size size{640, 480};
};

// The true homography (undistorted image px -> arena inches) of a pinhole
// camera at that pose. Throws CameraModelError for an impossible pose.
cv::Matx33d homography_from_pose(const CameraPose& pose);

}  // namespace mint::tracker
