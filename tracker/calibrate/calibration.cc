#include "tracker/calibrate/calibration.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <unsupported/Eigen/NonLinearOptimization>
#include <unsupported/Eigen/NumericalDiff>
#include <opencv2/aruco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <yaml-cpp/yaml.h>

#include "tracker/sift_features.hpp"

namespace mint::tracker::calibrate {
namespace {

struct NamedDictionary {
  const char* name;
  cv::aruco::PREDEFINED_DICTIONARY_NAME id;
};

constexpr NamedDictionary kDictionaries[] = {
    {"DICT_4X4_50", cv::aruco::DICT_4X4_50},
    {"DICT_4X4_100", cv::aruco::DICT_4X4_100},
    {"DICT_4X4_250", cv::aruco::DICT_4X4_250},
    {"DICT_4X4_1000", cv::aruco::DICT_4X4_1000},
    {"DICT_5X5_50", cv::aruco::DICT_5X5_50},
    {"DICT_5X5_100", cv::aruco::DICT_5X5_100},
    {"DICT_5X5_250", cv::aruco::DICT_5X5_250},
    {"DICT_5X5_1000", cv::aruco::DICT_5X5_1000},
    {"DICT_6X6_50", cv::aruco::DICT_6X6_50},
    {"DICT_6X6_100", cv::aruco::DICT_6X6_100},
    {"DICT_6X6_250", cv::aruco::DICT_6X6_250},
    {"DICT_6X6_1000", cv::aruco::DICT_6X6_1000},
    {"DICT_7X7_50", cv::aruco::DICT_7X7_50},
    {"DICT_7X7_100", cv::aruco::DICT_7X7_100},
    {"DICT_7X7_250", cv::aruco::DICT_7X7_250},
    {"DICT_7X7_1000", cv::aruco::DICT_7X7_1000},
    {"DICT_ARUCO_ORIGINAL", cv::aruco::DICT_ARUCO_ORIGINAL},
    {"DICT_APRILTAG_16h5", cv::aruco::DICT_APRILTAG_16h5},
    {"DICT_APRILTAG_25h9", cv::aruco::DICT_APRILTAG_25h9},
    {"DICT_APRILTAG_36h10", cv::aruco::DICT_APRILTAG_36h10},
    {"DICT_APRILTAG_36h11", cv::aruco::DICT_APRILTAG_36h11},
};

std::string where(const std::string& file, const YAML::Node& node) {
  std::ostringstream s;
  s << file << ":" << node.Mark().line + 1;
  return s.str();
}

Point2 read_point(const std::string& file, const YAML::Node& node, const char* field) {
  if (!node.IsSequence() || node.size() != 2)
    throw CalibrationError(where(file, node) + ": " + field + " must be [x, y] in inches");
  try {
    return {node[0].as<double>(), node[1].as<double>()};
  } catch (const YAML::Exception&) {
    throw CalibrationError(where(file, node) + ": " + field + " must hold two numbers");
  }
}

double read_number(const std::string& file, const YAML::Node& node, const char* field) {
  try {
    return node.as<double>();
  } catch (const YAML::Exception&) {
    throw CalibrationError(where(file, node) + ": " + field + " must be a number");
  }
}

cv::Point2d apply(const cv::Matx33d& h, double x, double y) {
  const cv::Vec3d p = h * cv::Vec3d(x, y, 1.0);
  return {p[0] / p[2], p[1] / p[2]};
}

// Forward lens model: undistorted pixel -> distorted pixel (radial k1, k2
// about the principal point, radii normalised by the nominal focal length).
cv::Point2d distort(const LensDistortion& d, const cv::Point2d& u) {
  const double fx = d.camera_matrix(0, 0), fy = d.camera_matrix(1, 1);
  const double cx = d.camera_matrix(0, 2), cy = d.camera_matrix(1, 2);
  const double xn = (u.x - cx) / fx, yn = (u.y - cy) / fy;
  const double r2 = xn * xn + yn * yn;
  const double s = 1.0 + d.k1 * r2 + d.k2 * r2 * r2;
  return {cx + fx * xn * s, cy + fy * yn * s};
}

cv::Point2d undistort(const LensDistortion& d, const cv::Point2d& px) {
  std::vector<cv::Point2d> in{px}, out;
  cv::undistortPoints(in, out, d.camera_matrix, cv::Vec4d(d.k1, d.k2, 0.0, 0.0), cv::noArray(), d.camera_matrix,
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 50, 1e-10));
  return out[0];
}

// Nominal intrinsics that only fix the scale of k1/k2: principal point at
// the image centre, focal length of a ~60 degree lens.
LensDistortion nominal_lens(cv::Size size) {
  LensDistortion d;
  const double f = 0.9 * size.width;
  d.camera_matrix = cv::Matx33d(f, 0, 0.5 * (size.width - 1), 0, f, 0.5 * (size.height - 1), 0, 0, 1);
  return d;
}

// Least-squares refinement of arena -> image: parameters are the homography
// (h22 fixed to 1) plus, optionally, k1 and k2. Residuals in pixels.
struct ReprojectionFunctor {
  using Scalar = double;
  using InputType = Eigen::VectorXd;
  using ValueType = Eigen::VectorXd;
  using JacobianType = Eigen::MatrixXd;
  enum { InputsAtCompileTime = Eigen::Dynamic, ValuesAtCompileTime = Eigen::Dynamic };

  const std::vector<CornerCorrespondence>* corners;
  LensDistortion lens;
  bool with_distortion;

  // Parameters: h00..h21 (8), the corner inset, then k1, k2.
  int inputs() const { return with_distortion ? 11 : 9; }
  int values() const { return static_cast<int>(corners->size() * 2); }

  static cv::Matx33d homography(const Eigen::VectorXd& p) {
    return cv::Matx33d(p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7], 1.0);
  }

  int operator()(const Eigen::VectorXd& p, Eigen::VectorXd& r) const {
    const cv::Matx33d g = homography(p);
    LensDistortion d = lens;
    if (with_distortion) {
      d.k1 = p[9];
      d.k2 = p[10];
    }
    const double inset = p[8];
    for (size_t i = 0; i < corners->size(); ++i) {
      const auto& c = (*corners)[i];
      cv::Point2d px = apply(g, c.arena_in.x, c.arena_in.y);
      cv::Point2d centre = apply(g, c.marker_center_in.x, c.marker_center_in.y);
      if (with_distortion) {
        px = distort(d, px);
        centre = distort(d, centre);
      }
      const cv::Point2d towards = centre - px;
      const double len = std::hypot(towards.x, towards.y);
      if (len > 1e-9) px += towards * (inset / len);
      r[2 * i] = px.x - c.image_px.x;
      r[2 * i + 1] = px.y - c.image_px.y;
    }
    return 0;
  }
};

}  // namespace

std::array<Point2, 4> square_marker_corners(Point2 center, double size_in, double yaw_rad) {
  const double h = 0.5 * size_in;
  const double c = std::cos(yaw_rad), s = std::sin(yaw_rad);
  const Point2 local[4] = {{-h, h}, {h, h}, {h, -h}, {-h, -h}};  // TL, TR, BR, BL
  std::array<Point2, 4> out;
  for (int i = 0; i < 4; ++i)
    out[i] = {center.x + c * local[i].x - s * local[i].y, center.y + s * local[i].x + c * local[i].y};
  return out;
}

int aruco_dictionary_id(const std::string& name) {
  for (const auto& d : kDictionaries)
    if (name == d.name) return d.id;
  std::string known;
  for (const auto& d : kDictionaries) known += std::string(known.empty() ? "" : ", ") + d.name;
  throw CalibrationError("unknown ArUco dictionary '" + name + "' (known: " + known + ")");
}

MarkerLayout load_marker_layout(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw CalibrationError(path + ": cannot read marker layout file");
  } catch (const YAML::Exception& e) {
    throw CalibrationError(path + ":" + std::to_string(e.mark.line + 1) + ": not valid YAML: " + e.msg);
  }
  if (!root.IsMap()) throw CalibrationError(path + ": marker layout must be a YAML mapping");
  MarkerLayout layout;
  if (const YAML::Node dict = root["dictionary"]) {
    if (!dict.IsScalar()) throw CalibrationError(where(path, dict) + ": dictionary must be a name like DICT_4X4_50");
    layout.dictionary = dict.as<std::string>();
    try {
      aruco_dictionary_id(layout.dictionary);
    } catch (const CalibrationError& e) {
      throw CalibrationError(where(path, dict) + ": " + e.what());
    }
  }
  const YAML::Node markers = root["markers"];
  if (!markers || !markers.IsSequence() || markers.size() == 0)
    throw CalibrationError(path + ": 'markers' must be a non-empty list");
  for (const YAML::Node& m : markers) {
    if (!m.IsMap() || !m["id"]) throw CalibrationError(where(path, m) + ": each marker needs an 'id'");
    int id = 0;
    try {
      id = m["id"].as<int>();
    } catch (const YAML::Exception&) {
      throw CalibrationError(where(path, m["id"]) + ": marker id must be an integer");
    }
    if (id < 0) throw CalibrationError(where(path, m["id"]) + ": marker id must be >= 0");
    if (layout.corners_in.count(id))
      throw CalibrationError(where(path, m) + ": marker id " + std::to_string(id) + " listed twice");
    std::array<Point2, 4> corners;
    if (m["corners_in"]) {
      const YAML::Node c = m["corners_in"];
      if (!c.IsSequence() || c.size() != 4)
        throw CalibrationError(where(path, c) + ": corners_in must list 4 [x, y] points");
      for (int i = 0; i < 4; ++i) corners[i] = read_point(path, c[i], "corners_in");
    } else if (m["center_in"] && m["size_in"]) {
      const Point2 center = read_point(path, m["center_in"], "center_in");
      const double size = read_number(path, m["size_in"], "size_in");
      if (!(size > 0)) throw CalibrationError(where(path, m["size_in"]) + ": size_in must be > 0");
      const double yaw = m["yaw_deg"] ? read_number(path, m["yaw_deg"], "yaw_deg") : 0.0;
      corners = square_marker_corners(center, size, yaw * kPi / 180.0);
    } else {
      throw CalibrationError(where(path, m) + ": marker " + std::to_string(id) +
                             " needs corners_in, or center_in and size_in");
    }
    layout.corners_in[id] = corners;
  }
  return layout;
}

std::vector<CornerCorrespondence> detect_marker_corners(const cv::Mat& image, const MarkerLayout& layout) {
  if (image.empty()) throw CalibrationError("calibration image is empty (unreadable file?)");
  const cv::Mat gray = mint::tracker::to_grayscale(image);
  const auto dictionary = cv::aruco::getPredefinedDictionary(aruco_dictionary_id(layout.dictionary));
  auto params = cv::aruco::DetectorParameters::create();
  params->cornerRefinementMethod = cv::aruco::CORNER_REFINE_SUBPIX;
  params->cornerRefinementWinSize = 4;
  params->cornerRefinementMinAccuracy = 0.01;
  params->cornerRefinementMaxIterations = 50;
  std::vector<std::vector<cv::Point2f>> found;
  std::vector<int> ids;
  cv::aruco::detectMarkers(gray, dictionary, found, ids, params);
  std::vector<CornerCorrespondence> out;
  for (size_t i = 0; i < ids.size(); ++i) {
    const auto it = layout.corners_in.find(ids[i]);
    if (it == layout.corners_in.end()) continue;
    Point2 centre;
    for (const auto& c : it->second) centre = {centre.x + 0.25 * c.x, centre.y + 0.25 * c.y};
    for (int k = 0; k < 4; ++k)
      out.push_back({cv::Point2d(found[i][k].x, found[i][k].y), it->second[k], centre, ids[i]});
  }
  return out;
}

Point2 CameraCalibration::to_arena(const cv::Point2d& px) const {
  const cv::Point2d u = distortion ? undistort(*distortion, px) : px;
  const cv::Point2d a = apply(image_to_arena, u.x, u.y);
  return {a.x, a.y};
}

cv::Point2d CameraCalibration::to_image(const Point2& in) const {
  const cv::Point2d u = apply(image_to_arena.inv(), in.x, in.y);
  return distortion ? distort(*distortion, u) : u;
}

namespace {

// The steps of fit_camera.

// How many distinct markers the corners show; refuses too few, or an image
// of unknown size.
int count_markers(const std::string& camera_id, cv::Size image_size, const std::vector<CornerCorrespondence>& corners,
                  const CalibrationOptions& options) {
  std::vector<int> markers;
  for (const auto& c : corners)
    if (std::find(markers.begin(), markers.end(), c.marker_id) == markers.end()) markers.push_back(c.marker_id);
  const int needed = std::max(options.min_markers, 1);
  if (static_cast<int>(markers.size()) < needed)
    throw CalibrationError("camera " + camera_id + ": " + std::to_string(markers.size()) +
                           " known markers visible, need at least " + std::to_string(needed));
  if (image_size.width <= 0 || image_size.height <= 0)
    throw CalibrationError("camera " + camera_id + ": image size unknown");
  return static_cast<int>(markers.size());
}

// RANSAC in the image (where the detection noise lives): the homography
// arena -> pixels into *g, and the corners consistent with it.
std::vector<CornerCorrespondence> ransac_inliers(const std::string& camera_id,
                                                 const std::vector<CornerCorrespondence>& corners,
                                                 const CalibrationOptions& options, cv::Matx33d* g) {
  std::vector<cv::Point2d> arena, image;
  for (const auto& c : corners) {
    arena.emplace_back(c.arena_in.x, c.arena_in.y);
    image.push_back(c.image_px);
  }
  // Lens distortion bends straight lines by a few pixels at the image edge,
  // which a plain homography cannot follow: be lenient first, then re-judge
  // every corner against the full model.
  const double first_threshold = options.ransac_threshold_px * (options.fit_distortion ? 4.0 : 1.0);
  std::vector<uchar> inlier_mask;
  const cv::Mat g0 = cv::findHomography(arena, image, cv::RANSAC, first_threshold, inlier_mask, 5000, 0.999);
  if (g0.empty()) throw CalibrationError("camera " + camera_id + ": marker corners are degenerate (collinear?)");
  std::vector<CornerCorrespondence> inliers;
  for (size_t i = 0; i < corners.size(); ++i)
    if (inlier_mask[i]) inliers.push_back(corners[i]);
  if (inliers.size() < 8)
    throw CalibrationError("camera " + camera_id + ": only " + std::to_string(inliers.size()) +
                           " consistent marker corners; check the layout file");
  cv::Mat g64;
  g0.convertTo(g64, CV_64F);
  *g = cv::Matx33d(g64.ptr<double>());
  return inliers;
}

// Levenberg-Marquardt over the model's parameters p, starting from the
// RANSAC homography; corners the refined model disagrees with are dropped
// from *inliers (which f reads) and the model refitted once.
Eigen::VectorXd refine(const std::string& camera_id, const ReprojectionFunctor& f, const cv::Matx33d& g,
                       const CalibrationOptions& options, std::vector<CornerCorrespondence>* inliers) {
  Eigen::VectorXd p(f.inputs());
  for (int i = 0; i < 8; ++i) p[i] = g(i / 3, i % 3) / g(2, 2);
  p[8] = 0.0;
  if (options.fit_distortion) p[9] = p[10] = 0.0;
  for (int round = 0; round < 2; ++round) {
    Eigen::NumericalDiff<ReprojectionFunctor> numeric(f);
    Eigen::LevenbergMarquardt<Eigen::NumericalDiff<ReprojectionFunctor>> lm(numeric);
    lm.parameters.maxfev = 4000;
    lm.parameters.xtol = 1e-12;
    lm.parameters.ftol = 1e-12;
    lm.minimize(p);
    for (int i = 0; i < p.size(); ++i)
      if (!std::isfinite(p[i])) throw CalibrationError("camera " + camera_id + ": refinement diverged");
    Eigen::VectorXd r(f.values());
    f(p, r);
    std::vector<CornerCorrespondence> kept;
    for (size_t i = 0; i < inliers->size(); ++i)
      if (std::hypot(r[2 * i], r[2 * i + 1]) <= options.ransac_threshold_px) kept.push_back((*inliers)[i]);
    if (kept.size() == inliers->size() || kept.size() < 8) break;
    *inliers = std::move(kept);
  }
  return p;
}

// The calibration the parameters describe (image -> arena, the lens).
CameraCalibration calibration_from(const std::string& camera_id, cv::Size image_size, const ReprojectionFunctor& f,
                                   const Eigen::VectorXd& p, bool fit_distortion) {
  CameraCalibration cal;
  cal.camera_id = camera_id;
  cal.image_size = image_size;
  const cv::Matx33d g_refined = ReprojectionFunctor::homography(p);
  if (std::abs(cv::determinant(g_refined)) < 1e-12)
    throw CalibrationError("camera " + camera_id + ": fitted homography is singular");
  cal.image_to_arena = g_refined.inv();
  cal.image_to_arena *= 1.0 / cal.image_to_arena(2, 2);
  if (fit_distortion) {
    LensDistortion d = f.lens;
    d.k1 = p[9];
    d.k2 = p[10];
    cal.distortion = d;
  }
  cal.corner_inset_px = p[8];
  return cal;
}

// The residuals of the corners used, in pixels and on the floor.
void score_residuals(const ReprojectionFunctor& f, const Eigen::VectorXd& p,
                     const std::vector<CornerCorrespondence>& inliers, CameraCalibration& cal) {
  Eigen::VectorXd r(f.values());
  f(p, r);
  double sum_px = 0, max_px = 0, sum_in = 0;
  for (size_t i = 0; i < inliers.size(); ++i) {
    const double e = std::hypot(r[2 * i], r[2 * i + 1]);
    sum_px += e * e;
    max_px = std::max(max_px, e);
    // The same residual on the floor: detected vs modelled corner.
    const cv::Point2d& seen = inliers[i].image_px;
    const double ein = distance(cal.to_arena(seen), cal.to_arena(seen + cv::Point2d(r[2 * i], r[2 * i + 1])));
    sum_in += ein * ein;
  }
  cal.rms_reprojection_px = std::sqrt(sum_px / inliers.size());
  cal.max_reprojection_px = max_px;
  cal.rms_error_in = std::sqrt(sum_in / inliers.size());
}

}  // namespace

CameraCalibration fit_camera(const std::string& camera_id, cv::Size image_size,
                             const std::vector<CornerCorrespondence>& corners, const CalibrationOptions& options) {
  const int markers = count_markers(camera_id, image_size, corners, options);
  cv::Matx33d g;
  std::vector<CornerCorrespondence> inliers = ransac_inliers(camera_id, corners, options, &g);
  const ReprojectionFunctor f{&inliers, nominal_lens(image_size), options.fit_distortion};
  const Eigen::VectorXd p = refine(camera_id, f, g, options, &inliers);
  CameraCalibration cal = calibration_from(camera_id, image_size, f, p, options.fit_distortion);
  cal.markers_seen = markers;
  cal.corners_used = static_cast<int>(inliers.size());
  cal.corners_rejected = static_cast<int>(corners.size() - inliers.size());
  score_residuals(f, p, inliers, cal);
  return cal;
}

CameraCalibration calibrate_camera(const std::string& camera_id, const std::vector<cv::Mat>& images,
                                   const MarkerLayout& layout, const CalibrationOptions& options) {
  if (images.empty()) throw CalibrationError("camera " + camera_id + ": no calibration images");
  std::vector<CornerCorrespondence> all;
  const cv::Size size = images.front().size();
  for (size_t i = 0; i < images.size(); ++i) {
    if (images[i].empty())
      throw CalibrationError("camera " + camera_id + ": image " + std::to_string(i + 1) + " is empty (unreadable?)");
    if (images[i].size() != size)
      throw CalibrationError("camera " + camera_id + ": image " + std::to_string(i + 1) +
                             " has a different size than the first");
    const auto found = detect_marker_corners(images[i], layout);
    all.insert(all.end(), found.begin(), found.end());
  }
  return fit_camera(camera_id, size, all, options);
}

}  // namespace mint::tracker::calibrate
