// The floor-marker check of a camera's position: a virtual camera (all
// degradations on) photographing markers painted into the floor agrees with
// its true geometry to well under the threshold (the detection noise is
// measured and printed), a knock of 2 in is seen in px, markers under a
// robot are not counted, and MarkerWatch names a moved camera once, after
// two displaced checks in a row; a knock beyond the ROIs, or a covered
// camera, is found by the whole-frame search.
#include <cppunit/extensions/HelperMacros.h>

#include <ctime>
#include <cstdio>
#include <set>

#include "tracker/calibrate/marker_check.hpp"
#include "tracker/calibrate/tests/render_helper.hpp"
#include "tracker/calibrate/virtual_markers.hpp"
#include "tracker/virtual_camera.hpp"

using namespace mint;
using namespace mint::tracker::calibrate;

namespace {

// A 72 x 54 in floor with markers every 18 in, one camera over it all.
struct MarkerFloor {
  MarkerLayout layout = testing::marker_grid({0, 0}, {72, 54}, 4, 3, 6.0, 0, 17.0);
  tracker::Scene scene{72, 54, {}, 5};
  tracker::VirtualCameraConfig config;
  std::unique_ptr<tracker::VirtualCamera> camera;
  MarkerFloor() {
    scene.paint_floor(marker_polygons(layout));
    tracker::CameraPose pose;
    pose.center_in = {36, 27};
    pose.size = {640, 480};
    config.id = "cam0";
    config.image_to_arena = tracker::homography_from_pose(pose);
    camera = std::make_unique<tracker::VirtualCamera>(config, scene, 9);
  }
  tracker::CameraModel believed() const { return tracker::CameraModel("cam0", config.size, config.image_to_arena); }
};

const cv::Matx33d kShift2in(1, 0, 2.0, 0, 1, 0, 0, 0, 1);  // what the camera sees moves 2 in along +x

}  // namespace

class MarkerCheckTest : public CppUnit::TestFixture {
  CPPUNIT_TEST_SUITE(MarkerCheckTest);
  CPPUNIT_TEST(a_still_camera_agrees_with_its_markers_to_a_fraction_of_the_threshold);
  CPPUNIT_TEST(a_knocked_camera_is_pixels_off);
  CPPUNIT_TEST(markers_under_a_robot_are_not_counted);
  CPPUNIT_TEST(the_watch_names_a_moved_camera_once_after_two_checks);
  CPPUNIT_TEST(a_camera_knocked_beyond_its_rois_is_found_by_a_whole_frame_search);
  CPPUNIT_TEST(a_covered_camera_is_named_by_the_whole_frame_search);
  CPPUNIT_TEST(a_still_camera_with_covered_markers_is_cleared_by_the_whole_frame_search);
  CPPUNIT_TEST(bad_options_are_named);
  CPPUNIT_TEST_SUITE_END();

 public:
  void a_still_camera_agrees_with_its_markers_to_a_fraction_of_the_threshold() {
    MarkerFloor f;
    const auto expected = markers_in_view(f.layout, f.believed());
    CPPUNIT_ASSERT_MESSAGE(std::to_string(expected.size()), expected.size() >= 6);
    double worst = 0;
    double ms = 0;
    f.camera->capture(0, {});  // the camera's first capture builds its static layers: not part of a check
    for (int k = 0; k < 10; ++k) {
      const std::clock_t t0 = std::clock();  // CPU time: the machine is shared
      const tracker::Frame frame = f.camera->capture(0.5 * k + 0.5, marker_rois(expected));
      const MarkerCheck c = check_markers(frame, expected, f.layout);
      ms += 1000.0 * static_cast<double>(std::clock() - t0) / CLOCKS_PER_SEC;
      CPPUNIT_ASSERT_EQUAL(static_cast<int>(expected.size()), c.found);
      CPPUNIT_ASSERT(c.conclusive && !c.displaced);
      worst = std::max(worst, c.median_px);
    }
    std::printf("\nmarker check: %zu markers, noise (median corner offset, worst of 10 frames) %.3f px; "
                "capture + detect %.2f ms CPU per marker\n",
                expected.size(), worst, ms / 10 / static_cast<double>(expected.size()));
    CPPUNIT_ASSERT_MESSAGE(std::to_string(worst), worst < MarkerCheckOptions{}.moved_px / 3);
  }

  void a_knocked_camera_is_pixels_off() {
    MarkerFloor f;
    const auto expected = markers_in_view(f.layout, f.believed());
    f.camera->move_to(kShift2in * f.config.image_to_arena);
    const MarkerCheck c = check_markers(f.camera->capture(1.0, marker_rois(expected)), expected, f.layout);
    CPPUNIT_ASSERT(c.conclusive && c.displaced);
    // 2 in at 8.89 px/in
    CPPUNIT_ASSERT_MESSAGE(std::to_string(c.median_px), std::fabs(c.median_px - 17.8) < 1.5);
  }

  void markers_under_a_robot_are_not_counted() {
    MarkerFloor f;
    const auto expected = markers_in_view(f.layout, f.believed());
    // Every marker but one covered (robots, a person): too few to judge.
    for (size_t k = 1; k < f.layout.corners_in.size(); ++k) {
      const auto& corners = std::next(f.layout.corners_in.begin(), static_cast<long>(k))->second;
      Point2 centre{0, 0};
      for (const auto& c : corners) centre = {centre.x + 0.25 * c.x, centre.y + 0.25 * c.y};
      const Polygon cover = {{centre.x - 6, centre.y - 6}, {centre.x + 6, centre.y - 6}, {centre.x + 6, centre.y + 6},
               {centre.x - 6, centre.y + 6}};
      f.scene.occluders.push_back({cover, cv::Scalar(60, 60, 60)});
    }
    f.camera->move_to(kShift2in * f.config.image_to_arena);
    const MarkerCheck c = check_markers(f.camera->capture(1.0, marker_rois(expected)), expected, f.layout);
    CPPUNIT_ASSERT(c.found <= 1);
    CPPUNIT_ASSERT(!c.conclusive && !c.displaced);
  }

  void the_watch_names_a_moved_camera_once_after_two_checks() {
    MarkerFloor f;
    MarkerCheckOptions o;
    o.interval_s = 1.0;
    MarkerWatch watch(f.layout, {f.believed()}, o);
    CPPUNIT_ASSERT(watch.unchecked().empty());
    int reports = 0;
    double reported_at = -1;
    std::set<int> looked_for;
    for (int k = 0; k <= 160; ++k) {
      const double t = 0.05 * k;
      if (k == 40) f.camera->move_to(kShift2in * f.config.image_to_arena);
      const auto c = watch.due(t);
      if (!c) continue;
      CPPUNIT_ASSERT_EQUAL(size_t(o.markers_per_check), watch.expected(*c).size());
      for (const auto& m : watch.expected(*c)) looked_for.insert(m.id);
      const auto fault = watch.check(*c, f.camera->capture(t, marker_rois(watch.expected(*c))));
      if (!fault) continue;
      ++reports;
      reported_at = t;
      CPPUNIT_ASSERT_MESSAGE(*fault, fault->rfind("camera cam0 moved: its floor markers are ", 0) == 0);
      CPPUNIT_ASSERT_MESSAGE(*fault, fault->find(" px from where its calibration puts them") != std::string::npos);
    }
    CPPUNIT_ASSERT_EQUAL(1, reports);
    // Checks at 2 and 3 s are displaced: named at the second.
    CPPUNIT_ASSERT_MESSAGE(std::to_string(reported_at), std::fabs(reported_at - 3.0) < 0.06);
    // Each check takes the next markers in turn: all of them were used.
    CPPUNIT_ASSERT_EQUAL(watch.in_view(0).size(), looked_for.size());
  }

  // Knocked 9 in (more than a marker's 6 in edge: every marker leaves its
  // ROI): two inconclusive windowed checks, then whole-frame checks find
  // the markers by id ~80 px away and name the camera at the second.
  void a_camera_knocked_beyond_its_rois_is_found_by_a_whole_frame_search() {
    MarkerFloor f;
    MarkerCheckOptions o;
    o.interval_s = 1.0;
    MarkerWatch watch(f.layout, {f.believed()}, o);
    f.camera->move_to(cv::Matx33d(1, 0, 9.0, 0, 1, 0, 0, 0, 1) * f.config.image_to_arena);
    std::vector<std::string> faults;
    std::vector<bool> whole;
    for (int k = 0; k <= 6; ++k) {
      const auto c = watch.due(k);
      CPPUNIT_ASSERT(c || !faults.empty());
      if (!c) continue;
      whole.push_back(watch.searching_whole_frame(*c));
      if (const auto fault = watch.check(*c, f.camera->capture(k, watch.rois(*c)))) faults.push_back(*fault);
      if (!watch.searching_whole_frame(*c)) CPPUNIT_ASSERT(!watch.last(*c).conclusive);
    }
    CPPUNIT_ASSERT_EQUAL(size_t(1), faults.size());
    CPPUNIT_ASSERT_MESSAGE(faults[0], faults[0].rfind("camera cam0 moved: its floor markers are ", 0) == 0);
    CPPUNIT_ASSERT_MESSAGE(faults[0], faults[0].find("whole-frame search") != std::string::npos);
    CPPUNIT_ASSERT((whole == std::vector<bool>{false, false, true, true}));
    CPPUNIT_ASSERT_MESSAGE(std::to_string(watch.last(0).median_px), std::fabs(watch.last(0).median_px - 80) < 3);
  }

  // The lens covered (the whole floor under one occluder): no marker
  // anywhere in the frame, named as moved or covered.
  void a_covered_camera_is_named_by_the_whole_frame_search() {
    MarkerFloor f;
    f.scene.occluders.push_back({{{-10, -10}, {82, -10}, {82, 64}, {-10, 64}}, cv::Scalar(40, 40, 40)});
    MarkerCheckOptions o;
    o.interval_s = 1.0;
    MarkerWatch watch(f.layout, {f.believed()}, o);
    std::optional<std::string> fault;
    for (int k = 0; k <= 6 && !fault; ++k)
      if (const auto c = watch.due(k)) fault = watch.check(*c, f.camera->capture(k, watch.rois(*c)));
    CPPUNIT_ASSERT(fault);
    CPPUNIT_ASSERT_MESSAGE(*fault, fault->rfind("camera cam0 moved or covered: none of its ", 0) == 0);
    CPPUNIT_ASSERT(watch.last(0).blind);
  }

  // Robots on the markers one check looks for: the whole-frame search
  // finds the others where they belong, and the camera is not named.
  void a_still_camera_with_covered_markers_is_cleared_by_the_whole_frame_search() {
    MarkerFloor f;
    MarkerCheckOptions o;
    o.interval_s = 1.0;
    o.markers_per_check = 2;
    MarkerWatch watch(f.layout, {f.believed()}, o);
    const auto c = watch.due(0);
    CPPUNIT_ASSERT(c);
    for (const auto& m : watch.expected(*c)) {  // cover this check's markers
      Point2 centre{0, 0};
      for (const auto& p : f.layout.corners_in.at(m.id)) centre = {centre.x + 0.25 * p.x, centre.y + 0.25 * p.y};
      f.scene.occluders.push_back({{{centre.x - 6, centre.y - 6}, {centre.x + 6, centre.y - 6},
                                    {centre.x + 6, centre.y + 6}, {centre.x - 6, centre.y + 6}},
                                   cv::Scalar(60, 60, 60)});
    }
    CPPUNIT_ASSERT(!watch.check(*c, f.camera->capture(0, watch.rois(*c))));
    CPPUNIT_ASSERT(!watch.last(*c).conclusive);
    f.scene.occluders.clear();
    watch.record(*c, watch.last(*c));  // a second inconclusive check
    const auto next = watch.due(1);
    CPPUNIT_ASSERT(next && watch.searching_whole_frame(*next));
    CPPUNIT_ASSERT(!watch.check(*next, f.camera->capture(1, watch.rois(*next))));
    const MarkerCheck& whole = watch.last(*next);
    CPPUNIT_ASSERT(whole.whole_frame && whole.conclusive && !whole.displaced);
    CPPUNIT_ASSERT_EQUAL(static_cast<int>(watch.in_view(0).size()), whole.found);
    CPPUNIT_ASSERT_EQUAL(0, whole.strangers);
    const auto after = watch.due(2);  // back to windowed checks
    CPPUNIT_ASSERT(after && !watch.searching_whole_frame(*after));
  }

  void bad_options_are_named() {
    MarkerFloor f;
    MarkerCheckOptions o;
    o.moved_px = 0;
    CPPUNIT_ASSERT_THROW_MESSAGE("moved_px", MarkerWatch(f.layout, {f.believed()}, o), CalibrationError);
    MarkerLayout bad = f.layout;
    bad.corners_in[99] = bad.corners_in.begin()->second;  // DICT_4X4_50 has ids 0..49
    try {
      MarkerWatch w(bad, {f.believed()});
      CPPUNIT_FAIL("no error");
    } catch (const CalibrationError& e) {
      CPPUNIT_ASSERT_MESSAGE(e.what(), std::string(e.what()).find("marker id 99 is not in DICT_4X4_50") !=
                                           std::string::npos);
    }
    // A camera looking away from every marker is said to be unchecked.
    tracker::CameraPose away;
    away.center_in = {500, 500};
    const tracker::CameraModel elsewhere("cam9", {640, 480}, tracker::homography_from_pose(away));
    MarkerWatch w(f.layout, {elsewhere});
    CPPUNIT_ASSERT_EQUAL(size_t(1), w.unchecked().size());
    CPPUNIT_ASSERT_MESSAGE(w.unchecked()[0], w.unchecked()[0].find("camera cam9 sees 0 floor marker") == 0);
    CPPUNIT_ASSERT(!w.due(0.0));
  }
};

CPPUNIT_TEST_SUITE_REGISTRATION(MarkerCheckTest);
