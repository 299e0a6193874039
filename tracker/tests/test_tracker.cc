// Tracker on rendered frames (every degradation on): poses within tolerance
// in one camera, across a seam and at a 4-camera corner; predictive cycles
// follow a moving robot; planned ROIs cover the robot; too few inliers ->
// lost (never a wrong pose); failing cameras and bad set-ups are clear errors.
#include <cppunit/extensions/HelperMacros.h>

#include <cmath>
#include <memory>

#include "tracker/tracker.hpp"
#include "tracker/virtual_camera.hpp"

using namespace mint;
using namespace mint::tracker;

namespace {

// Thesis set-up: 640x480 cameras at 8.89 px/in in a 2x2 grid whose images
// meet without overlap at x = 71 and y = 54.
const Point2 kCentres[4] = {{35, 27}, {107, 27}, {35, 81}, {107, 81}};
const Pose2 kSingle{28, 24, 0.4};   // only cam0
const Pose2 kSeam{71, 30, 1.9};     // cam0 | cam1
const Pose2 kCorner{71, 54, -2.3};  // all four
constexpr double kPosTolIn = 0.06, kOriTolDeg = 0.35;

}  // namespace

class TrackerTest : public CppUnit::TestFixture {
  CPPUNIT_TEST_SUITE(TrackerTest);
  CPPUNIT_TEST(full_scan_finds_single_seam_and_corner_robots);
  CPPUNIT_TEST(predictive_cycles_follow_a_robot_across_a_seam);
  CPPUNIT_TEST(static_robots_are_rescanned_at_a_lower_rate);
  CPPUNIT_TEST(planned_rois_cover_the_robot);
  CPPUNIT_TEST(too_few_inliers_is_lost_not_a_wrong_pose);
  CPPUNIT_TEST(failing_cameras_are_reported_by_name);
  CPPUNIT_TEST(bad_setups_are_rejected);
  CPPUNIT_TEST(rotated_tilted_camera_with_lens);
  CPPUNIT_TEST(results_do_not_depend_on_threads);
  CPPUNIT_TEST(failed_fast_scale_falls_back);
  CPPUNIT_TEST(a_rescanned_robot_is_found_by_full_scans_only);
  CPPUNIT_TEST(a_robot_one_camera_sees_whole_is_measured_from_it_alone);
  CPPUNIT_TEST_SUITE_END();

  std::unique_ptr<Scene> scene_;
  std::vector<std::shared_ptr<VirtualCamera>> cams_;
  std::unique_ptr<Tracker> tracker_;

  std::vector<TrackerCamera> tracker_cameras() const {
    std::vector<TrackerCamera> out;
    for (const auto& c : cams_) out.push_back({c->true_model(), c});
    return out;
  }

  static void check_pose(const Pose2& truth, const RobotTrack& t, const char* what) {
    CPPUNIT_ASSERT_MESSAGE(std::string(what) + ": " + t.reason, !t.lost);
    CPPUNIT_ASSERT_MESSAGE(std::string(what) + " position error " + std::to_string(distance(truth, t.pose)),
                           distance(truth, t.pose) < kPosTolIn);
    const double ori = std::abs(wrap_angle(truth.theta - t.pose.theta)) * 180 / kPi;
    CPPUNIT_ASSERT_MESSAGE(std::string(what) + " heading error " + std::to_string(ori), ori < kOriTolDeg);
    CPPUNIT_ASSERT(t.error_in > 0 && t.error_in < 0.1);
  }

  std::vector<Prediction> predictions(double off_in = 0.0) const {
    std::vector<Prediction> p;
    for (const auto& r : scene_->robots()) {
      const bool moving = std::hypot(r.velocity_in_s.x, r.velocity_in_s.y) > 0;
      p.push_back({r.id, {r.pose.x + off_in, r.pose.y - off_in, r.pose.theta}, r.velocity_in_s, moving});
    }
    return p;
  }

 public:
  void setUp() override {
    scene_ = std::make_unique<Scene>(144, 120, std::vector<Polygon>{}, 7);
    scene_->add_robot("single", make_builtin_tag(3), 8.0, 0, kSingle);
    scene_->add_robot("seam", make_builtin_tag(4), 8.0, 1, kSeam);
    scene_->add_robot("corner", make_builtin_tag(5), 8.0, 2, kCorner);
    cams_.clear();
    for (int c = 0; c < 4; ++c) {
      CameraPose pose;
      pose.center_in = kCentres[c];
      VirtualCameraConfig cfg;
      cfg.id = "cam" + std::to_string(c);
      cfg.image_to_arena = homography_from_pose(pose);
      cams_.push_back(std::make_shared<VirtualCamera>(cfg, *scene_, 40 + c));
    }
    tracker_ = std::make_unique<Tracker>(
        tracker_cameras(), TagLibrary({"builtin:3", "builtin:4", "builtin:5"}, 8.0),
        std::vector<TrackedRobot>{{"single", "builtin:3"}, {"seam", "builtin:4"}, {"corner", "builtin:5"}});
  }

  void full_scan_finds_single_seam_and_corner_robots() {
    const auto tracks = tracker_->track(0.0, predictions(1.0));
    CPPUNIT_ASSERT(tracker_->last_cycle().full_scan);
    check_pose(kSingle, tracks[0], "single camera");
    check_pose(kSeam, tracks[1], "seam");
    check_pose(kCorner, tracks[2], "corner");
    CPPUNIT_ASSERT_EQUAL(static_cast<size_t>(1), tracks[0].cameras.size());
    CPPUNIT_ASSERT_EQUAL(static_cast<size_t>(2), tracks[1].cameras.size());
    CPPUNIT_ASSERT(tracks[2].cameras.size() >= 3);
    // Next cycle, nothing moves: nothing is due, no camera is captured.
    tracker_->track(0.05, predictions());
    CPPUNIT_ASSERT(!tracker_->last_cycle().full_scan);
    CPPUNIT_ASSERT_EQUAL(0, tracker_->last_cycle().cameras_captured);
    // Without any prediction at all, a full scan still finds all three.
    tracker_->reset();
    const auto blind = tracker_->track(0.10, {});
    check_pose(kSingle, blind[0], "single camera, no prediction");
    check_pose(kSeam, blind[1], "seam, no prediction");
    check_pose(kCorner, blind[2], "corner, no prediction");
  }

  // Prediction::rescan (a robot whose link came back, perhaps carried):
  // never searched around its prediction, found by the next full scan.
  void a_rescanned_robot_is_found_by_full_scans_only() {
    const auto first = tracker_->track(0.0, predictions());
    CPPUNIT_ASSERT(first[0].full_scan);  // the start-up scan found it
    std::vector<Prediction> preds = predictions();
    preds[0].rescan = preds[0].moving = true;  // predicted where it was
    const Pose2 carried{kSingle.x + 4, kSingle.y + 3, kSingle.theta + 0.3};
    scene_->set_robot_state("single", carried);
    // Before the next full scan is due: no ROI around the old pose.
    const auto between = tracker_->track(0.2, preds);
    CPPUNIT_ASSERT(!tracker_->last_cycle().full_scan);
    CPPUNIT_ASSERT(!between[0].measured && !between[0].full_scan);
    const auto found = tracker_->track(0.5, preds);
    CPPUNIT_ASSERT(tracker_->last_cycle().full_scan);
    CPPUNIT_ASSERT(found[0].measured && found[0].full_scan);
    check_pose(carried, found[0], "rescanned");
    CPPUNIT_ASSERT(!found[1].full_scan);  // the others were not asked for
    // Tracked from ROIs again: not a full scan's pose.
    preds[0].rescan = false;
    preds[0].pose = carried;
    const auto next = tracker_->track(0.55, preds);
    CPPUNIT_ASSERT(next[0].measured && !next[0].full_scan);
    check_pose(carried, next[0], "after the rescan");
  }

  void predictive_cycles_follow_a_robot_across_a_seam() {
    tracker_->track(0.0, predictions());
    const double v = 500.0 / kMmPerInch;  // 500 mm/s along +x, through the seam at x = 71
    Pose2 p{67, 40, 0.1};
    for (int k = 1; k <= 8; ++k) {
      p.x += v * 0.05;
      p.theta += 0.02;
      scene_->set_robot_state("seam", p, {v, 0}, 0.4);
      const auto tracks = tracker_->track(0.05 * k, predictions(0.5));
      CPPUNIT_ASSERT(!tracker_->last_cycle().full_scan);
      CPPUNIT_ASSERT(tracks[1].measured);
      check_pose(p, tracks[1], "moving across the seam");
      // Only the cameras that see the moving robot are captured.
      CPPUNIT_ASSERT(tracker_->last_cycle().cameras_captured <= 2);
    }
  }

  void static_robots_are_rescanned_at_a_lower_rate() {
    tracker_->track(0.0, predictions());
    const auto quiet = tracker_->track(0.5, predictions());  // static, not yet due
    CPPUNIT_ASSERT_EQUAL(0, tracker_->last_cycle().cameras_captured);
    for (const auto& t : quiet) CPPUNIT_ASSERT(!t.lost && !t.measured && t.measured_at_s == 0.0);
    // static_rescan_s later all three are due; one per cycle is re-measured
    // (the most overdue, then by order), so no cycle carries them all.
    for (size_t k = 0; k < 3; ++k) {
      const double t = 1.0 + 0.05 * static_cast<double>(k);
      const auto due = tracker_->track(t, predictions());
      CPPUNIT_ASSERT(!tracker_->last_cycle().full_scan);
      CPPUNIT_ASSERT_EQUAL(1, tracker_->last_cycle().robots_measured);
      for (size_t j = 0; j < due.size(); ++j) CPPUNIT_ASSERT_EQUAL(j == k, due[j].measured);
      CPPUNIT_ASSERT_DOUBLES_EQUAL(t, due[k].measured_at_s, 1e-12);
      if (k == 1) check_pose(kSeam, due[1], "static rescan");
    }
    // Staggered from then on: a second apart, each in its own cycle.
    tracker_->track(2.0, predictions());
    CPPUNIT_ASSERT_EQUAL(1, tracker_->last_cycle().robots_measured);
    // Unlimited, as before: every due robot in the same cycle.
    TrackerOptions all_at_once;
    all_at_once.static_rescans_per_cycle = 0;
    tracker_ = std::make_unique<Tracker>(
        tracker_cameras(), TagLibrary({"builtin:3", "builtin:4", "builtin:5"}, 8.0),
        std::vector<TrackedRobot>{{"single", "builtin:3"}, {"seam", "builtin:4"}, {"corner", "builtin:5"}},
        all_at_once);
    tracker_->track(0.0, predictions());
    const auto due = tracker_->track(1.0, predictions());
    CPPUNIT_ASSERT_EQUAL(3, tracker_->last_cycle().robots_measured);
    for (const auto& t : due) CPPUNIT_ASSERT(t.measured && t.measured_at_s == 1.0);
    // A static rescan uses the two cameras seeing most of the robot (the
    // corner robot is in all four).
    CPPUNIT_ASSERT_EQUAL(size_t(2), due[2].cameras.size());
    check_pose(kCorner, due[2], "static rescan from two cameras");
  }

  void planned_rois_cover_the_robot() {
    // Predicted off by the allowed margins (1.5 in, 12 deg): every corner of
    // the tag still falls inside an ROI of each camera that images it.
    const Pose2 truth = kCorner;
    const auto rois = tracker_->plan_rois("corner", {truth.x + 1.05, truth.y - 1.05, truth.theta + 0.2});
    CPPUNIT_ASSERT_EQUAL(static_cast<size_t>(4), rois.size());
    for (const auto& cam : cams_) {
      const cv::Rect* roi = nullptr;
      for (const auto& r : rois)
        if (r.camera_id == cam->id()) roi = &r.rect;
      for (double cx : {-4.0, 4.0})
        for (double cy : {-4.0, 4.0}) {
          const double c = std::cos(truth.theta), s = std::sin(truth.theta);
          const Point2 corner{truth.x + c * cx - s * cy, truth.y + s * cx + c * cy};
          if (!cam->true_model().sees(corner)) continue;
          const auto px = cam->true_model().arena_to_image(corner);
          CPPUNIT_ASSERT(roi != nullptr);
          CPPUNIT_ASSERT(roi->contains(cv::Point(cvRound(px->x), cvRound(px->y))));
        }
    }
    CPPUNIT_ASSERT_THROW(tracker_->plan_rois("nobody", truth), TrackerError);
  }

  void too_few_inliers_is_lost_not_a_wrong_pose() {
    tracker_->track(0.0, predictions());
    // The single-camera robot is lifted off the arena; the agent still
    // predicts it where another robot's tag now is: lost, not that pose.
    scene_->set_robot_present("single", false);
    auto preds = predictions();
    preds[0].pose = kSeam;
    preds[0].moving = true;
    const auto tracks = tracker_->track(0.05, preds);
    CPPUNIT_ASSERT(tracks[0].lost);
    CPPUNIT_ASSERT(!tracks[0].measured);
    CPPUNIT_ASSERT(!tracks[0].reason.empty());
    CPPUNIT_ASSERT(distance(tracks[0].pose, kSeam) > 10);  // the last good pose, flagged lost
    // A tag mostly covered by an occluder: lost as well.
    scene_->occluders.push_back({{{63, 22}, {80, 22}, {80, 37.5}, {63, 37.5}}, {40, 40, 40}});
    preds = predictions();
    preds[1].moving = true;
    const auto t2 = tracker_->track(0.10, preds);
    CPPUNIT_ASSERT(t2[1].lost);
    CPPUNIT_ASSERT(t2[1].reason.find("inliers") != std::string::npos ||
                   t2[1].reason.find("features") != std::string::npos);
  }

  void failing_cameras_are_reported_by_name() {
    tracker_->track(0.0, predictions());
    cams_[0]->set_connected(false);
    auto preds = predictions();
    for (auto& p : preds) p.moving = true;
    const auto tracks = tracker_->track(0.05, preds);
    const auto& errors = tracker_->last_cycle().camera_errors;
    CPPUNIT_ASSERT_EQUAL(static_cast<size_t>(1), errors.size());
    CPPUNIT_ASSERT(errors[0].find("cam0") != std::string::npos);
    CPPUNIT_ASSERT(tracks[0].lost);  // seen by cam0 only
    CPPUNIT_ASSERT(tracks[0].reason.find("cam0") != std::string::npos);
    CPPUNIT_ASSERT(!tracks[2].lost);  // the corner robot: three cameras remain
    for (auto& c : cams_) c->set_connected(false);
    try {
      tracker_->track(0.10, preds);
      CPPUNIT_FAIL("tracking without any camera succeeded");
    } catch (const TrackerError& e) {
      const std::string m = e.what();
      CPPUNIT_ASSERT(m.find("cam1") != std::string::npos && m.find("cam3") != std::string::npos);
    }
  }

  void bad_setups_are_rejected() {
    auto message = [&](std::vector<TrackerCamera> cams, std::vector<TrackedRobot> robots) {
      try {
        Tracker t(std::move(cams), TagLibrary({"builtin:3"}, 8.0), std::move(robots));
      } catch (const TrackerError& e) {
        return std::string(e.what());
      }
      return std::string("accepted");
    };
    // A camera delivering 320x240 frames where 640x480 were calibrated.
    VirtualCameraConfig small;
    small.id = "cam-small";
    small.size = {320, 240};
    CameraPose pose;
    pose.size = small.size;
    small.image_to_arena = homography_from_pose(pose);
    auto cam = std::make_shared<VirtualCamera>(small, *scene_, 1);
    const CameraModel model("cam-small", {640, 480}, homography_from_pose(CameraPose{}));
    const std::string m1 = message({{model, cam}}, {{"single", "builtin:3"}});
    CPPUNIT_ASSERT_MESSAGE(m1, m1.find("cam-small") != std::string::npos && m1.find("320x240") != std::string::npos);
    const std::string m2 = message({{cams_[0]->true_model(), cams_[0]}}, {{"single", "builtin:9"}});
    CPPUNIT_ASSERT_MESSAGE(m2, m2.find("builtin:9") != std::string::npos);
    CPPUNIT_ASSERT(message({}, {}).find("no cameras") != std::string::npos);
    const std::string m3 = message({{cams_[0]->true_model(), cams_[0]}}, {{"a", "builtin:3"}, {"b", "builtin:3"}});
    CPPUNIT_ASSERT_MESSAGE(m3, m3.find("same tag") != std::string::npos);
    CPPUNIT_ASSERT_THROW(tracker_->track(0, {{"ghost", {}, {}, true}}), TrackerError);
  }

  void rotated_tilted_camera_with_lens() {
    // One camera turned 30 deg, tilted 8 deg, with a barrel lens; the tracker
    // knows the lens (as calibration would give it).
    Scene scene(144, 120, {}, 3);
    const Pose2 truth{60.4, 50.2, 0.77};
    scene.add_robot("r", make_builtin_tag(6), 8.0, 0, truth);
    CameraPose pose;
    pose.center_in = {58, 48};
    pose.yaw_deg = 30;
    pose.tilt_deg = 8;
    VirtualCameraConfig cfg;
    cfg.id = "tilted";
    cfg.image_to_arena = homography_from_pose(pose);
    LensDistortion lens;
    lens.camera_matrix = cv::Matx33d(640, 0, 319.5, 0, 640, 239.5, 0, 0, 1);
    lens.coefficients = {-0.18, 0.05, 0, 0, 0};
    cfg.lens = lens;
    auto cam = std::make_shared<VirtualCamera>(cfg, scene, 5);
    Tracker tracker({{cam->true_model(), cam}}, TagLibrary({"builtin:6"}, 8.0), {{"r", "builtin:6"}});
    auto tracks = tracker.track(0, {{"r", {truth.x + 1, truth.y, truth.theta}, {}, false}});
    check_pose(truth, tracks[0], "tilted camera, full scan");
    tracks = tracker.track(0.05, {{"r", {truth.x - 0.8, truth.y + 0.6, truth.theta}, {}, true}});
    check_pose(truth, tracks[0], "tilted camera, predictive");
  }

  void failed_fast_scale_falls_back() {
    // A "fast" SIFT scale far too coarse for an 8 in tag: with the fallback
    // the robot is still measured (and says so); without it, it is lost.
    for (const double fallback : {1.0, 0.0}) {
      TrackerOptions o;
      o.match.sift.roi_scale = 0.3;
      o.fallback_roi_scale = fallback;
      Tracker t(tracker_cameras(), TagLibrary({"builtin:3"}, 8.0), {{"single", "builtin:3"}}, o);
      t.track(0.0, {{"single", kSingle, {}, false}});  // full scan (its own scale) + ROI refinement
      const auto tracks = t.track(0.05, {{"single", kSingle, {}, true}});
      if (fallback > 0) {
        check_pose(kSingle, tracks[0], "fallback scale");
        CPPUNIT_ASSERT(tracks[0].fallback);
        CPPUNIT_ASSERT_EQUAL(1, t.last_cycle().fallbacks);
      } else {
        CPPUNIT_ASSERT(tracks[0].lost);
      }
    }
  }

  // Two cameras overlapping by 36 in (x 44..86): a moving robot that one of
  // them sees whole is measured from one ROI; at the edge of one image, from
  // the camera that sees it whole; with the rule off, from both.
  void a_robot_one_camera_sees_whole_is_measured_from_it_alone() {
    Scene scene(144, 120, {}, 7);
    const Pose2 middle{65, 40, 0.7};
    scene.add_robot("r", make_builtin_tag(3), 8.0, 0, middle);
    std::vector<std::shared_ptr<VirtualCamera>> cams;
    std::vector<TrackerCamera> tc;
    for (int c = 0; c < 2; ++c) {
      CameraPose pose;
      pose.center_in = {50.0 + 30.0 * c, 40};
      VirtualCameraConfig cfg;
      cfg.id = "cam" + std::to_string(c);
      cfg.image_to_arena = homography_from_pose(pose);
      cams.push_back(std::make_shared<VirtualCamera>(cfg, scene, 60 + c));
      tc.push_back({cams.back()->true_model(), cams.back()});
    }
    // 3 in short of cam0's right border: part of the tag's ROI is outside it.
    const auto border = tc[0].model.image_to_arena(cv::Point2d(639.5, 239.5));
    const Pose2 edge{border.x - 3.0, 40, -0.4};
    CPPUNIT_ASSERT(edge.x > 75 && tc[1].model.sees({edge.x + 6, edge.y}) && tc[1].model.sees({edge.x - 6, edge.y}));
    for (bool rule : {true, false}) {
      TrackerOptions o;
      o.one_view_when_whole = rule;
      Tracker t(tc, TagLibrary({"builtin:3"}, 8.0), {{"r", "builtin:3"}}, o);
      scene.set_robot_state("r", middle);
      t.track(0.0, {});  // the start-up full scan
      const double v = 300.0 / kMmPerInch;
      int k = 1;
      for (const bool at_edge : {false, true}) {
        const Pose2& p = at_edge ? edge : middle;
        scene.set_robot_state("r", p, {v, 0}, 0.0);
        t.track(0.05 * k, {{"r", {p.x + 0.4, p.y - 0.3, p.theta}, {v, 0}, true}});  // one cycle to settle
        const auto tracks = t.track(0.05 * k + 0.05, {{"r", {p.x + 0.4, p.y - 0.3, p.theta}, {v, 0}, true}});
        k += 2;
        check_pose(p, tracks[0], rule ? "one view" : "every view");
        CPPUNIT_ASSERT_EQUAL(rule ? 1 : 2, t.last_cycle().rois);
        CPPUNIT_ASSERT_EQUAL(rule ? size_t(1) : size_t(2), tracks[0].cameras.size());
        // At cam0's edge only cam1 sees all of it.
        if (rule) CPPUNIT_ASSERT_EQUAL(std::string(at_edge ? "cam1" : "cam0"), tracks[0].cameras[0]);
      }
    }
  }

  void results_do_not_depend_on_threads() {
    std::vector<RobotTrack> runs[2];
    for (int k = 0; k < 2; ++k) {
      TrackerOptions o;
      o.parallel = k == 0;
      Tracker t(tracker_cameras(), TagLibrary({"builtin:3", "builtin:4", "builtin:5"}, 8.0),
                {{"single", "builtin:3"}, {"seam", "builtin:4"}, {"corner", "builtin:5"}}, o);
      t.track(0.0, predictions());
      auto preds = predictions(0.7);
      for (auto& p : preds) p.moving = true;
      runs[k] = t.track(0.05, preds);
    }
    for (size_t i = 0; i < runs[0].size(); ++i) {
      CPPUNIT_ASSERT(!runs[0][i].lost);
      CPPUNIT_ASSERT_EQUAL(runs[0][i].pose.x, runs[1][i].pose.x);
      CPPUNIT_ASSERT_EQUAL(runs[0][i].pose.y, runs[1][i].pose.y);
      CPPUNIT_ASSERT_EQUAL(runs[0][i].pose.theta, runs[1][i].pose.theta);
      CPPUNIT_ASSERT_EQUAL(runs[0][i].inliers, runs[1][i].inliers);
    }
  }
};

CPPUNIT_TEST_SUITE_REGISTRATION(TrackerTest);
