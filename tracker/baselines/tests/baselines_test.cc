// The colour-blob and fiducial baselines find robots on rendered frames,
// average overlapping cameras, and report absent robots as not found.
#include <cppunit/extensions/HelperMacros.h>

#include "tracker/baselines/baselines.hpp"
#include "tracker/tags.hpp"
#include "tracker/virtual_camera.hpp"

using namespace mint;
using namespace mint::baselines;

namespace {

struct World {
  tracker::Scene scene{144, 60, {}, 5};
  std::vector<std::shared_ptr<tracker::VirtualCamera>> cameras;
  std::vector<tracker::CameraModel> models;
  const std::vector<Pose2> poses = {{30, 28, 0.4}, {67, 30, -1.4}, {110, 25, 2.9}};

  explicit World(bool degraded) {
    const Point2 centres[2] = {{36, 30}, {100, 30}};  // overlap around x 60..72
    for (int c = 0; c < 2; ++c) {
      tracker::CameraPose pose;
      pose.center_in = centres[c];
      pose.px_per_in = 8.89;
      pose.yaw_deg = c == 1 ? 25.0 : 0.0;
      tracker::VirtualCameraConfig cfg;
      cfg.id = "cam" + std::to_string(c);
      cfg.image_to_arena = tracker::homography_from_pose(pose);
      if (!degraded) cfg.render = tracker::clean_render_options();
      cameras.push_back(std::make_shared<tracker::VirtualCamera>(cfg, scene, 40 + c));
      models.emplace_back(cfg.id, cfg.size, cfg.image_to_arena);
    }
    for (int i = 0; i < 3; ++i)
      scene.add_robot("r" + std::to_string(i), tracker::load_tag_image("builtin:" + std::to_string(i)), 8.0, i,
                      poses[i]);
  }
  std::vector<CameraView> views(double t) {
    std::vector<CameraView> out;
    for (size_t c = 0; c < cameras.size(); ++c) out.push_back({&models[c], cameras[c]->capture(t, {}).images[0]});
    return out;
  }
  static std::vector<BaselineRobot> robots() { return {{"r0", 0}, {"r1", 1}, {"r2", 2}}; }
};

void check(const std::vector<BaselinePose>& found, const std::vector<Pose2>& truth, double pos_tol, double deg_tol) {
  CPPUNIT_ASSERT_EQUAL(truth.size(), found.size());
  for (size_t i = 0; i < truth.size(); ++i) {
    CPPUNIT_ASSERT_MESSAGE(found[i].robot_id, found[i].found);
    const double e = distance(found[i].pose, truth[i]);
    const double de = std::abs(wrap_angle(found[i].pose.theta - truth[i].theta)) * 180 / kPi;
    CPPUNIT_ASSERT_MESSAGE(found[i].robot_id + " off by " + std::to_string(e) + " in", e < pos_tol);
    CPPUNIT_ASSERT_MESSAGE(found[i].robot_id + " off by " + std::to_string(de) + " deg", de < deg_tol);
  }
}

}  // namespace

class BaselinesTest : public CppUnit::TestFixture {
  CPPUNIT_TEST_SUITE(BaselinesTest);
  CPPUNIT_TEST(colour_blobs_find_every_robot);
  CPPUNIT_TEST(fiducials_find_every_robot);
  CPPUNIT_TEST(seam_robot_is_averaged_over_both_cameras);
  CPPUNIT_TEST(absent_robot_is_not_found);
  CPPUNIT_TEST(bad_input_is_an_error);
  CPPUNIT_TEST_SUITE_END();

 public:
  void colour_blobs_find_every_robot() {
    World w(true);
    const auto found = ColorBlobTracker(World::robots()).track(w.views(0.0));
    check(found, w.poses, 0.5, 4.0);
  }

  void fiducials_find_every_robot() {
    World w(false);
    const auto found = FiducialTracker(World::robots()).track(w.views(0.0));
    check(found, w.poses, 0.6, 6.0);
  }

  void seam_robot_is_averaged_over_both_cameras() {
    World w(false);
    const auto found = ColorBlobTracker(World::robots()).track(w.views(0.0));
    CPPUNIT_ASSERT_EQUAL(size_t(2), found[1].cameras.size());
    CPPUNIT_ASSERT_EQUAL(size_t(1), found[0].cameras.size());
    const Pose2 avg = average_poses({{0, 0, kPi - 0.1}, {2, 4, -kPi + 0.1}});
    CPPUNIT_ASSERT_DOUBLES_EQUAL(1.0, avg.x, 1e-12);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(2.0, avg.y, 1e-12);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(kPi, std::abs(avg.theta), 1e-9);
  }

  void absent_robot_is_not_found() {
    World w(false);
    w.scene.set_robot_present("r2", false);
    const auto views = w.views(0.0);
    CPPUNIT_ASSERT(!ColorBlobTracker(World::robots()).track(views)[2].found);
    CPPUNIT_ASSERT(!FiducialTracker(World::robots()).track(views)[2].found);
    CPPUNIT_ASSERT(ColorBlobTracker(World::robots()).track(views)[0].found);
  }

  void bad_input_is_an_error() {
    World w(false);
    ColorBlobTracker colour(World::robots());
    CPPUNIT_ASSERT_THROW(colour.track({{nullptr, cv::Mat(480, 640, CV_8UC3)}}), std::invalid_argument);
    CPPUNIT_ASSERT_THROW(colour.track({{&w.models[0], cv::Mat(100, 100, CV_8UC3)}}), std::invalid_argument);
    CPPUNIT_ASSERT_THROW(FiducialTracker(World::robots()).track({{&w.models[0], cv::Mat(480, 640, CV_8UC1)}}),
                         std::invalid_argument);
    CPPUNIT_ASSERT_THROW(ColorBlobTracker({{"a", 0}, {"b", 8}}), std::invalid_argument);  // same hue
    CPPUNIT_ASSERT_THROW(FiducialTracker({{"a", 1}, {"a", 2}}), std::invalid_argument);
  }
};

CPPUNIT_TEST_SUITE_REGISTRATION(BaselinesTest);
