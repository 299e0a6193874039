// The coverage check finds a gap between cameras and says where it is.
#include <cppunit/extensions/HelperMacros.h>

#include "tracker/calibrate/coverage.hpp"
#include "tracker/calibrate/tests/render_helper.hpp"

using namespace mint;
using namespace mint::tracker::calibrate;

namespace {

CameraCalibration camera_at(const std::string& id, Point2 centre, double px_per_in = 8.89, double yaw = 0) {
  CameraCalibration cal;
  cal.camera_id = id;
  cal.image_size = {640, 480};
  cal.image_to_arena = testing::overhead_camera(centre, px_per_in, yaw).inv();
  return cal;
}

}  // namespace

class CoverageTest : public CppUnit::TestFixture {
  CPPUNIT_TEST_SUITE(CoverageTest);
  CPPUNIT_TEST(four_overlapping_cameras_leave_no_gap);
  CPPUNIT_TEST(gap_between_cameras_is_found_and_located);
  CPPUNIT_TEST(margin_turns_a_thin_seam_into_a_gap);
  CPPUNIT_TEST(footprint_follows_the_homography);
  CPPUNIT_TEST(drawing_has_the_arena_size);
  CPPUNIT_TEST_SUITE_END();

 public:
  // A 640x480 camera at 8.89 px/in sees 72 x 54 in; four of them on a
  // 2 x 2 grid cover the 10 x 12 ft arena only at a coarser resolution.
  void four_overlapping_cameras_leave_no_gap() {
    const double ppi = 7.8;  // 82 x 61.5 in each
    const std::vector<CameraCalibration> cams = {camera_at("c0", {36, 30}, ppi), camera_at("c1", {108, 30}, ppi),
                                                 camera_at("c2", {36, 90}, ppi), camera_at("c3", {108, 90}, ppi)};
    const CoverageReport r = check_coverage(cams, 144, 120);
    CPPUNIT_ASSERT_MESSAGE(describe_gaps(r), r.gaps.empty());
    CPPUNIT_ASSERT_DOUBLES_EQUAL(1.0, r.covered_fraction, 1e-12);
    CPPUNIT_ASSERT(r.overlap_fraction > 0.0);
  }

  void gap_between_cameras_is_found_and_located() {
    // Two cameras side by side with a 10 in strip between them (x 66..76),
    // and nothing above y = 77 near... restrict to a 144 x 54 arena.
    const std::vector<CameraCalibration> cams = {camera_at("left", {30, 27}), camera_at("right", {112, 27})};
    const CoverageReport r = check_coverage(cams, 144, 54, {0.5, 0.0});
    // left sees x 0..66, right sees x 76..148: one gap x 66..76, full height.
    CPPUNIT_ASSERT_EQUAL_MESSAGE(describe_gaps(r), size_t(1), r.gaps.size());
    const GapRegion& g = r.gaps[0];
    CPPUNIT_ASSERT_DOUBLES_EQUAL(66.0, g.min_x_in, 0.6);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(76.0, g.max_x_in, 0.6);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(0.0, g.min_y_in, 0.6);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(54.0, g.max_y_in, 0.6);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(10.0 * 54.0, g.area_in2, 30.0);
    CPPUNIT_ASSERT(describe_gaps(r).find("gap 1: x 66") != std::string::npos);
    CPPUNIT_ASSERT(r.gaps[0].outline_in.size() >= 4);
  }

  void margin_turns_a_thin_seam_into_a_gap() {
    // Footprints overlap by 2 in; with a 6 in margin (half a tag must be
    // inside), the seam no longer counts as covered.
    const std::vector<CameraCalibration> cams = {camera_at("left", {36, 27}), camera_at("right", {106, 27})};
    CPPUNIT_ASSERT(check_coverage(cams, 140, 54, {0.5, 0.0}).gaps.empty());
    const CoverageReport r = check_coverage(cams, 140, 54, {0.5, 6.0});
    CPPUNIT_ASSERT(!r.gaps.empty());
    bool seam_gap = false;
    for (const auto& g : r.gaps) seam_gap = seam_gap || (g.min_x_in < 72 && g.max_x_in > 70 && g.area_in2 > 100);
    CPPUNIT_ASSERT_MESSAGE(describe_gaps(r), seam_gap);
  }

  void footprint_follows_the_homography() {
    const Footprint fp = camera_footprint(camera_at("c", {60, 50}, 8.89, 90.0), 4);
    CPPUNIT_ASSERT_EQUAL(size_t(16), fp.polygon_in.size());
    // Rotated 90 degrees: 54 in wide along x, 72 in along y.
    double lo_x = 1e9, hi_x = -1e9, lo_y = 1e9, hi_y = -1e9;
    for (const auto& p : fp.polygon_in) {
      lo_x = std::min(lo_x, p.x), hi_x = std::max(hi_x, p.x);
      lo_y = std::min(lo_y, p.y), hi_y = std::max(hi_y, p.y);
    }
    CPPUNIT_ASSERT_DOUBLES_EQUAL(479.0 / 8.89, hi_x - lo_x, 0.01);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(639.0 / 8.89, hi_y - lo_y, 0.01);
  }

  void drawing_has_the_arena_size() {
    const std::vector<CameraCalibration> cams = {camera_at("left", {30, 27}), camera_at("right", {112, 27})};
    const cv::Mat img = draw_coverage(check_coverage(cams, 144, 54), 4.0);
    CPPUNIT_ASSERT_EQUAL(144 * 4 + 60, img.cols);
    CPPUNIT_ASSERT_EQUAL(54 * 4 + 60, img.rows);
    // The gap's centre is drawn red-ish.
    const cv::Vec3b px = img.at<cv::Vec3b>(img.rows / 2, 30 + 71 * 4);
    CPPUNIT_ASSERT(px[2] > 150 && px[1] < 160);
  }
};

CPPUNIT_TEST_SUITE_REGISTRATION(CoverageTest);
