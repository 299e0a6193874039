#pragma once
// Camera calibration from floor markers: ArUco markers lying on the floor at
// surveyed arena positions are detected (subpixel corners) and each camera's
// mapping image pixels -> arena inches is fitted (RANSAC, then least-squares
// refinement of the reprojection error in pixels; optionally with radial
// lens distortion).
//
// Camera model (what CameraCalibration describes):
//   pixel --undistort(K, k1, k2)--> undistorted pixel --H--> arena inches
// With distortion off, K is unused and H maps raw pixels directly.
#include <array>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "mint/geometry.hpp"

namespace mint::tracker::calibrate {

class CalibrationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Which marker lies where. Corners are in ArUco order: the printed marker's
// top-left, top-right, bottom-right, bottom-left.
struct MarkerLayout {
  std::string dictionary = "DICT_4X4_50";  // an OpenCV predefined dictionary name
  std::map<int, std::array<Point2, 4>> corners_in;
};

// Corners of a square marker of edge `size_in` centred at `center`, whose
// printed "up" points along arena +y rotated CCW by `yaw_rad`.
std::array<Point2, 4> square_marker_corners(Point2 center, double size_in, double yaw_rad);

// Reads a layout file:
//   dictionary: DICT_4X4_50
//   markers:
//     - {id: 0, center_in: [12, 12], size_in: 6, yaw_deg: 0}
//     - {id: 1, corners_in: [[x,y],[x,y],[x,y],[x,y]]}
// Throws CalibrationError naming the file, line and field of a problem.
MarkerLayout load_marker_layout(const std::string& path);

// Resolves an OpenCV predefined dictionary by name ("DICT_4X4_50", ...).
// Throws CalibrationError for an unknown name.
int aruco_dictionary_id(const std::string& name);

struct LensDistortion {
  cv::Matx33d camera_matrix = cv::Matx33d::eye();  // nominal K (normalises radii)
  double k1 = 0.0;
  double k2 = 0.0;
};

struct CameraCalibration {
  std::string camera_id;
  std::string source;  // carried into the testbed file ("virtual", /dev/video0, ...)
  cv::Size image_size;
  cv::Matx33d image_to_arena = cv::Matx33d::eye();  // undistorted px -> inches
  std::optional<LensDistortion> distortion;
  int markers_seen = 0;      // known markers detected in the images
  int corners_used = 0;      // RANSAC inliers the final fit used
  int corners_rejected = 0;  // outliers (misplaced marker, bad detection)
  double rms_reprojection_px = 0.0;
  double max_reprojection_px = 0.0;
  double rms_error_in = 0.0;  // the same residuals measured on the floor
  // Detected corners sit this many pixels inside the true ones (subpixel
  // corner refinement on blurred L-corners); fitted, not part of the model.
  double corner_inset_px = 0.0;

  // Pixel -> arena inches / arena inches -> pixel through the full model.
  Point2 to_arena(const cv::Point2d& px) const;
  cv::Point2d to_image(const Point2& in) const;
};

struct CalibrationOptions {
  bool fit_distortion = false;
  double ransac_threshold_px = 3.0;
  int min_markers = 4;  // fewer known markers visible -> error
};

// A detected marker corner paired with its surveyed arena position.
struct CornerCorrespondence {
  cv::Point2d image_px;
  Point2 arena_in;
  Point2 marker_center_in;  // centre of the corner's marker (for the inset term)
  int marker_id = -1;
};

// Detects the layout's markers in one image (subpixel corners); markers not
// in the layout are ignored. Throws CalibrationError if the image is empty.
std::vector<CornerCorrespondence> detect_marker_corners(const cv::Mat& image, const MarkerLayout& layout);

// Fits one camera from correspondences gathered from one or more images of
// the same (fixed) camera. Throws CalibrationError when too few markers are
// visible or the fit is degenerate.
CameraCalibration fit_camera(const std::string& camera_id, cv::Size image_size,
                             const std::vector<CornerCorrespondence>& corners, const CalibrationOptions& options = {});

// Detection + fit for one camera from its images (all the same size).
CameraCalibration calibrate_camera(const std::string& camera_id, const std::vector<cv::Mat>& images,
                                   const MarkerLayout& layout, const CalibrationOptions& options = {});

}  // namespace mint::tracker::calibrate
