#pragma once
// The virtual camera: renders a Scene through a camera's true homography
// (and lens) the way a cheap USB camera would deliver it: supersampled
// (anti-aliased), motion blur of each robot over the exposure, optical blur,
// uneven and changing lighting with vignetting, sensor noise and MJPEG
// compression; occluders on top. Seeded and deterministic: a pixel's value
// depends only on (seed, capture time, scene, pixel), not on which ROIs were
// asked for (exactly without compression; with MJPEG up to a few gray levels
// of coding context, most at ROI borders). Only the requested
// ROIs are rendered (plus a small margin), so predictive cycles are cheap.
#include <cstdint>
#include <optional>
#include <string>

#include "tracker/camera_model.hpp"
#include "tracker/frame_source.hpp"
#include "tracker/scene.hpp"

namespace mint::tracker {

struct RenderOptions {
  int supersample = 3;        // samples per pixel per axis (anti-aliasing)
  double noise_sigma = 3.0;   // sensor noise, gray levels (0 = none)
  double blur_sigma = 0.7;    // optical blur, px (0 = none)
  double exposure_s = 0.010;  // motion blur of moving robots (0 = none)
  int jpeg_quality = 85;      // MJPEG compression (0 = none)
  double vignetting = 0.25;   // relative darkening in the image corners
  bool lighting = true;       // scene lighting (spot, flicker) on/off
};

// Clean renders: no noise, blur, compression or lighting (still anti-aliased).
RenderOptions clean_render_options();

struct VirtualCameraConfig {
  std::string id;
  cv::Size size{640, 480};
  cv::Matx33d image_to_arena = cv::Matx33d::eye();  // TRUE homography (undistorted px -> in)
  std::optional<LensDistortion> lens;
  RenderOptions render;
};

class VirtualCamera final : public FrameSource {
 public:
  // The scene must outlive the camera. Throws CameraModelError/std::invalid_argument
  // for a bad configuration (naming the camera).
  VirtualCamera(VirtualCameraConfig config, const Scene& scene, uint64_t seed);

  const std::string& id() const override { return config_.id; }
  cv::Size size() const override { return config_.size; }
  Frame capture(double t_s, const std::vector<cv::Rect>& rois) override;

  // Simulates unplugging the camera: capture() then throws FrameSourceError.
  void set_connected(bool connected) { connected_ = connected; }
  // Ground truth geometry (for tests and benchmarks only; never the tracker's).
  const CameraModel& true_model() const { return model_; }
  const RenderOptions& options() const { return config_.render; }
  void set_options(const RenderOptions& options);

 private:
  cv::Mat render_region(double t_s, const cv::Rect& region) const;
  cv::Mat arena_grid(const cv::Rect& region, int ss) const;  // CV_32FC2 arena inches per sample

  VirtualCameraConfig config_;
  const Scene& scene_;
  uint64_t seed_;
  CameraModel model_;
  cv::Mat ideal_map_;  // CV_64FC2, (W+2)x(H+2): undistorted px of captured px (-1..W, -1..H)
  bool connected_ = true;
  uint64_t index_ = 0;
};

}  // namespace mint::tracker
