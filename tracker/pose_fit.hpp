#pragma once
// Robust pose of a tag from matched features: tag-frame points (inches) and
// where they were seen in the arena (inches, pooled from any cameras).
// RANSAC similarity (cv::estimateAffinePartial2D), then least-squares
// refinement (closed-form 2-D Umeyama) on the inliers, re-selected until stable. A fit with
// too few inliers, or a scale far from 1 (tag inches are arena inches), is
// rejected: "lost" is reported, never a wrong pose.
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "mint/geometry.hpp"

namespace mint::tracker {

struct PoseFitOptions {
  double inlier_tolerance_in = 0.3;  // residual of an inlier
  int min_inliers = 8;
  double max_scale_error = 0.06;  // |scale - 1|
  int ransac_iterations = 400;
};

struct PoseFit {
  bool ok = false;
  std::string reason;  // why not, when !ok
  Pose2 pose;          // tag centre and +x heading in the arena
  double scale = 0.0;
  int inliers = 0;
  double rms_in = 0.0;  // inlier residual RMS
  // Covariance of (x, y, theta) [in^2, in^2, rad^2] from the residuals.
  cv::Matx33d covariance = cv::Matx33d::zeros();
  std::vector<unsigned char> inlier_mask;
};

PoseFit fit_tag_pose(const std::vector<cv::Point2f>& tag_in, const std::vector<cv::Point2d>& arena_in,
                     const PoseFitOptions& options = {});

}  // namespace mint::tracker
