#pragma once
// The benchmark's virtual testbed: camera rigs calibrated from their own
// rendered floor-marker frames, robots moving along analytic paths (so the
// truth and its velocity are exact), and the SIFT tracker plus both
// baselines looking at the very same frames.
#include <cmath>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "tracker/calibrate/calibration.hpp"
#include "tracker/calibrate/coverage.hpp"
#include "tracker/camera_model.hpp"
#include "tracker/scene.hpp"
#include "tracker/virtual_camera.hpp"

namespace mint::bench {

struct RigCamera {
  tracker::CameraPose pose;                     // where it hangs (truth)
  std::optional<tracker::LensDistortion> lens;  // truth
};

struct Rig {
  std::string name;
  double width_in = 144, height_in = 120;
  std::vector<RigCamera> cameras;
};

// A rig's cameras after calibration: the renderer keeps the truth, the
// trackers get only the calibrated models.
struct CalibratedRig {
  Rig rig;
  std::vector<tracker::VirtualCameraConfig> truth;    // renderer configs
  std::vector<tracker::calibrate::CameraCalibration> calibration;  // what the markers gave
  std::vector<tracker::CameraModel> models;           // the trackers' view
  tracker::calibrate::CoverageReport coverage;
  // Calibration checked against the hidden truth (reporting only).
  std::vector<double> mean_error_in, max_error_in;
};

CalibratedRig calibrate_rig(const Rig& rig, const tracker::RenderOptions& render, unsigned seed, int layouts,
                            int frames_per_layout);

// A camera that delivers whole frames, as a USB camera does: the frame of
// time t is rendered (compressed, degraded) once, outside any timed region,
// and every capture of that instant crops it. The SIFT tracker's ROIs and the
// baselines' full frames are then byte for byte the same pixels, and the
// tracker's measured cost excludes the simulation's rendering.
class FullFrameCamera final : public tracker::FrameSource {
 public:
  explicit FullFrameCamera(std::shared_ptr<tracker::FrameSource> camera) : camera_(std::move(camera)) {}
  const std::string& id() const override { return camera_->id(); }
  cv::Size size() const override { return camera_->size(); }
  // Renders the frame of time t (no-op when it is the current one).
  const cv::Mat& prepare(double t_s);
  tracker::Frame capture(double t_s, const std::vector<cv::Rect>& rois) override;

 private:
  std::shared_ptr<tracker::FrameSource> camera_;
  cv::Mat full_;
  double t_s_ = NAN;
  uint64_t index_ = 0;
};

// A robot's path: pose and its time derivative at t.
struct PathState {
  Pose2 pose;
  Point2 velocity_in_s;
  double omega_rad_s = 0;
};
using Path = std::function<PathState(double t)>;

// Back and forth along a line through `centre` at `heading`, peak speed
// `speed_in_s`, amplitude `amplitude_in` (the robot drives forward/back).
Path shuttle(Point2 centre, double heading, double amplitude_in, double speed_in_s, double phase);
// Around a circle, driving along its tangent.
Path circle(Point2 centre, double radius_in, double speed_in_s, double phase);

}  // namespace mint::bench
