#include "tracker/pose_fit.hpp"

#include <cmath>

#include <opencv2/calib3d.hpp>

namespace mint::tracker {

namespace {

// 2-D similarity [a -b tx; b a ty] as (a, b, tx, ty).
struct Similarity {
  double a = 1, b = 0, tx = 0, ty = 0;
  cv::Point2d apply(const cv::Point2f& p) const { return {a * p.x - b * p.y + tx, b * p.x + a * p.y + ty}; }
};

// Closed-form least-squares similarity of the masked pairs (the 2-D case of Umeyama).
Similarity least_squares(const std::vector<cv::Point2f>& src, const std::vector<cv::Point2d>& dst,
                         const std::vector<unsigned char>& mask) {
  cv::Point2d ms(0, 0), md(0, 0);
  int n = 0;
  for (size_t i = 0; i < src.size(); ++i)
    if (mask[i]) ms += cv::Point2d(src[i].x, src[i].y), md += dst[i], ++n;
  ms *= 1.0 / n, md *= 1.0 / n;
  double dot = 0, cross = 0, norm = 0;
  for (size_t i = 0; i < src.size(); ++i) {
    if (!mask[i]) continue;
    const cv::Point2d p = cv::Point2d(src[i].x, src[i].y) - ms, q = dst[i] - md;
    dot += p.x * q.x + p.y * q.y;
    cross += p.x * q.y - p.y * q.x;
    norm += p.x * p.x + p.y * p.y;
  }
  Similarity s;
  s.a = dot / norm;
  s.b = cross / norm;
  s.tx = md.x - (s.a * ms.x - s.b * ms.y);
  s.ty = md.y - (s.b * ms.x + s.a * ms.y);
  return s;
}

}  // namespace

PoseFit fit_tag_pose(const std::vector<cv::Point2f>& tag_in, const std::vector<cv::Point2d>& arena_in,
                     const PoseFitOptions& options) {
  PoseFit fit;
  const size_t n = tag_in.size();
  if (n != arena_in.size()) {
    fit.reason = "tag and arena point counts differ";
    return fit;
  }
  if (static_cast<int>(n) < std::max(options.min_inliers, 3)) {
    fit.reason = "only " + std::to_string(n) + " matched features (need " + std::to_string(options.min_inliers) + ")";
    return fit;
  }
  std::vector<cv::Point2f> dst(arena_in.begin(), arena_in.end());
  std::vector<unsigned char> mask;
  // cv::estimateAffinePartial2D seeds its RANSAC with a fixed RNG: deterministic.
  const cv::Mat a = cv::estimateAffinePartial2D(tag_in, dst, mask, cv::RANSAC, options.inlier_tolerance_in,
                                                static_cast<size_t>(options.ransac_iterations), 0.995, 0);
  if (a.empty()) {
    fit.reason = "no consistent similarity among " + std::to_string(n) + " features";
    return fit;
  }
  Similarity t{a.at<double>(0, 0), a.at<double>(1, 0), a.at<double>(0, 2), a.at<double>(1, 2)};
  const double tol2 = options.inlier_tolerance_in * options.inlier_tolerance_in;
  std::vector<unsigned char> inl(n, 0);
  for (int iter = 0; iter < 4; ++iter) {
    int count = 0;
    std::vector<unsigned char> next(n, 0);
    for (size_t i = 0; i < n; ++i) {
      const cv::Point2d d = t.apply(tag_in[i]) - arena_in[i];
      if (d.dot(d) <= tol2) next[i] = 1, ++count;
    }
    if (count < 3) break;
    const bool same = next == inl;
    inl.swap(next);
    if (same) break;
    t = least_squares(tag_in, arena_in, inl);
  }
  int count = 0;
  double sum2 = 0.0, spread2 = 0.0;
  cv::Point2d mean(0, 0);
  for (size_t i = 0; i < n; ++i)
    if (inl[i]) mean += cv::Point2d(tag_in[i].x, tag_in[i].y), ++count;
  fit.inliers = count;
  fit.inlier_mask = inl;
  fit.scale = std::hypot(t.a, t.b);
  fit.pose = {t.tx, t.ty, std::atan2(t.b, t.a)};
  if (count < options.min_inliers) {
    fit.reason = "only " + std::to_string(count) + " inliers of " + std::to_string(n) + " (need " +
                 std::to_string(options.min_inliers) + ")";
    return fit;
  }
  if (std::abs(fit.scale - 1.0) > options.max_scale_error) {
    fit.reason = "scale " + std::to_string(fit.scale) + " is not the tag's (calibration or a false match)";
    return fit;
  }
  mean *= 1.0 / count;
  for (size_t i = 0; i < n; ++i) {
    if (!inl[i]) continue;
    const cv::Point2d d = t.apply(tag_in[i]) - arena_in[i];
    const cv::Point2d c = cv::Point2d(tag_in[i].x, tag_in[i].y) - mean;
    sum2 += d.dot(d);
    spread2 += c.dot(c);
  }
  // Per-axis residual variance (4 parameters fitted from 2n coordinates).
  const double sigma2 = sum2 / std::max(1, 2 * count - 4);
  fit.rms_in = std::sqrt(sum2 / count);
  const double mean2 = mean.dot(mean);
  // Translation of the tag centre: sigma^2 / n plus the lever arm of the
  // features' centroid through the angle uncertainty.
  const double var_theta = sigma2 / std::max(spread2, 1e-9);
  fit.covariance =
      cv::Matx33d(sigma2 / count + var_theta * mean2, 0, 0, 0, sigma2 / count + var_theta * mean2, 0, 0, 0, var_theta);
  fit.ok = true;
  return fit;
}

}  // namespace mint::tracker
