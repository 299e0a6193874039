#include "tracker/sift_features.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include <Eigen/Core>

#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

namespace mint::tracker {

namespace {

// OpenCV 4.6 SIFT doubles the image for its first octave with pixel centres
// at integer coordinates, so every keypoint comes out 0.25 px right of and
// below where it is. Corrected here, for training and live features alike.
constexpr float kSiftKeypointBiasPx = 0.25f;

}  // namespace

cv::Mat squared_distances(const cv::Mat& query, const cv::Mat& train) {
  if (query.empty() || train.empty()) return cv::Mat(query.rows, train.rows, CV_32F);
  if (query.type() != CV_32F || train.type() != CV_32F || query.cols != train.cols)
    throw std::invalid_argument("squared_distances: descriptors must be CV_32F rows of one length (" +
                                std::to_string(query.cols) + " and " + std::to_string(train.cols) + " columns)");
  // dist = |q|^2 + |t|^2 - 2 q.t: the dot products as one matrix product
  // (Eigen's blocked kernel), about 1.5x faster than batchDistance's
  // pairwise loop for a ROI against every tag (80 x 1440 rows), which was
  // most of matching's cost.
  using Rows = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  using View = Eigen::Map<const Rows, Eigen::Unaligned, Eigen::OuterStride<>>;
  const auto view = [](const cv::Mat& m) {
    return View(m.ptr<float>(), m.rows, m.cols, Eigen::OuterStride<>(static_cast<Eigen::Index>(m.step1())));
  };
  const View Q = view(query), T = view(train);
  cv::Mat dist(query.rows, train.rows, CV_32F);
  Eigen::Map<Rows> D(dist.ptr<float>(), dist.rows, dist.cols);
  D.noalias() = -2.f * Q * T.transpose();
  D.colwise() += Q.rowwise().squaredNorm();
  D.rowwise() += T.rowwise().squaredNorm().transpose();
  D = D.cwiseMax(0.f);  // rounding can take a row against itself below 0
  return dist;
}

cv::Mat to_grayscale(const cv::Mat& image) {
  cv::Mat gray;
  if (image.channels() == 3)
    cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
  else if (image.channels() == 4)
    cv::cvtColor(image, gray, cv::COLOR_BGRA2GRAY);
  else
    gray = image;
  return gray;
}

Features detect_sift(const cv::Mat& image, cv::Point2f origin, const SiftOptions& options) {
  if (image.empty()) throw std::invalid_argument("detect_sift: empty image");
  if (options.octave_layers < 1 || options.octave_layers > 8)
    throw std::invalid_argument("detect_sift: octave_layers " + std::to_string(options.octave_layers) +
                                " outside 1..8");
  if (!(options.roi_scale > 0.1 && options.roi_scale <= 4.0))
    throw std::invalid_argument("detect_sift: roi_scale " + std::to_string(options.roi_scale) + " outside (0.1, 4]");
  cv::Mat gray = to_grayscale(image);
  const double s = options.roi_scale;
  if (s != 1.0) cv::resize(gray, gray, cv::Size(), s, s, s < 1.0 ? cv::INTER_AREA : cv::INTER_LINEAR);
  auto sift =
      cv::SIFT::create(options.max_features, options.octave_layers, options.contrast_threshold, 10.0, 1.6, CV_32F);
  std::vector<cv::KeyPoint> keypoints;
  Features out;
  sift->detectAndCompute(gray, cv::noArray(), keypoints, out.descriptors);
  out.points.reserve(keypoints.size());
  out.responses.reserve(keypoints.size());
  for (const auto& kp : keypoints) {
    // Back through the resize (pixel centres at integers: src = (dst + 0.5) / s - 0.5).
    const float x = static_cast<float>((kp.pt.x - kSiftKeypointBiasPx + 0.5) / s - 0.5);
    const float y = static_cast<float>((kp.pt.y - kSiftKeypointBiasPx + 0.5) / s - 0.5);
    out.points.emplace_back(x + origin.x, y + origin.y);
    out.responses.push_back(kp.response);
  }
  return out;
}

std::vector<TagMatches> match_features(const Features& features, const std::vector<std::string>& tag_ids,
                                       const TagLibrary& library, const MatchOptions& options) {
  std::vector<const TagModel*> tags;
  if (tag_ids.empty()) {
    for (const auto& t : library.tags()) tags.push_back(&t);
  } else {
    for (const auto& id : tag_ids) tags.push_back(&library.at(id));
  }
  std::vector<TagMatches> result(tags.size());
  for (size_t k = 0; k < tags.size(); ++k) result[k].tag_id = tags[k]->id;
  if (features.points.empty() || tags.empty()) return result;

  // Training set of the requested tags: one descriptor matrix, with the tag
  // and tag-frame point of each row.
  cv::Mat train;
  std::vector<int> row_tag;
  std::vector<cv::Point2f> row_point;
  if (tags.size() == 1) {
    train = tags[0]->descriptors;
  } else {
    std::vector<cv::Mat> parts;
    for (const auto* t : tags) parts.push_back(t->descriptors);
    cv::vconcat(parts, train);
  }
  for (size_t k = 0; k < tags.size(); ++k) {
    row_tag.insert(row_tag.end(), tags[k]->points_in.size(), static_cast<int>(k));
    row_point.insert(row_point.end(), tags[k]->points_in.begin(), tags[k]->points_in.end());
  }
  // All squared distances at once (float SIMD: OpenCV 4.6's 8-bit path is
  // several times slower), then best and rival per row.
  const cv::Mat dist = squared_distances(features.descriptors, train);
  const double same2 = options.same_point_in * options.same_point_in;
  const double ratio2 = static_cast<double>(options.ratio) * options.ratio;
  for (int i = 0; i < dist.rows; ++i) {
    const float* row = dist.ptr<float>(i);
    // Best match, then the best one that is a different tag point (the
    // scale/blur variants of the best point do not count as rivals).
    int best = 0;
    for (int j = 1; j < dist.cols; ++j)
      if (row[j] < row[best]) best = j;
    const int t0 = row_tag[best];
    const cv::Point2f p0 = row_point[best];
    double second = std::numeric_limits<double>::infinity();
    for (int j = 0; j < dist.cols; ++j) {
      if (row[j] >= second) continue;
      const cv::Point2f dp = row_point[j] - p0;
      if (row_tag[j] != t0 || dp.dot(dp) > same2) second = row[j];
    }
    const double d0 = row[best];
    if (!(d0 < ratio2 * second)) continue;  // squared distances
    result[t0].pairs.push_back({features.points[i], p0, features.responses[i]});
  }
  return result;
}

std::vector<std::vector<TagMatches>> match_features_in_rois(const std::vector<cv::Mat>& roi_images,
                                                            const std::vector<RoiRequest>& requests,
                                                            const TagLibrary& library, const MatchOptions& options) {
  if (roi_images.size() != requests.size())
    throw std::invalid_argument("match_features_in_rois: " + std::to_string(roi_images.size()) + " images for " +
                                std::to_string(requests.size()) + " ROIs");
  std::vector<std::vector<TagMatches>> out;
  out.reserve(requests.size());
  for (size_t i = 0; i < requests.size(); ++i) {
    const cv::Rect& r = requests[i].rect;
    if (roi_images[i].cols != r.width || roi_images[i].rows != r.height)
      throw std::invalid_argument("ROI " + std::to_string(i) + ": image is " + std::to_string(roi_images[i].cols) +
                                  "x" + std::to_string(roi_images[i].rows) + " px, the ROI " + std::to_string(r.width) +
                                  "x" + std::to_string(r.height));
    for (const auto& id : requests[i].tag_ids)
      if (!library.contains(id)) throw std::invalid_argument("ROI " + std::to_string(i) + ": unknown tag '" + id + "'");
    const Features f =
        detect_sift(roi_images[i], cv::Point2f(static_cast<float>(r.x), static_cast<float>(r.y)), options.sift);
    out.push_back(match_features(f, requests[i].tag_ids, library, options));
  }
  return out;
}

}  // namespace mint::tracker
