#pragma once
// SIFT detection (with the OpenCV 4.6 keypoint bias corrected here, the one
// place) and the per-camera "match features in ROIs" step: pixels of a frame's
// ROIs + the tags expected there -> matched feature pairs (image px, tag in).
// This is what a camera server computes and serves over the network.
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "tracker/tags.hpp"

namespace mint::tracker {

struct SiftOptions {
  int max_features = 80;  // strongest N (0 = all): enough for a tag, bounded cost
  double contrast_threshold = 0.04;
  double roi_scale = kDefaultRoiSiftScale;  // images are resampled by this factor before SIFT;
                                            // tags must be trained at camera px/in x roi_scale
  int octave_layers = 3;                    // SIFT scales per octave
};

struct Features {
  std::vector<cv::Point2f> points;  // image px (bias-corrected, in the input's frame)
  std::vector<float> responses;
  cv::Mat descriptors;  // CV_32F
};

// A camera image (grayscale, BGR or BGRA) as the 8-bit grayscale the
// detectors work on; a grayscale image is returned as it is (not copied).
cv::Mat to_grayscale(const cv::Mat& image);

// Detects SIFT features in a grayscale or BGR image. `origin` is added to the
// point coordinates (the ROI's position in its frame); `scale` (roi_scale)
// is undone so points are always in full-resolution frame pixels.
Features detect_sift(const cv::Mat& image, cv::Point2f origin = {0, 0}, const SiftOptions& options = {});

// Squared L2 distance of every query row to every training row (CV_32F,
// query.rows x train.rows), within float rounding of cv::batchDistance's
// NORM_L2SQR and faster. Throws std::invalid_argument on a type or length
// mismatch.
cv::Mat squared_distances(const cv::Mat& query, const cv::Mat& train);

struct FeaturePair {
  cv::Point2f image_px;  // where it was seen (frame pixels, distorted as captured)
  cv::Point2f tag_in;    // where it sits on the tag
  float response = 0;
};

struct TagMatches {
  std::string tag_id;
  std::vector<FeaturePair> pairs;
};

struct MatchOptions {
  SiftOptions sift;
  float ratio = 0.8f;          // Lowe ratio against the nearest *different* point
  double same_point_in = 0.3;  // training points closer than this are one point
};

// Matches precomputed features against the given tags (ratio test across all
// of them, so a feature is only assigned when it is distinctive among them).
std::vector<TagMatches> match_features(const Features& features, const std::vector<std::string>& tag_ids,
                                       const TagLibrary& library, const MatchOptions& options = {});

struct RoiRequest {
  cv::Rect rect;                     // in frame pixels
  std::vector<std::string> tag_ids;  // empty = every tag of the library
};

// The camera-server step. `roi_images[i]` holds the pixels of `requests[i].rect`
// (same size). Returns one list of per-tag matches per request.
// Throws std::invalid_argument naming the request on size mismatch or unknown tag.
std::vector<std::vector<TagMatches>> match_features_in_rois(const std::vector<cv::Mat>& roi_images,
                                                            const std::vector<RoiRequest>& requests,
                                                            const TagLibrary& library,
                                                            const MatchOptions& options = {});

}  // namespace mint::tracker
