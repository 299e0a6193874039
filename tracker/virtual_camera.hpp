#pragma once
// The virtual camera: renders a Scene through a camera's true homography
// (and lens) the way a cheap USB camera would deliver it: supersampled
// (anti-aliased), motion blur of each robot over the exposure, optical blur,
// uneven and changing lighting with vignetting, sensor noise and MJPEG
// compression; occluders on top. Seeded and deterministic: a pixel's value
// depends only on (seed, capture time, scene, pixel), not on which ROIs were
// asked for (MJPEG included: an ROI is coded in the full frame's blocks).
// Only the requested ROIs are rendered (plus the blocks and blur margin
// around them), so predictive cycles are cheap.
#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include "tracker/camera_model.hpp"
#include "tracker/frame_source.hpp"
#include "tracker/jpeg_codec.hpp"
#include "tracker/scene.hpp"

namespace mint::tracker {

struct RenderOptions {
  int supersample = 1;        // samples per pixel per axis (anti-aliasing)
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
  // Rendered in parts: each ROI of a frame on its own working images.
  Frame begin_capture(double t_s, const std::vector<cv::Rect>& rois) override;
  cv::Mat render_part(const Frame& frame, size_t i) override;

  // Simulates unplugging the camera: capture() then throws FrameSourceError.
  void set_connected(bool connected) { connected_ = connected; }
  // Fault injection: a frozen camera delivers its last frame again (same
  // pixels, index and stamp) until unfrozen. The frame is rendered once, at
  // the last capture's time and the scene as it stands now (call it
  // between cycles).
  void set_frozen(bool frozen);
  // Fault injection: the camera is knocked (its true geometry changes; the
  // tracker keeps its old calibration). `image_to_arena` as in the config.
  void move_to(const cv::Matx33d& image_to_arena);
  // Ground truth geometry (for tests and benchmarks only; never the tracker's).
  const CameraModel& true_model() const { return model_; }
  const RenderOptions& options() const { return config_.render; }
  void set_options(const RenderOptions& options);

 private:
  // What a frame of this camera shares with every other: where each pixel
  // looks in the arena, the floor it sees there, and the lighting that does
  // not change over time (vignetting, the pool of light). Built on first
  // use, rebuilt when the lighting or the options change. Robots, occluders,
  // the lighting's gain over time, blur, sensor noise and compression are
  // rendered anew in every frame: a camera never repeats a frame.
  struct StaticLayers {
    cv::Mat arena;                  // CV_32FC2 (H+2)x(W+2): arena inches of pixel centres -1..W x -1..H
    cv::Mat floor;                  // CV_8UC3 HxW: the floor (obstacles painted in)
    cv::Mat light;                  // CV_32FC1 HxW: vignetting x light pool (empty: neither)
    std::vector<double> light_key;  // the lighting and options `light` was made for
  };
  // How one robot is sampled over the exposure (see plan_exposure).
  struct RobotExposure {
    cv::Rect box;       // frame pixels it may cover, clipped to the region
    cv::Point origin;   // the box's corner before clipping (the sampling pattern's origin)
    int ss = 1, steps = 1, per_pass = 1;
    std::vector<cv::Matx23f> to_texture;  // arena -> texture px at each sub-exposure time
  };
  // Working buffers of one ROI's rendering, kept from frame to frame so that
  // rendering does not allocate (and fault in) fresh buffers every cycle.
  // An ROI is rendered in row bands on OpenCV's workers (a lone ROI on both
  // cores; nested inside the per-ROI workers they run in turn).
  struct BandScratch {
    std::vector<cv::Vec2f> row;    // the arena layer's row interpolated to one sample row
    std::vector<cv::Vec2f> arena;  // arena inches of the ss sample rows of one pixel row
    std::vector<int> phase;        // the sub-exposure each sample row starts with
    JpegCodec jpeg;                // this band's MJPEG (see code_rows)
    cv::Mat decoded;               // its storage
  };
  struct OccluderCover {
    cv::Rect box;  // frame pixels
    cv::Mat cover;  // CV_8UC1 coverage over box
    cv::Vec3f colour;
  };
  struct RenderScratch {
    cv::Mat lit, blurred, bytes;  // storage of the working images (see sized())
    std::vector<std::pair<size_t, RobotExposure>> robots;  // scene index, exposure over the region
    std::vector<OccluderCover> occluders;
    std::deque<BandScratch> bands;  // (JpegCodec does not move)
  };
  // Where an ROI is rendered (rendered contains coded contains the ROI: see plan_region).
  struct RegionPlan {
    cv::Rect roi, rendered, coded;
  };
  // A robot's texture as this camera samples it: premultiplied BGRA,
  // area-filtered to the spacing of the samples (supersample per pixel per
  // axis at the camera's scale), so that a sample stands for its share of
  // the pixel and a few samples are enough. Made on first use.
  struct RobotTexture {
    const uchar* source = nullptr;  // the scene's texture it was made from
    int ss = 0;                     // the supersampling it was made for
    cv::Mat premultiplied;          // CV_8UC4
    double scale = 1.0;             // scene texture px per texel
    float centre = 0, reach = 0;    // texels: the disc centre, and how far from it a sample reads any opaque texel
  };
  void prepare_static_layers();
  void prepare_textures();
  std::vector<double> light_key() const;
  RegionPlan plan_region(const cv::Rect& roi) const;
  // The steps of an ROI: what covers the region (robots' exposures,
  // occluders), then per band of rows: compose (floor, robots, occluders,
  // lighting), finish (blur, noise, 8 bits), code (MJPEG) into the ROI.
  cv::Mat render_region(double t_s, const cv::Rect& roi, RenderScratch& scratch) const;
  void plan_cover(const cv::Rect& region, RenderScratch& scratch) const;
  void compose_rows(double t_s, const cv::Rect& region, int v0, int v1, cv::Mat& lit, RenderScratch& scratch,
                    BandScratch& band) const;
  void finish_rows(double t_s, const RegionPlan& plan, int v0, int v1, RenderScratch& scratch) const;
  void code_rows(const RegionPlan& plan, int mcu0, int mcu1, cv::Mat& out, RenderScratch& scratch,
                 BandScratch& band) const;
  cv::Mat arena_grid(const cv::Rect& region) const;  // CV_32FC2 arena inches per pixel (a view of the layer)
  // The steps of drawing a robot: its exposure, the arena position of every
  // sample of a pixel row, then each pixel's samples and passes averaged and
  // composited in one go (no supersampled image is ever made).
  std::optional<RobotExposure> plan_exposure(const SceneRobot& robot, const RobotTexture& tex,
                                             const cv::Rect& region) const;
  void arena_samples(const RobotExposure& e, int v, BandScratch& scratch) const;
  void draw_rows(const RobotTexture& tex, const RobotExposure& e, int v0, int v1, const cv::Rect& region,
                 cv::Mat& out, BandScratch& scratch) const;

  VirtualCameraConfig config_;
  const Scene& scene_;
  uint64_t seed_;
  CameraModel model_;
  StaticLayers layers_;
  std::vector<RobotTexture> textures_;  // one per scene robot (made in begin_capture, read while rendering)
  // One per ROI of a frame (ROIs render in parallel). A deque: growing it
  // never moves the ones in use.
  std::deque<RenderScratch> scratch_;
  bool connected_ = true;
  uint64_t index_ = 0;
  double last_t_s_ = 0.0;        // the last capture's time (what a freeze repeats)
  std::optional<Frame> frozen_;  // while frozen: the whole frame delivered again
};

}  // namespace mint::tracker
