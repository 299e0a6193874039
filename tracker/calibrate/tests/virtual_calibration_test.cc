// Calibrating a virtual camera from its own rendered floor-marker frames
// (all degradations on, lens distortion) recovers its hidden geometry.
#include <cppunit/extensions/HelperMacros.h>

#include <chrono>
#include <cstdio>

#include "tracker/calibrate/tests/render_helper.hpp"
#include "tracker/calibrate/virtual_markers.hpp"

using namespace mint;
using namespace mint::tracker::calibrate;

namespace {

// Worst floor distance between calibration and truth over the image.
double max_error_in(const CameraCalibration& cal, const tracker::CameraModel& truth) {
  double worst = 0;
  for (int y = 8; y < 480; y += 24)
    for (int x = 8; x < 640; x += 24)
      worst = std::max(worst, distance(cal.to_arena({double(x), double(y)}), truth.image_to_arena(cv::Point2d(x, y))));
  return worst;
}

std::vector<MarkerLayout> two_layouts() {
  MarkerLayout a = testing::marker_grid({0, 0}, {144, 120}, 12, 10, 6.0, 0, 23.0);
  MarkerLayout b = testing::marker_grid({6, 6}, {138, 114}, 11, 9, 6.0, 0, 41.0);
  a.dictionary = b.dictionary = "DICT_4X4_250";
  return {a, b};
}

}  // namespace

class VirtualCalibrationTest : public CppUnit::TestFixture {
  CPPUNIT_TEST_SUITE(VirtualCalibrationTest);
  CPPUNIT_TEST(degraded_distorted_camera_is_recovered);
  CPPUNIT_TEST(marker_polygons_follow_the_layout);
  CPPUNIT_TEST_SUITE_END();

 public:
  void degraded_distorted_camera_is_recovered() {
    tracker::CameraPose pose;
    pose.center_in = {70, 60};
    pose.px_per_in = 8.89;
    pose.yaw_deg = 20;
    pose.tilt_deg = 6;
    tracker::VirtualCameraConfig cfg;
    cfg.id = "cam0";
    cfg.image_to_arena = tracker::homography_from_pose(pose);
    cfg.lens = tracker::LensDistortion{cv::Matx33d(600, 0, 319.5, 0, 600, 239.5, 0, 0, 1), {-0.08, 0.01, 0, 0}};
    VirtualCalibrationOptions opts;
    opts.fit.fit_distortion = true;
    opts.marker_radius_in = 60;
    opts.frames_per_layout = 2;
    opts.nominal_center_in = pose.center_in;
    const auto t0 = std::chrono::steady_clock::now();
    const CameraCalibration cal = calibrate_virtual_camera(cfg, two_layouts(), 144, 120, 3, opts);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    const tracker::CameraModel truth("cam0", cfg.size, cfg.image_to_arena, cfg.lens);
    const double err = max_error_in(cal, truth);
    std::printf("\n  virtual calibration: %d markers, rms %.3f px, inset %.2f px, max floor error %.4f in (%.0f ms)\n",
                cal.markers_seen, cal.rms_reprojection_px, cal.corner_inset_px, err, ms);
    CPPUNIT_ASSERT(cal.markers_seen >= 30);
    CPPUNIT_ASSERT(err < 0.06);
  }

  void marker_polygons_follow_the_layout() {
    MarkerLayout layout;
    layout.corners_in[3] = square_marker_corners({10, 10}, 6.0, 0.0);
    const auto polys = marker_polygons(layout, 10.0);
    CPPUNIT_ASSERT(polys.size() >= 3);
    // Quiet zone: one cell (1 in for a 4x4 marker of 6 in) around the square.
    CPPUNIT_ASSERT_DOUBLES_EQUAL(6.0, polys[0].polygon_in[0].x, 1e-9);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(14.0, polys[0].polygon_in[0].y, 1e-9);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(7.0, polys[1].polygon_in[0].x, 1e-9);
    const Point2 far{100, 100};
    CPPUNIT_ASSERT(marker_polygons(layout, 0.5, &far, 20).empty());
  }
};

CPPUNIT_TEST_SUITE_REGISTRATION(VirtualCalibrationTest);
