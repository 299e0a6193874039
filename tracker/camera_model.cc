#include "tracker/camera_model.hpp"

#include <cmath>

#include <opencv2/calib3d.hpp>

namespace mint::tracker {

namespace {

bool finite(const cv::Matx33d& m) {
  for (int i = 0; i < 9; ++i)
    if (!std::isfinite(m.val[i])) return false;
  return true;
}

}  // namespace

CameraModel::CameraModel(std::string id, cv::Size size, const cv::Matx33d& image_to_arena,
                         std::optional<LensDistortion> lens)
    : id_(std::move(id)), size_(size), h_(image_to_arena), lens_(std::move(lens)) {
  if (size_.width < 16 || size_.height < 16 || size_.width > 16384 || size_.height > 16384)
    throw CameraModelError("camera '" + id_ + "': image size " + std::to_string(size_.width) + "x" +
                           std::to_string(size_.height) + " is not plausible");
  if (!finite(h_) || std::abs(cv::determinant(h_)) < 1e-12)
    throw CameraModelError("camera '" + id_ + "': homography is singular or not finite");
  h_inv_ = h_.inv();
  if (lens_) {
    const auto& c = lens_->coefficients;
    if (c.size() != 4 && c.size() != 5 && c.size() != 8)
      throw CameraModelError("camera '" + id_ + "': lens distortion needs 4, 5 or 8 coefficients, got " +
                             std::to_string(c.size()));
    for (double v : c)
      if (!std::isfinite(v)) throw CameraModelError("camera '" + id_ + "': lens coefficient not finite");
    if (!finite(lens_->camera_matrix) || std::abs(cv::determinant(lens_->camera_matrix)) < 1e-9)
      throw CameraModelError("camera '" + id_ + "': lens camera matrix is singular");
    lens_k_ = cv::Mat(lens_->camera_matrix).clone();
    lens_d_ = cv::Mat(c, true).reshape(1, 1);
  }
  // Points the camera images have the same projective sign as its centre.
  const cv::Vec3d centre_arena = h_ * cv::Vec3d((size_.width - 1) / 2.0, (size_.height - 1) / 2.0, 1.0);
  const cv::Vec3d back = h_inv_ * cv::Vec3d(centre_arena[0] / centre_arena[2], centre_arena[1] / centre_arena[2], 1.0);
  visible_sign_ = back[2] >= 0 ? 1.0 : -1.0;
}

std::vector<cv::Point2d> undistort_image_points(const std::vector<cv::Point2d>& px, const LensDistortion& lens) {
  std::vector<cv::Point2d> out;
  if (px.empty()) return out;
  // Enough iterations to converge in the image corners of a strong barrel lens.
  cv::undistortPoints(px, out, cv::Mat(lens.camera_matrix), lens.coefficients, cv::noArray(),
                      cv::Mat(lens.camera_matrix),
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 40, 1e-10));
  return out;
}

std::vector<cv::Point2d> CameraModel::image_to_arena(const std::vector<cv::Point2d>& px) const {
  const std::vector<cv::Point2d> ideal = lens_ ? undistort_image_points(px, *lens_) : px;
  std::vector<cv::Point2d> out;
  if (!ideal.empty()) cv::perspectiveTransform(ideal, out, cv::Mat(h_));
  return out;
}

std::vector<cv::Point2d> CameraModel::image_to_arena(const std::vector<cv::Point2f>& px) const {
  return image_to_arena(std::vector<cv::Point2d>(px.begin(), px.end()));
}

Point2 CameraModel::image_to_arena(cv::Point2d px) const {
  const auto v = image_to_arena(std::vector<cv::Point2d>{px});
  return {v[0].x, v[0].y};
}

std::vector<cv::Point2d> CameraModel::distort(const std::vector<cv::Point2d>& ideal_px) const {
  if (!lens_ || ideal_px.empty()) return ideal_px;
  const cv::Matx33d kinv = lens_->camera_matrix.inv();
  std::vector<cv::Point3d> rays;
  rays.reserve(ideal_px.size());
  for (const auto& p : ideal_px) {
    const cv::Vec3d n = kinv * cv::Vec3d(p.x, p.y, 1.0);
    rays.emplace_back(n[0] / n[2], n[1] / n[2], 1.0);
  }
  std::vector<cv::Point2d> out;
  cv::projectPoints(rays, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), lens_k_, lens_d_, out);
  return out;
}

std::vector<std::optional<cv::Point2d>> CameraModel::arena_to_image(const std::vector<Point2>& points) const {
  std::vector<std::optional<cv::Point2d>> out(points.size());
  std::vector<cv::Point2d> ideal;
  std::vector<size_t> index;
  ideal.reserve(points.size());
  index.reserve(points.size());
  // Far outside the image the distortion polynomial is meaningless.
  const double reach = 2.0 * std::max(size_.width, size_.height);
  for (size_t i = 0; i < points.size(); ++i) {
    const cv::Vec3d q = h_inv_ * cv::Vec3d(points[i].x, points[i].y, 1.0);
    if (q[2] * visible_sign_ <= 1e-12) continue;
    const cv::Point2d u(q[0] / q[2], q[1] / q[2]);
    if (std::abs(u.x) > reach + size_.width || std::abs(u.y) > reach + size_.height) continue;
    ideal.push_back(u);
    index.push_back(i);
  }
  // One distortion call for all of them (per-point calls dominated ROI planning).
  const std::vector<cv::Point2d> captured = distort(ideal);
  for (size_t k = 0; k < index.size(); ++k) out[index[k]] = captured[k];
  return out;
}

std::optional<cv::Point2d> CameraModel::arena_to_image(const Point2& p) const {
  return arena_to_image(std::vector<Point2>{p})[0];
}

bool CameraModel::sees(const Point2& p, double margin_px) const {
  const auto q = arena_to_image(p);
  return q && q->x >= -0.5 + margin_px && q->y >= -0.5 + margin_px && q->x < size_.width - 0.5 - margin_px &&
         q->y < size_.height - 0.5 - margin_px;
}

cv::Rect CameraModel::roi_for_disc(const Point2& centre, double radius_in) const {
  constexpr int kSamples = 24;
  std::vector<Point2> pts{centre};
  for (int k = 0; k < kSamples; ++k) {
    const double a = 2 * kPi * k / kSamples;
    pts.push_back({centre.x + radius_in * std::cos(a), centre.y + radius_in * std::sin(a)});
  }
  return roi_for_points(pts);
}

cv::Rect CameraModel::roi_for_points(const std::vector<Point2>& points) const {
  double x0 = 1e18, y0 = 1e18, x1 = -1e18, y1 = -1e18;
  int valid = 0;
  for (const auto& q : arena_to_image(points)) {
    if (!q) continue;
    ++valid;
    x0 = std::min(x0, q->x), y0 = std::min(y0, q->y), x1 = std::max(x1, q->x), y1 = std::max(y1, q->y);
  }
  if (valid == 0) return {};
  // Pixel centres at integers: pixel i covers [i - 0.5, i + 0.5).
  const int ix0 = static_cast<int>(std::floor(std::max(x0, -1e6) + 0.5)),
            iy0 = static_cast<int>(std::floor(std::max(y0, -1e6) + 0.5));
  const int ix1 = static_cast<int>(std::floor(std::min(x1, 1e6) + 0.5)) + 1,
            iy1 = static_cast<int>(std::floor(std::min(y1, 1e6) + 0.5)) + 1;
  if (ix1 <= ix0 || iy1 <= iy0) return {};
  const cv::Rect r(cv::Point(ix0, iy0), cv::Point(ix1, iy1));
  return r & cv::Rect(0, 0, size_.width, size_.height);
}

Polygon CameraModel::footprint(int samples_per_edge) const {
  samples_per_edge = std::max(1, samples_per_edge);
  const double w = size_.width - 0.5, h = size_.height - 0.5;
  const cv::Point2f corners[4] = {{-0.5f, -0.5f},
                                  {static_cast<float>(w), -0.5f},
                                  {static_cast<float>(w), static_cast<float>(h)},
                                  {-0.5f, static_cast<float>(h)}};
  std::vector<cv::Point2f> border;
  for (int e = 0; e < 4; ++e)
    for (int k = 0; k < samples_per_edge; ++k) {
      const float f = static_cast<float>(k) / samples_per_edge;
      border.push_back(corners[e] + f * (corners[(e + 1) % 4] - corners[e]));
    }
  Polygon poly;
  for (const auto& p : image_to_arena(border)) poly.push_back({p.x, p.y});
  return poly;
}

double CameraModel::px_per_in_at(const Point2& p) const {
  const auto a = arena_to_image(p), b = arena_to_image({p.x + 0.5, p.y}), c = arena_to_image({p.x, p.y + 0.5});
  if (!a || !b || !c) return 0.0;
  const cv::Point2d u = (*b - *a) * 2.0, v = (*c - *a) * 2.0;
  return std::sqrt(std::abs(u.x * v.y - u.y * v.x));
}

cv::Matx33d homography_from_pose(const CameraPose& pose) {
  if (!(pose.px_per_in > 0.1 && pose.px_per_in < 1000) || !(pose.height_in > 1) || !(std::abs(pose.tilt_deg) < 60) ||
      pose.size.width < 16 || pose.size.height < 16 || !std::isfinite(pose.center_in.x) ||
      !std::isfinite(pose.center_in.y) || !std::isfinite(pose.yaw_deg))
    throw CameraModelError(
        "camera pose is impossible (px_per_in, height, |tilt| < 60 deg, size >= 16 px, finite values)");
  const double f = pose.px_per_in * pose.height_in;
  const cv::Matx33d k(f, 0, (pose.size.width - 1) / 2.0, 0, f, (pose.size.height - 1) / 2.0, 0, 0, 1);
  const double psi = pose.yaw_deg * kPi / 180.0, tau = pose.tilt_deg * kPi / 180.0;
  // Camera axes in the arena (x right on the image, y down, z along the view).
  const cv::Vec3d x(std::cos(psi), std::sin(psi), 0), y0(std::sin(psi), -std::cos(psi), 0), z0(0, 0, -1);
  const cv::Vec3d y = std::cos(tau) * y0 - std::sin(tau) * z0;
  const cv::Vec3d z = std::sin(tau) * y0 + std::cos(tau) * z0;
  const cv::Vec3d c(pose.center_in.x, pose.center_in.y, 0);
  const cv::Vec3d centre = c - pose.height_in * z;
  const cv::Matx33d r(x[0], x[1], x[2], y[0], y[1], y[2], z[0], z[1], z[2]);
  const cv::Vec3d t = -(r * centre);
  const cv::Matx33d arena_to_image =
      k * cv::Matx33d(r(0, 0), r(0, 1), t[0], r(1, 0), r(1, 1), t[1], r(2, 0), r(2, 1), t[2]);
  cv::Matx33d h = arena_to_image.inv();
  h *= 1.0 / h(2, 2);
  return h;
}

}  // namespace mint::tracker
