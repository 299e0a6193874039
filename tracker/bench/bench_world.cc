#include "tracker/bench/bench_world.hpp"

#include <cmath>

#include "tracker/calibrate/calibration_file.hpp"
#include "tracker/calibrate/virtual_markers.hpp"

namespace mint::bench {
namespace {

// Marker grids (DICT_4X4_1000, 6 in markers every 12 in), each layout shifted
// and turned, like re-laying the markers between photos.
std::vector<tracker::calibrate::MarkerLayout> marker_layouts(double w, double h, int count) {
  std::vector<tracker::calibrate::MarkerLayout> out;
  for (int l = 0; l < count; ++l) {
    tracker::calibrate::MarkerLayout layout;
    layout.dictionary = "DICT_4X4_1000";
    const double ox = 6.0 + 4.0 * l, oy = 6.0 + 3.0 * ((l * 5) % 4);
    int id = 0;
    for (double y = oy; y < h - 3.0; y += 12.0)
      for (double x = ox; x < w - 3.0; x += 12.0, ++id)
        layout.corners_in[id] =
            tracker::calibrate::square_marker_corners({x, y}, 6.0, (17.0 * id + 29.0 * l) * kPi / 180.0);
    out.push_back(std::move(layout));
  }
  return out;
}

}  // namespace

CalibratedRig calibrate_rig(const Rig& rig, const tracker::RenderOptions& render, unsigned seed, int layouts,
                            int frames_per_layout) {
  CalibratedRig out;
  out.rig = rig;
  const auto marker_sets = marker_layouts(rig.width_in, rig.height_in, layouts);
  for (size_t c = 0; c < rig.cameras.size(); ++c) {
    const RigCamera& cam = rig.cameras[c];
    tracker::VirtualCameraConfig cfg;
    cfg.id = "cam" + std::to_string(c);
    cfg.size = cam.pose.size;
    cfg.image_to_arena = tracker::homography_from_pose(cam.pose);
    cfg.lens = cam.lens;
    cfg.render = render;
    out.truth.push_back(cfg);

    tracker::calibrate::VirtualCalibrationOptions opts;
    opts.fit.fit_distortion = true;
    opts.frames_per_layout = frames_per_layout;
    // The installer knows roughly where a camera looks (its configured aim):
    // lay only markers that can be in view, to keep rendering cheap.
    opts.nominal_center_in = cam.pose.center_in;
    opts.marker_radius_in = 0.5 * std::hypot(cfg.size.width, cfg.size.height) / cam.pose.px_per_in + 15.0;
    opts.first_time_s = 1000.0 + 10.0 * c;
    auto cal = tracker::calibrate::calibrate_virtual_camera(cfg, marker_sets, rig.width_in, rig.height_in,
                                                            seed + 31 * c, opts);
    out.models.push_back(tracker::calibrate::to_camera_model(cal));

    const tracker::CameraModel truth(cfg.id, cfg.size, cfg.image_to_arena, cfg.lens);
    double sum = 0, worst = 0;
    int n = 0;
    for (int y = 8; y < cfg.size.height; y += 16)
      for (int x = 8; x < cfg.size.width; x += 16, ++n) {
        const double e = distance(cal.to_arena({double(x), double(y)}), truth.image_to_arena(cv::Point2d(x, y)));
        sum += e;
        worst = std::max(worst, e);
      }
    out.mean_error_in.push_back(sum / n);
    out.max_error_in.push_back(worst);
    out.calibration.push_back(std::move(cal));
  }
  out.coverage = tracker::calibrate::check_coverage(out.calibration, rig.width_in, rig.height_in, {1.0, 0.0});
  return out;
}

const cv::Mat& FullFrameCamera::prepare(double t_s) {
  if (full_.empty() || t_s != t_s_) {
    full_ = camera_->capture(t_s, {}).images.at(0);
    t_s_ = t_s;
  }
  return full_;
}

tracker::Frame FullFrameCamera::capture(double t_s, const std::vector<cv::Rect>& rois) {
  return tracker::crop_frame(id(), index_++, t_s, prepare(t_s), rois);
}

Path shuttle(Point2 centre, double heading, double amplitude_in, double speed_in_s, double phase) {
  const double w = speed_in_s / amplitude_in;  // peak speed = A * w
  return [=](double t) {
    const double s = amplitude_in * std::sin(w * t + phase), v = amplitude_in * w * std::cos(w * t + phase);
    PathState p;
    p.pose = {centre.x + s * std::cos(heading), centre.y + s * std::sin(heading), heading};
    p.velocity_in_s = {v * std::cos(heading), v * std::sin(heading)};
    return p;
  };
}

Path circle(Point2 centre, double radius_in, double speed_in_s, double phase) {
  const double w = speed_in_s / radius_in;
  return [=](double t) {
    const double a = w * t + phase;
    PathState p;
    p.pose = {centre.x + radius_in * std::cos(a), centre.y + radius_in * std::sin(a), wrap_angle(a + kPi / 2)};
    p.velocity_in_s = {-radius_in * w * std::sin(a), radius_in * w * std::cos(a)};
    p.omega_rad_s = w;
    return p;
  };
}

}  // namespace mint::bench
