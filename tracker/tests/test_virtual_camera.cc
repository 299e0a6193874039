// Virtual camera: deterministic for a seed, ROIs are the full frame's
// pixels, robots drawn at their true pose with the shared layout, motion
// blur, an unplugged camera is a clear error.
#include <cppunit/extensions/HelperMacros.h>

#include <cmath>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "tracker/robot_top.hpp"
#include "tracker/tags.hpp"
#include "tracker/virtual_camera.hpp"

using namespace mint;
using namespace mint::tracker;

class VirtualCameraTest : public CppUnit::TestFixture {
  CPPUNIT_TEST_SUITE(VirtualCameraTest);
  CPPUNIT_TEST(same_seed_same_pixels);
  CPPUNIT_TEST(roi_pixels_equal_the_full_frame);
  CPPUNIT_TEST(robot_layout_is_where_the_pose_says);
  CPPUNIT_TEST(motion_blur_smears_a_moving_robot);
  CPPUNIT_TEST(one_sample_per_pixel_looks_like_nine);
  CPPUNIT_TEST(unplugged_camera_names_itself);
  CPPUNIT_TEST(cached_layers_follow_the_scene);
  CPPUNIT_TEST_SUITE_END();

  std::unique_ptr<Scene> scene_;
  VirtualCameraConfig config_;

 public:
  void setUp() override {
    scene_ = std::make_unique<Scene>(144, 120, std::vector<Polygon>{{{50, 10}, {60, 10}, {60, 20}, {50, 20}}}, 5);
    scene_->add_robot("r0", make_builtin_tag(0), 8.0, 2, {30, 25, 0.6});
    CameraPose pose;
    pose.center_in = {35, 27};
    pose.yaw_deg = 7;
    config_.id = "cam0";
    config_.image_to_arena = homography_from_pose(pose);
    LensDistortion lens;
    lens.camera_matrix = cv::Matx33d(620, 0, 319.5, 0, 620, 239.5, 0, 0, 1);
    lens.coefficients = {-0.12, 0.03, 0, 0, 0};
    config_.lens = lens;
  }

  void same_seed_same_pixels() {
    VirtualCamera a(config_, *scene_, 11), b(config_, *scene_, 11), c(config_, *scene_, 12);
    const cv::Rect r(100, 100, 160, 120);
    const cv::Mat fa = a.capture(0.5, {r}).images[0], fb = b.capture(0.5, {r}).images[0],
                  fc = c.capture(0.5, {r}).images[0];
    CPPUNIT_ASSERT_EQUAL(0.0, cv::norm(fa, fb, cv::NORM_INF));
    CPPUNIT_ASSERT(cv::norm(fa, fc, cv::NORM_L1) > 0);  // other sensor noise
    const cv::Mat later = a.capture(0.55, {r}).images[0];
    CPPUNIT_ASSERT(cv::norm(fa, later, cv::NORM_L1) > 0);  // noise changes frame to frame
  }

  void roi_pixels_equal_the_full_frame() {
    VirtualCamera cam(config_, *scene_, 3);
    scene_->occluders.push_back({{{34, 20}, {40, 21}, {39, 30}}, cv::Scalar(30, 40, 50)});
    scene_->set_robot_state("r0", {30, 25, 0.6}, {7.9, 2.0}, 0.4);  // moving: motion blur too
    // The full frame on one thread (no bands in parallel), the ROIs on all.
    const int threads = cv::getNumThreads();
    cv::setNumThreads(1);
    const Frame full = cam.capture(1.0, {});
    cv::setNumThreads(threads);
    CPPUNIT_ASSERT_EQUAL(static_cast<size_t>(1), full.images.size());
    CPPUNIT_ASSERT_EQUAL(0.0, cv::norm(full.images[0], cam.capture(1.0, {}).images[0], cv::NORM_INF));
    CPPUNIT_ASSERT(full.images[0].size() == cv::Size(640, 480));
    // Every degradation on, MJPEG included: the ROI's pixels are the full
    // frame's, whatever the ROI (off the JPEG block grid, at the frame's
    // edges and corners, one pixel, the robot's).
    const std::vector<cv::Rect> rois{{181, 133, 97, 101}, {0, 0, 33, 17},     {600, 455, 40, 25},
                                     {311, 0, 1, 1},      {17, 200, 150, 280}, cam.true_model().roi_for_disc({30, 25}, 8)};
    for (const cv::Rect& r : rois) {
      const Frame part = cam.capture(1.0, {r});
      CPPUNIT_ASSERT_EQUAL(0.0, cv::norm(part.images[0], full.images[0](part.rois[0]), cv::NORM_INF));
    }
    const Frame several = cam.capture(1.0, rois);  // several at once: the same
    for (size_t i = 0; i < rois.size(); ++i)
      CPPUNIT_ASSERT_EQUAL(0.0, cv::norm(several.images[i], full.images[0](several.rois[i]), cv::NORM_INF));
    // Without compression (and without blur) too; supersampled (the motion
    // blur's sampling pattern is anchored to the robot, not the ROI).
    struct Variant {
      int jpeg;
      double blur;
      int ss;
    };
    for (const Variant v : {Variant{0, 1.4, 1}, Variant{0, 0.0, 1}, Variant{85, 0.7, 3}}) {
      RenderOptions raw = cam.options();
      raw.jpeg_quality = v.jpeg;
      raw.blur_sigma = v.blur;
      raw.supersample = v.ss;
      cam.set_options(raw);
      const Frame full_raw = cam.capture(1.0, {});
      for (const cv::Rect& r : rois) {
        const Frame part_raw = cam.capture(1.0, {r});
        CPPUNIT_ASSERT_EQUAL(0.0, cv::norm(part_raw.images[0], full_raw.images[0](part_raw.rois[0]), cv::NORM_INF));
      }
    }
  }

  void robot_layout_is_where_the_pose_says() {
    VirtualCamera cam(config_, *scene_, 3);
    cam.set_options(clean_render_options());
    const SceneRobot& r = scene_->robot("r0");
    auto hue_at = [&](double x, double y) {
      const auto px = cam.true_model().arena_to_image(robot_top::to_arena(r.pose, x, y));
      CPPUNIT_ASSERT(px.has_value());
      const cv::Rect one(cvRound(px->x) - 1, cvRound(px->y) - 1, 3, 3);
      cv::Mat hsv;
      cv::cvtColor(cam.capture(0, {one}).images[0], hsv, cv::COLOR_BGR2HSV_FULL);
      const cv::Vec3b v = hsv.at<cv::Vec3b>(1, 1);
      return std::make_pair(v[0] * 360.0 / 256.0, static_cast<int>(v[1]));
    };
    const auto front = hue_at(robot_top::kFrontPatchX, robot_top::kFrontPatchY);
    const auto back = hue_at(robot_top::kBackPatchX, robot_top::kBackPatchY);
    CPPUNIT_ASSERT(front.second > 150 && back.second > 150);  // saturated patches
    CPPUNIT_ASSERT_DOUBLES_EQUAL(robot_top::front_patch_hue_deg(2), front.first, 6.0);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(robot_top::kBackPatchHueDeg, back.first, 6.0);
    // Body colour just inside the rim, floor just outside.
    const auto body = cam.true_model().arena_to_image(robot_top::to_arena(r.pose, 0, -6.2));
    const auto floor = cam.true_model().arena_to_image(robot_top::to_arena(r.pose, 0, -7.3));
    const cv::Mat b = cam.capture(0, {cv::Rect(cvRound(body->x), cvRound(body->y), 1, 1)}).images[0];
    const cv::Mat f = cam.capture(0, {cv::Rect(cvRound(floor->x), cvRound(floor->y), 1, 1)}).images[0];
    CPPUNIT_ASSERT(b.at<cv::Vec3b>(0, 0)[1] < 110 && f.at<cv::Vec3b>(0, 0)[1] > 110);
  }

  void motion_blur_smears_a_moving_robot() {
    RenderOptions o = clean_render_options();
    o.exposure_s = 0.03;
    VirtualCamera cam(config_, *scene_, 3);
    cam.set_options(o);
    const cv::Rect roi = cam.true_model().roi_for_disc({30, 25}, 4);
    auto sharpness = [&]() {
      cv::Mat g, lap;
      cv::cvtColor(cam.capture(0, {roi}).images[0], g, cv::COLOR_BGR2GRAY);
      cv::Laplacian(g, lap, CV_32F);
      cv::Scalar m, s;
      cv::meanStdDev(lap, m, s);
      return s[0];
    };
    const double still = sharpness();
    scene_->set_robot_state("r0", {30, 25, 0.6}, {19.7, 0}, 0);  // 500 mm/s
    const double moving = sharpness();
    CPPUNIT_ASSERT(moving < 0.8 * still);
  }

  // The robot's texture is filtered to the samples' spacing: one sample per
  // pixel gives the picture nine do, neither blurred nor aliased.
  void one_sample_per_pixel_looks_like_nine() {
    RenderOptions o = clean_render_options();
    VirtualCamera cam(config_, *scene_, 3);
    const cv::Rect roi = cam.true_model().roi_for_disc({30, 25}, 7.5);
    o.supersample = 3;
    cam.set_options(o);
    const cv::Mat nine = cam.capture(0, {roi}).images[0];
    o.supersample = 1;
    cam.set_options(o);
    const cv::Mat one = cam.capture(0, {roi}).images[0];
    cv::Mat diff;
    cv::absdiff(one, nine, diff);
    const cv::Mat levels = diff.reshape(1);
    const double far_off = cv::countNonZero(levels > 16) / static_cast<double>(levels.total());
    CPPUNIT_ASSERT(cv::mean(levels)[0] < 1.5);
    CPPUNIT_ASSERT(far_off < 0.02);  // a few tag edges, not the picture
    // Sharpness: the tag's detail survives (not a blur of it).
    auto contrast = [](const cv::Mat& bgr) {
      cv::Mat g, lap;
      cv::cvtColor(bgr, g, cv::COLOR_BGR2GRAY);
      cv::Laplacian(g, lap, CV_32F);
      cv::Scalar m, sd;
      cv::meanStdDev(lap, m, sd);
      return sd[0];
    };
    CPPUNIT_ASSERT(contrast(one) > 0.75 * contrast(nine));
  }

  // What a camera keeps between frames (floor, vignetting, pool of light)
  // follows changes of the lighting and options, and never freezes a frame.
  void cached_layers_follow_the_scene() {
    const cv::Rect r(100, 100, 160, 120);
    VirtualCamera warm(config_, *scene_, 11);
    const cv::Mat before = warm.capture(0.5, {r}).images[0];
    scene_->lighting.spot_gain = 0.6;
    scene_->lighting.spot_in = {30, 30};
    const cv::Mat after = warm.capture(0.5, {r}).images[0];
    VirtualCamera fresh(config_, *scene_, 11);
    CPPUNIT_ASSERT(cv::norm(before, after, cv::NORM_L1) > 0);
    CPPUNIT_ASSERT_EQUAL(0.0, cv::norm(after, fresh.capture(0.5, {r}).images[0], cv::NORM_INF));
    RenderOptions o = warm.options();
    o.vignetting = 0.6;
    warm.set_options(o);
    fresh.set_options(o);
    const cv::Mat darker = warm.capture(0.5, {r}).images[0];
    CPPUNIT_ASSERT(cv::norm(darker, after, cv::NORM_L1) > 0);
    CPPUNIT_ASSERT_EQUAL(0.0, cv::norm(darker, fresh.capture(0.5, {r}).images[0], cv::NORM_INF));
    // A robot moving between two frames is drawn where it is now.
    const cv::Rect robot = warm.true_model().roi_for_disc({30, 25}, 7);
    const cv::Mat still = warm.capture(0.5, {robot}).images[0];
    scene_->set_robot_state("r0", {31, 25, 0.6}, {7.9, 0}, 0);
    const cv::Mat moved = warm.capture(0.5, {robot}).images[0];
    CPPUNIT_ASSERT(cv::norm(moved, still, cv::NORM_L1) > 10.0 * robot.area());
  }

  void unplugged_camera_names_itself() {
    VirtualCamera cam(config_, *scene_, 3);
    cam.set_connected(false);
    try {
      cam.capture(0, {});
      CPPUNIT_FAIL("capture from an unplugged camera succeeded");
    } catch (const FrameSourceError& e) {
      CPPUNIT_ASSERT(std::string(e.what()).find("cam0") != std::string::npos);
    }
    RenderOptions bad;
    bad.supersample = 0;
    CPPUNIT_ASSERT_THROW(cam.set_options(bad), std::invalid_argument);
  }
};

CPPUNIT_TEST_SUITE_REGISTRATION(VirtualCameraTest);
