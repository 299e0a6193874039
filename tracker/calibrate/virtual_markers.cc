#include "tracker/calibrate/virtual_markers.hpp"

#include <cmath>

#include <opencv2/aruco.hpp>
#include <opencv2/imgproc.hpp>

namespace mint::tracker::calibrate {
namespace {

// Unit square of the printed marker (u right, v down, 0..1) -> arena.
struct MarkerFrame {
  cv::Matx33d to_arena;
  Point2 at(double u, double v) const {
    const cv::Vec3d p = to_arena * cv::Vec3d(u, v, 1.0);
    return {p[0] / p[2], p[1] / p[2]};
  }
};

// Rectangle [u0, u1] x [v0, v1] of the marker's unit square as an arena
// polygon with edges subdivided into pieces no longer than max_edge_in.
Polygon rect_polygon(const MarkerFrame& f, double u0, double v0, double u1, double v1, double edge_in,
                     double max_edge_in) {
  const double uv[4][2] = {{u0, v0}, {u1, v0}, {u1, v1}, {u0, v1}};
  Polygon poly;
  for (int e = 0; e < 4; ++e) {
    const double* a = uv[e];
    const double* b = uv[(e + 1) % 4];
    const double len = std::hypot(b[0] - a[0], b[1] - a[1]) * edge_in;
    const int n = std::max(1, static_cast<int>(std::ceil(len / max_edge_in)));
    for (int k = 0; k < n; ++k) {
      const double t = static_cast<double>(k) / n;
      poly.push_back(f.at(a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t));
    }
  }
  return poly;
}

}  // namespace

std::vector<tracker::Occluder> marker_polygons(const MarkerLayout& layout, double max_edge_in, const Point2* near,
                                               double radius_in) {
  if (!(max_edge_in > 0)) throw CalibrationError("marker polygons: edge subdivision must be positive");
  const auto dictionary = cv::aruco::getPredefinedDictionary(aruco_dictionary_id(layout.dictionary));
  const int bits = dictionary->markerSize;
  const int cells = bits + 2;
  std::vector<tracker::Occluder> out;
  const cv::Scalar white(235, 235, 235), black(20, 20, 20);
  for (const auto& [id, corners] : layout.corners_in) {
    if (id >= dictionary->bytesList.rows)
      throw CalibrationError("marker id " + std::to_string(id) + " is not in " + layout.dictionary);
    Point2 centre;
    for (const auto& c : corners) centre = {centre.x + 0.25 * c.x, centre.y + 0.25 * c.y};
    if (near && distance(centre, *near) > radius_in) continue;
    const cv::Point2f unit[4] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
    cv::Point2f dst[4];
    for (int k = 0; k < 4; ++k)
      dst[k] = cv::Point2f(static_cast<float>(corners[k].x), static_cast<float>(corners[k].y));
    cv::Mat m = cv::getPerspectiveTransform(unit, dst);
    MarkerFrame frame{cv::Matx33d(m.ptr<double>())};
    const double edge_in = distance(corners[0], corners[1]);
    const cv::Mat code = cv::aruco::Dictionary::getBitsFromByteList(dictionary->bytesList.rowRange(id, id + 1), bits);
    const double q = 1.0 / cells;
    // Quiet zone one cell wide, the black square, then runs of white cells.
    out.push_back({rect_polygon(frame, -q, -q, 1 + q, 1 + q, edge_in, max_edge_in), white});
    out.push_back({rect_polygon(frame, 0, 0, 1, 1, edge_in, max_edge_in), black});
    for (int r = 0; r < bits; ++r) {
      for (int c = 0; c < bits;) {
        if (!code.at<uchar>(r, c)) {
          ++c;
          continue;
        }
        int end = c;
        while (end < bits && code.at<uchar>(r, end)) ++end;
        out.push_back(
            {rect_polygon(frame, (c + 1) * q, (r + 1) * q, (end + 1) * q, (r + 2) * q, edge_in, max_edge_in), white});
        c = end;
      }
    }
  }
  return out;
}

CameraCalibration calibrate_virtual_camera(const tracker::VirtualCameraConfig& camera,
                                           const std::vector<MarkerLayout>& layouts, double arena_width_in,
                                           double arena_height_in, unsigned seed,
                                           const VirtualCalibrationOptions& options) {
  if (layouts.empty()) throw CalibrationError("camera " + camera.id + ": no marker layouts to photograph");
  if (options.frames_per_layout < 1) throw CalibrationError("frames_per_layout must be >= 1");
  std::vector<CornerCorrespondence> corners;
  double t = options.first_time_s;
  for (size_t l = 0; l < layouts.size(); ++l) {
    tracker::Scene floor(arena_width_in, arena_height_in, {}, seed + static_cast<unsigned>(l));
    const bool cull = options.marker_radius_in > 0;
    floor.occluders =
        marker_polygons(layouts[l], 0.5, cull ? &options.nominal_center_in : nullptr, options.marker_radius_in);
    tracker::VirtualCamera cam(camera, floor, seed * 7919u + static_cast<unsigned>(l));
    cv::Mat sum;
    for (int k = 0; k < options.frames_per_layout; ++k, t += 0.05) {
      const tracker::Frame frame = cam.capture(t, {});
      cv::Mat gray;
      cv::cvtColor(frame.images.at(0), gray, cv::COLOR_BGR2GRAY);
      if (sum.empty()) sum = cv::Mat::zeros(gray.size(), CV_32F);
      cv::accumulate(gray, sum);
    }
    cv::Mat mean;
    sum.convertTo(mean, CV_8U, 1.0 / options.frames_per_layout);
    const auto found = detect_marker_corners(mean, layouts[l]);
    corners.insert(corners.end(), found.begin(), found.end());
  }
  CameraCalibration cal = fit_camera(camera.id, camera.size, corners, options.fit);
  cal.source = "virtual";
  return cal;
}

}  // namespace mint::tracker::calibrate
