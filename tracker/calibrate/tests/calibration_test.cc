// Calibration recovers a known homography (with and without lens
// distortion), rejects a misplaced marker, and names bad input.
#include <cppunit/extensions/HelperMacros.h>

#include <cstdio>
#include <fstream>

#include "tracker/calibrate/calibration.hpp"
#include "tracker/calibrate/tests/render_helper.hpp"
#include "tracker/calibrate/calibration_file.hpp"
#include "tracker/calibrate/testbed_writer.hpp"

#include <yaml-cpp/yaml.h>

using namespace mint;
using namespace mint::tracker::calibrate;

namespace {

const cv::Size kSize(640, 480);

// Largest distance on the floor between where the calibration and the truth
// put the same pixel, over a grid of image points.
double max_floor_error_in(const CameraCalibration& cal, const cv::Matx33d& true_arena_to_px,
                          const LensDistortion* lens = nullptr) {
  const cv::Matx33d truth = true_arena_to_px.inv();
  double worst = 0;
  for (int y = 10; y < kSize.height; y += 40)
    for (int x = 10; x < kSize.width; x += 40) {
      cv::Point2d u(x, y);
      if (lens) {
        std::vector<cv::Point2d> in{u}, out;
        cv::undistortPoints(in, out, lens->camera_matrix, cv::Vec4d(lens->k1, lens->k2, 0, 0), cv::noArray(),
                            lens->camera_matrix, testing::kExactUndistort);
        u = out[0];
      }
      const cv::Vec3d t = truth * cv::Vec3d(u.x, u.y, 1);
      const Point2 est = cal.to_arena({double(x), double(y)});
      worst = std::max(worst, distance(est, Point2{t[0] / t[2], t[1] / t[2]}));
    }
  return worst;
}

// Markers over the footprint of a camera centred at (60, 50), ~72 x 54 in.
MarkerLayout layout_for_camera() { return testing::marker_grid({26, 25}, {94, 75}, 5, 4, 6.0, 0, 17.0); }

std::string write_temp(const std::string& name, const std::string& text) {
  const std::string path = "/tmp/mint_calib_test_" + name;
  std::ofstream(path) << text;
  return path;
}

}  // namespace

class CalibrationTest : public CppUnit::TestFixture {
  CPPUNIT_TEST_SUITE(CalibrationTest);
  CPPUNIT_TEST(recovers_known_homography_of_rotated_tilted_camera);
  CPPUNIT_TEST(recovers_lens_distortion);
  CPPUNIT_TEST(rejects_misplaced_marker);
  CPPUNIT_TEST(too_few_markers_is_an_error);
  CPPUNIT_TEST(empty_image_is_an_error);
  CPPUNIT_TEST(layout_file_errors_name_the_line);
  CPPUNIT_TEST(layout_file_round_trip);
  CPPUNIT_TEST(calibration_file_round_trip_and_section);
  CPPUNIT_TEST_SUITE_END();

 public:
  void recovers_known_homography_of_rotated_tilted_camera() {
    const MarkerLayout layout = layout_for_camera();
    const auto floor = testing::marker_floor(layout, 144, 120);
    const cv::Matx33d truth = testing::overhead_camera({60, 50}, 8.89, 30.0, 1.5e-4);
    const cv::Mat img = testing::add_noise(testing::render_view(floor, truth, kSize), 3.0, 7);
    const CameraCalibration cal = calibrate_camera("cam0", {img}, layout);
    const double err = max_floor_error_in(cal, truth);
    std::printf("\n  homography: %d markers, rms %.3f px, max floor error %.4f in\n", cal.markers_seen,
                cal.rms_reprojection_px, err);
    CPPUNIT_ASSERT(cal.markers_seen >= 14);
    CPPUNIT_ASSERT(cal.rms_reprojection_px < 0.3);  // noise sigma 3 grey levels
    CPPUNIT_ASSERT(err < 0.03);
    // The inverse mapping agrees too.
    const cv::Point2d px = cal.to_image({60, 50});
    const cv::Vec3d t = truth * cv::Vec3d(60, 50, 1);
    CPPUNIT_ASSERT(std::hypot(px.x - t[0] / t[2], px.y - t[1] / t[2]) < 0.3);
  }

  void recovers_lens_distortion() {
    const MarkerLayout layout = layout_for_camera();
    const auto floor = testing::marker_floor(layout, 144, 120);
    const cv::Matx33d truth = testing::overhead_camera({60, 50}, 8.89, -12.0);
    LensDistortion lens;
    lens.camera_matrix = cv::Matx33d(576, 0, 319.5, 0, 576, 239.5, 0, 0, 1);
    lens.k1 = -0.12;  // barrel: ~5 px at the image corners
    lens.k2 = 0.02;
    const cv::Mat img = testing::render_view(floor, truth, kSize, &lens, 2);
    CalibrationOptions plain;
    plain.ransac_threshold_px = 10;  // keep all corners so the comparison is fair
    const CameraCalibration without = calibrate_camera("cam0", {img}, layout, plain);
    CalibrationOptions with;
    with.fit_distortion = true;
    const CameraCalibration fitted = calibrate_camera("cam0", {img}, layout, with);
    const double err_without = max_floor_error_in(without, truth, &lens);
    const double err_with = max_floor_error_in(fitted, truth, &lens);
    std::printf("\n  distortion: rms %.3f px -> %.3f px, max floor error %.3f in -> %.4f in\n",
                without.rms_reprojection_px, fitted.rms_reprojection_px, err_without, err_with);
    CPPUNIT_ASSERT(fitted.distortion.has_value());
    CPPUNIT_ASSERT(without.rms_reprojection_px > 0.8);
    CPPUNIT_ASSERT(fitted.rms_reprojection_px < 0.3);
    CPPUNIT_ASSERT(err_with < 0.04);
  }

  void rejects_misplaced_marker() {
    MarkerLayout layout = layout_for_camera();
    const auto floor = testing::marker_floor(layout, 144, 120);
    const cv::Matx33d truth = testing::overhead_camera({60, 50}, 8.89, 0.0);
    const cv::Mat img = testing::render_view(floor, truth, kSize);
    // The survey says marker 7 lies 5 in further right than it does.
    for (auto& c : layout.corners_in[7]) c.x += 5.0;
    const CameraCalibration cal = calibrate_camera("cam0", {img}, layout);
    CPPUNIT_ASSERT_EQUAL(4, cal.corners_rejected);
    CPPUNIT_ASSERT(max_floor_error_in(cal, truth) < 0.05);
  }

  void too_few_markers_is_an_error() {
    const MarkerLayout layout = testing::marker_grid({50, 40}, {70, 60}, 3, 1, 5.0);
    const auto floor = testing::marker_floor(layout, 144, 120);
    const cv::Mat img = testing::render_view(floor, testing::overhead_camera({60, 50}, 8.89, 0.0), kSize);
    try {
      calibrate_camera("cam3", {img}, layout);
      CPPUNIT_FAIL("expected CalibrationError");
    } catch (const CalibrationError& e) {
      const std::string msg = e.what();
      CPPUNIT_ASSERT(msg.find("cam3") != std::string::npos);
      CPPUNIT_ASSERT(msg.find("3 known markers") != std::string::npos);
    }
  }

  void empty_image_is_an_error() {
    CPPUNIT_ASSERT_THROW(calibrate_camera("cam0", {cv::Mat()}, layout_for_camera()), CalibrationError);
    CPPUNIT_ASSERT_THROW(calibrate_camera("cam0", {}, layout_for_camera()), CalibrationError);
  }

  void layout_file_errors_name_the_line() {
    const std::string path = write_temp("bad.yml",
                                        "dictionary: DICT_4X4_50\n"
                                        "markers:\n"
                                        "  - {id: 0, center_in: [10, 10], size_in: 6}\n"
                                        "  - {id: 1, center_in: [10, oops], size_in: 6}\n");
    try {
      load_marker_layout(path);
      CPPUNIT_FAIL("expected CalibrationError");
    } catch (const CalibrationError& e) {
      const std::string msg = e.what();
      CPPUNIT_ASSERT_MESSAGE(msg, msg.find(":4") != std::string::npos);
      CPPUNIT_ASSERT_MESSAGE(msg, msg.find("center_in") != std::string::npos);
    }
    CPPUNIT_ASSERT_THROW(load_marker_layout(write_temp("dict.yml", "dictionary: DICT_9X9\nmarkers: []\n")),
                         CalibrationError);
    CPPUNIT_ASSERT_THROW(load_marker_layout("/nonexistent/markers.yml"), CalibrationError);
    CPPUNIT_ASSERT_THROW(load_marker_layout(write_temp("dup.yml",
                                                       "markers:\n"
                                                       "  - {id: 2, center_in: [10, 10], size_in: 6}\n"
                                                       "  - {id: 2, center_in: [30, 10], size_in: 6}\n")),
                         CalibrationError);
  }

  void layout_file_round_trip() {
    const std::string path = write_temp("good.yml",
                                        "dictionary: DICT_APRILTAG_36h11\n"
                                        "markers:\n"
                                        "  - {id: 5, center_in: [20, 30], size_in: 4, yaw_deg: 90}\n"
                                        "  - {id: 6, corners_in: [[0, 4], [4, 4], [4, 0], [0, 0]]}\n");
    const MarkerLayout layout = load_marker_layout(path);
    CPPUNIT_ASSERT_EQUAL(std::string("DICT_APRILTAG_36h11"), layout.dictionary);
    CPPUNIT_ASSERT_EQUAL(size_t(2), layout.corners_in.size());
    // Rotated 90 degrees CCW: the printed top-left corner is now bottom-left.
    const Point2 tl = layout.corners_in.at(5)[0];
    CPPUNIT_ASSERT_DOUBLES_EQUAL(18.0, tl.x, 1e-9);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(28.0, tl.y, 1e-9);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(4.0, layout.corners_in.at(6)[1].x, 1e-9);
  }

  void calibration_file_round_trip_and_section() {
    CameraCalibration cal;
    cal.camera_id = "cam2";
    cal.source = "/dev/video2";
    cal.image_size = kSize;
    cal.image_to_arena = cv::Matx33d(0.1125, 0.001, 3.5, -0.002, -0.1125, 80.25, 1e-6, 0, 1);
    cal.distortion = LensDistortion{cv::Matx33d(576, 0, 319.5, 0, 576, 239.5, 0, 0, 1), -0.1, 0.01};
    const std::string dir = "/tmp/mint_calib_test_out";
    const std::string section = write_testbed_cameras({cal}, dir);
    const CameraCalibration back = load_calibration_file(dir + "/cam2.calib.yml");
    for (int i = 0; i < 9; ++i)
      CPPUNIT_ASSERT_DOUBLES_EQUAL(cal.image_to_arena(i / 3, i % 3), back.image_to_arena(i / 3, i % 3), 1e-12);
    CPPUNIT_ASSERT(back.distortion.has_value());
    CPPUNIT_ASSERT_DOUBLES_EQUAL(-0.1, back.distortion->k1, 1e-12);
    const YAML::Node cam = YAML::LoadFile(section)["cameras"][0];
    CPPUNIT_ASSERT_EQUAL(std::string("cam2"), cam["id"].as<std::string>());
    CPPUNIT_ASSERT_EQUAL(std::string("/dev/video2"), cam["source"].as<std::string>());
    CPPUNIT_ASSERT_EQUAL(640, cam["size"][0].as<int>());
    CPPUNIT_ASSERT_EQUAL(std::string("cam2.calib.yml"), cam["calibration"].as<std::string>());
    // The tracker's camera model maps pixels the same way as the calibration.
    const tracker::CameraModel model = to_camera_model(back);
    const Point2 a = model.image_to_arena(cv::Point2d(500, 100));
    const Point2 b = back.to_arena({500, 100});
    CPPUNIT_ASSERT(distance(a, b) < 1e-6);
    CPPUNIT_ASSERT_THROW(load_calibration_file(write_temp("badcal.yml", "size: [640, 480]\nhomography: [1, 2]\n")),
                         CalibrationError);
    // A singular lens matrix (found by the fuzzer): refused naming the file,
    // not later by the camera model without it.
    const std::string singular = write_temp("singular.yml",
                                            "size: [640, 480]\nhomography: [1, 0, 0, 0, 1, 0, 0, 0, 1]\n"
                                            "distortion: {camera_matrix: [0, 0, 0, 0, 0, 0, 0, 0, 1], k1: 0, k2: 0}\n");
    try {
      load_calibration_file(singular);
      CPPUNIT_FAIL("a singular lens matrix was accepted");
    } catch (const CalibrationError& e) {
      const std::string m = e.what();
      CPPUNIT_ASSERT_MESSAGE(
          m, m.find("singular.yml") != std::string::npos && m.find("lens camera matrix") != std::string::npos);
    }
    // Whatever else the camera model refuses (here a size no camera has) also names the file.
    try {
      load_calibration_file(write_temp("huge.yml", "size: [64640, 480]\nhomography: [1, 0, 0, 0, 1, 0, 0, 0, 1]\n"));
      CPPUNIT_FAIL("a 64640 px wide camera was accepted");
    } catch (const CalibrationError& e) {
      CPPUNIT_ASSERT_MESSAGE(e.what(), std::string(e.what()).find("huge.yml") != std::string::npos);
    }
    CPPUNIT_ASSERT_THROW(load_calibration_file(write_temp("nan.yml",
                                                          "size: [640, 480]\n"
                                                          "homography: [1, 0, 0, 0, .nan, 0, 0, 0, 1]\n")),
                         CalibrationError);
  }
};

CPPUNIT_TEST_SUITE_REGISTRATION(CalibrationTest);
