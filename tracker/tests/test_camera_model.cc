// Camera model: pose -> homography geometry, round trips with tilt and lens
// distortion, ROI of a disc, footprint, clear errors for bad models.
#include <cppunit/extensions/HelperMacros.h>

#include <cmath>

#include "tracker/camera_model.hpp"

using namespace mint;
using namespace mint::tracker;

class CameraModelTest : public CppUnit::TestFixture {
  CPPUNIT_TEST_SUITE(CameraModelTest);
  CPPUNIT_TEST(pose_homography_puts_centre_and_scale_right);
  CPPUNIT_TEST(yaw_rotates_the_image_axes);
  CPPUNIT_TEST(round_trip_with_tilt_and_lens);
  CPPUNIT_TEST(many_points_project_as_each_alone);
  CPPUNIT_TEST(disc_roi_contains_the_disc_and_is_clipped);
  CPPUNIT_TEST(footprint_is_the_imaged_area);
  CPPUNIT_TEST(bad_models_name_the_camera);
  CPPUNIT_TEST_SUITE_END();

  static CameraPose pose(double x, double y, double yaw = 0, double tilt = 0) {
    CameraPose p;
    p.center_in = {x, y};
    p.yaw_deg = yaw;
    p.tilt_deg = tilt;
    return p;
  }

 public:
  void pose_homography_puts_centre_and_scale_right() {
    const CameraModel m("cam0", {640, 480}, homography_from_pose(pose(36, 27)));
    const Point2 c = m.image_to_arena(cv::Point2d(319.5, 239.5));
    CPPUNIT_ASSERT_DOUBLES_EQUAL(36.0, c.x, 1e-9);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(27.0, c.y, 1e-9);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(8.89, m.px_per_in_at({36, 27}), 1e-6);
    // Image y grows downwards, arena y upwards.
    const Point2 up = m.image_to_arena(cv::Point2d(319.5, 239.5 - 88.9));
    CPPUNIT_ASSERT_DOUBLES_EQUAL(37.0, up.y, 1e-6);
  }

  void yaw_rotates_the_image_axes() {
    const CameraModel m("cam0", {640, 480}, homography_from_pose(pose(50, 50, 90)));
    // Image +x now points along arena +y.
    const Point2 a = m.image_to_arena(cv::Point2d(319.5 + 8.89, 239.5));
    CPPUNIT_ASSERT_DOUBLES_EQUAL(50.0, a.x, 1e-6);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(51.0, a.y, 1e-6);
  }

  void round_trip_with_tilt_and_lens() {
    LensDistortion lens;
    lens.camera_matrix = cv::Matx33d(600, 0, 319.5, 0, 600, 239.5, 0, 0, 1);
    lens.coefficients = {-0.25, 0.08, 0.0005, -0.0003, 0.0};
    const CameraModel m("cam1", {640, 480}, homography_from_pose(pose(70, 60, 30, 10)), lens);
    for (double u : {0.0, 100.0, 319.5, 639.0})
      for (double v : {0.0, 239.5, 479.0}) {
        const Point2 a = m.image_to_arena(cv::Point2d(u, v));
        const auto back = m.arena_to_image(a);
        CPPUNIT_ASSERT(back.has_value());
        CPPUNIT_ASSERT_DOUBLES_EQUAL(u, back->x, 1e-3);
        CPPUNIT_ASSERT_DOUBLES_EQUAL(v, back->y, 1e-3);
      }
    CPPUNIT_ASSERT(m.sees(m.image_to_arena(cv::Point2d(5, 5))));
    CPPUNIT_ASSERT(!m.sees({-500, -500}));
  }

  void many_points_project_as_each_alone() {
    LensDistortion lens;
    lens.camera_matrix = cv::Matx33d(600, 0, 319.5, 0, 600, 239.5, 0, 0, 1);
    lens.coefficients = {-0.25, 0.08, 0.0005, -0.0003, 0.0};
    const CameraModel m("cam1", {640, 480}, homography_from_pose(pose(70, 60, 30, 10)), lens);
    // Inside, near the edge, outside the image (still imaged), and far
    // beyond the horizon of the tilted camera (not imaged).
    const std::vector<Point2> pts{{70, 60}, {40, 45}, {110, 80}, {150, 60}, {70, 4000}, {70, -4000}};
    const auto batch = m.arena_to_image(pts);
    CPPUNIT_ASSERT_EQUAL(pts.size(), batch.size());
    const cv::Matx33d to_image = m.image_to_arena_homography().inv();
    int imaged = 0;
    for (size_t i = 0; i < pts.size(); ++i) {
      const auto alone = m.arena_to_image(pts[i]);
      CPPUNIT_ASSERT_EQUAL(alone.has_value(), batch[i].has_value());
      if (!batch[i]) continue;
      ++imaged;
      const cv::Vec3d q = to_image * cv::Vec3d(pts[i].x, pts[i].y, 1.0);
      const cv::Point2d expected = m.distort({cv::Point2d(q[0] / q[2], q[1] / q[2])})[0];
      CPPUNIT_ASSERT_DOUBLES_EQUAL(expected.x, batch[i]->x, 1e-9);
      CPPUNIT_ASSERT_DOUBLES_EQUAL(expected.y, batch[i]->y, 1e-9);
      CPPUNIT_ASSERT_DOUBLES_EQUAL(alone->x, batch[i]->x, 1e-9);
      CPPUNIT_ASSERT_DOUBLES_EQUAL(alone->y, batch[i]->y, 1e-9);
    }
    CPPUNIT_ASSERT_EQUAL(4, imaged);
    CPPUNIT_ASSERT(m.arena_to_image(std::vector<Point2>{}).empty());
  }

  void disc_roi_contains_the_disc_and_is_clipped() {
    const CameraModel m("cam0", {640, 480}, homography_from_pose(pose(36, 27, 20)));
    const cv::Rect r = m.roi_for_disc({36, 27}, 6.0);
    for (int k = 0; k < 36; ++k) {
      const double a = k * 10 * kPi / 180;
      const auto q = m.arena_to_image({36 + 6 * std::cos(a), 27 + 6 * std::sin(a)});
      CPPUNIT_ASSERT(q && r.contains(cv::Point(cvRound(q->x), cvRound(q->y))));
    }
    CPPUNIT_ASSERT(r.width < 2 * 6 * 8.89 + 4);
    // Half outside the image: clipped, still the visible half.
    const Point2 edge = m.image_to_arena(cv::Point2d(0, 240));
    const cv::Rect h = m.roi_for_disc(edge, 6.0);
    CPPUNIT_ASSERT_EQUAL(0, h.x);
    CPPUNIT_ASSERT(h.width > 40 && h.width < 70);
    CPPUNIT_ASSERT(m.roi_for_disc({300, 300}, 6.0).empty());
  }

  void footprint_is_the_imaged_area() {
    const CameraModel m("cam0", {640, 480}, homography_from_pose(pose(36, 27, 45)));
    const Polygon f = m.footprint();
    double area = 0;
    for (size_t i = 0, j = f.size() - 1; i < f.size(); j = i++) area += f[j].x * f[i].y - f[i].x * f[j].y;
    CPPUNIT_ASSERT_DOUBLES_EQUAL(640.0 * 480.0 / (8.89 * 8.89), std::abs(area) / 2, 1.0);
    CPPUNIT_ASSERT(inside(f, {36, 27}));
    CPPUNIT_ASSERT(!inside(f, {36 + 50, 27}));
  }

  void bad_models_name_the_camera() {
    try {
      CameraModel("cam7", {640, 480}, cv::Matx33d::zeros());
      CPPUNIT_FAIL("singular homography accepted");
    } catch (const CameraModelError& e) {
      CPPUNIT_ASSERT(std::string(e.what()).find("cam7") != std::string::npos);
    }
    LensDistortion bad;
    bad.coefficients = {0.1, 0.2};
    CPPUNIT_ASSERT_THROW(CameraModel("cam8", {640, 480}, homography_from_pose(pose(10, 10)), bad), CameraModelError);
    CPPUNIT_ASSERT_THROW(CameraModel("cam9", {0, 480}, homography_from_pose(pose(10, 10))), CameraModelError);
    CameraPose p = pose(10, 10, 0, 75);
    CPPUNIT_ASSERT_THROW(homography_from_pose(p), CameraModelError);
  }
};

CPPUNIT_TEST_SUITE_REGISTRATION(CameraModelTest);
