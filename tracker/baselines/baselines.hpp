#pragma once
// The alternatives a user would pick instead of SIFT tags, run on the very
// same full frames (the robot-top layout of tracker/robot_top.hpp):
//  * ColorBlobTracker: MiNT-m's colour patches. HSV thresholds find the
//    front patch (per-robot hue) and the back patch (shared hue); position
//    is their midpoint, heading the back->front direction; a robot seen by
//    several cameras gets the average of their estimates.
//  * FiducialTracker: the ArUco marker on the robot top (OpenCV contrib),
//    subpixel corners -> arena -> marker centre and orientation -> robot
//    pose; overlapping cameras averaged.
// Both use the calibrated camera models the SIFT tracker uses.
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "mint/geometry.hpp"
#include "tracker/camera_model.hpp"

namespace mint::baselines {

struct BaselineRobot {
  std::string id;
  int palette_index = 0;  // colour of the front patch / fiducial id (robot_top.hpp)
};

// One camera's full frame (BGR) and the model it was calibrated with.
struct CameraView {
  const tracker::CameraModel* model = nullptr;
  cv::Mat image;
};

struct BaselinePose {
  std::string robot_id;
  bool found = false;
  Pose2 pose;
  std::vector<std::string> cameras;  // cameras whose estimates were averaged
};

struct ColorBlobOptions {
  double hue_tolerance_deg = 15.0;
  double min_saturation = 0.5;
  double min_value = 0.2;
  double min_area_fraction = 0.25;  // of the patch's expected image area
  double max_area_fraction = 2.5;
  double pair_tolerance_in = 1.5;  // |front-back distance - layout distance|
};

class ColorBlobTracker {
 public:
  // Throws std::invalid_argument for duplicate ids or palette indices
  // sharing a hue.
  explicit ColorBlobTracker(std::vector<BaselineRobot> robots, ColorBlobOptions options = {});
  // One pose per robot, in construction order. Throws std::invalid_argument
  // for a view without a model or with an image of the wrong size/type.
  std::vector<BaselinePose> track(const std::vector<CameraView>& views) const;

 private:
  std::vector<BaselineRobot> robots_;
  ColorBlobOptions options_;
};

struct FiducialOptions {
  bool subpixel = true;
};

class FiducialTracker {
 public:
  explicit FiducialTracker(std::vector<BaselineRobot> robots, FiducialOptions options = {});
  std::vector<BaselinePose> track(const std::vector<CameraView>& views) const;

 private:
  std::vector<BaselineRobot> robots_;
  FiducialOptions options_;
};

// Average of poses (positions arithmetically, headings as unit vectors).
Pose2 average_poses(const std::vector<Pose2>& poses);

}  // namespace mint::baselines
