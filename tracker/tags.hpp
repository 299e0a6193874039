#pragma once
// Robot tags: generated ("builtin:N") or user image files, and their SIFT
// training at the scale the overhead cameras see them.
//
// Tag frame: inches from the tag centre, x to the image's right, y to the
// image's top (same handedness as the arena). A robot's heading is the
// direction of its tag's +x axis (see robot_top.hpp).
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace mint::tracker {

class TagError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Number of generated tags; "builtin:0" .. "builtin:<kBuiltinTagCount-1>".
constexpr int kBuiltinTagCount = 16;

// Deterministic, asymmetric, feature-rich grayscale tag (CV_8UC1, size x size).
cv::Mat make_builtin_tag(int n, int size_px = 512);

// "builtin:N" or an image file path -> grayscale image (CV_8UC1).
// Throws TagError naming the spec/file when it is unknown or unreadable.
cv::Mat load_tag_image(const std::string& spec);

// ROIs are resampled by this before SIFT (SiftOptions::roi_scale). 0.6: on
// this machine's 2 cores every timing goal is met with room to spare
// (tracker/README.md), and SIFT stays below both baselines in every case;
// 0.5 costs ~35 % less CPU for ~0.002 in more error.
constexpr double kDefaultRoiSiftScale = 0.6;

struct TagTrainingOptions {
  // Apparent resolution of the tag as SIFT will see it: the cameras' ground
  // resolution times SiftOptions::roi_scale (see training_for()).
  double px_per_in = 8.89 * kDefaultRoiSiftScale;
  std::vector<double> scales{1.0, 1.15, 1.3};  // apparent size and slightly above
  std::vector<double> blur_sigmas{0.0, 1.3};   // px at the apparent size
  int octave_layers = 3;                       // as the live SiftOptions
};

// Training that matches features detected with `roi_scale` on cameras of
// `camera_px_per_in` ground resolution.
TagTrainingOptions training_for(double camera_px_per_in, double roi_scale, int octave_layers = 3);

// One tag's training set: keypoints in tag inches plus SIFT descriptors.
struct TagModel {
  std::string id;        // the spec it was made from, e.g. "builtin:3"
  double edge_in = 8.0;  // printed edge length
  double trained_px_per_in = 0.0;
  cv::Mat image;                       // CV_8UC1 source image (for rendering)
  std::vector<cv::Point2f> points_in;  // tag coordinates of each descriptor row
  cv::Mat descriptors;                 // CV_32F, one row per point
};

TagModel train_tag(const std::string& id, const cv::Mat& image, double edge_in, const TagTrainingOptions& options = {});

// The tags of a testbed, looked up by id.
class TagLibrary {
 public:
  TagLibrary() = default;
  // Loads and trains each spec (all with the same edge length and options).
  TagLibrary(const std::vector<std::string>& specs, double edge_in, const TagTrainingOptions& options = {});
  void add(TagModel model);                         // throws TagError on a duplicate id
  const TagModel& at(const std::string& id) const;  // throws TagError naming the id
  bool contains(const std::string& id) const { return index_.count(id) != 0; }
  const std::vector<TagModel>& tags() const { return tags_; }
  size_t size() const { return tags_.size(); }
  // The same tags (images, ids, edge lengths) trained with other options.
  TagLibrary retrained(const TagTrainingOptions& options) const;

 private:
  std::vector<TagModel> tags_;
  std::map<std::string, size_t> index_;
};

}  // namespace mint::tracker
