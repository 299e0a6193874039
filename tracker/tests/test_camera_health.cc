// Camera health: a repeated frame is caught by its stamps (or, without
// them, by its pixels) and never confused with a live camera watching an
// idle scene; an unplugged camera is asked again every few seconds and
// rejoins; a camera that sees a parked robot where the others do not is
// named (and left out once it can be told which one moved).
#include <cppunit/extensions/HelperMacros.h>

#include <opencv2/core.hpp>

#include "tracker/camera_health.hpp"
#include "tracker/scene.hpp"
#include "tracker/tags.hpp"
#include "tracker/virtual_camera.hpp"

using namespace mint;
using namespace mint::tracker;

namespace {

Frame frame(uint64_t index, double t, bool stamped, const cv::Mat& pixels, cv::Rect roi = {0, 0, 64, 48}) {
  Frame f;
  f.camera_id = "cam0";
  f.index = index;
  f.time_s = t;
  f.stamped = stamped;
  f.stamp_s = stamped ? t : -1;
  f.size = {64, 48};
  f.rois.push_back(roi);
  f.images.push_back(pixels(roi).clone());
  return f;
}

cv::Mat noisy(int seed) {
  cv::Mat m(48, 64, CV_8UC3, cv::Scalar(90, 100, 110));
  cv::Mat noise(48, 64, CV_8UC3);
  cv::theRNG().state = static_cast<uint64_t>(seed);
  cv::randn(noise, 0, 3);
  return m + noise;
}

bool has_notice(const std::vector<CameraNotice>& ns, const std::string& cam, CameraState s, const std::string& word) {
  for (const auto& n : ns)
    if (n.camera_id == cam && n.state == s && n.detail.find(cam) != std::string::npos &&
        n.detail.find(word) != std::string::npos)
      return true;
  return false;
}

}  // namespace

class CameraHealthTest : public CppUnit::TestFixture {
  CPPUNIT_TEST_SUITE(CameraHealthTest);
  CPPUNIT_TEST(a_stamp_that_does_not_advance_is_a_frozen_camera);
  CPPUNIT_TEST(without_stamps_identical_pixels_are_frozen_but_noise_is_not);
  CPPUNIT_TEST(a_still_view_of_a_moving_robot_is_frozen);
  CPPUNIT_TEST(an_unplugged_camera_is_retried_every_few_seconds_and_rejoins);
  CPPUNIT_TEST(a_moved_camera_is_named_and_left_out);
  CPPUNIT_TEST(two_cameras_that_disagree_without_history_are_both_named);
  CPPUNIT_TEST(the_virtual_camera_freezes_for_real);
  CPPUNIT_TEST(bad_options_are_named);
  CPPUNIT_TEST_SUITE_END();

 public:
  void a_stamp_that_does_not_advance_is_a_frozen_camera() {
    CameraHealth h({"cam0"});
    const cv::Mat a = noisy(1);
    CPPUNIT_ASSERT(h.check_frame(0, 0.00, frame(7, 0.00, true, a), {}).empty());
    CPPUNIT_ASSERT(h.check_frame(0, 0.05, frame(8, 0.05, true, noisy(2)), {}).empty());
    // The same frame again (index 8), even with fresh-looking pixels.
    const std::string why = h.check_frame(0, 0.10, frame(8, 0.05, true, noisy(3)), {});
    CPPUNIT_ASSERT_MESSAGE(why, why.find("index not advancing") != std::string::npos);
    CPPUNIT_ASSERT(h.state(0) == CameraState::Frozen);
    CPPUNIT_ASSERT(!h.trusted(0));
    auto ns = h.take_notices();
    CPPUNIT_ASSERT_EQUAL(size_t(1), ns.size());
    CPPUNIT_ASSERT(has_notice(ns, "cam0", CameraState::Frozen, "frozen"));
    // Still frozen: reported once, not every cycle.
    CPPUNIT_ASSERT(!h.check_frame(0, 0.15, frame(8, 0.05, true, noisy(4)), {}).empty());
    CPPUNIT_ASSERT(h.take_notices().empty());
    // A new frame: back.
    CPPUNIT_ASSERT(h.check_frame(0, 0.20, frame(9, 0.20, true, noisy(5)), {}).empty());
    CPPUNIT_ASSERT(h.trusted(0));
    CPPUNIT_ASSERT(has_notice(h.take_notices(), "cam0", CameraState::Ok, "rejoined"));
    // A timestamp that does not advance (V4L2: our own counter advances).
    Frame f = frame(10, 0.25, true, noisy(6));
    f.stamp_s = 0.20;
    CPPUNIT_ASSERT(h.check_frame(0, 0.25, f, {}).find("timestamp") != std::string::npos);
  }

  void without_stamps_identical_pixels_are_frozen_but_noise_is_not() {
    CameraHealth h({"cam0"});
    // An idle scene through a live sensor: every frame's noise differs.
    for (int k = 0; k < 20; ++k)
      CPPUNIT_ASSERT(h.check_frame(0, 0.05 * k, frame(k, 0.05 * k, false, noisy(100 + k)), {}).empty());
    CPPUNIT_ASSERT(h.take_notices().empty());
    // The same pixels again, counter advancing (a still image, a stuck driver).
    const cv::Mat same = noisy(500);
    CPPUNIT_ASSERT(h.check_frame(0, 1.0, frame(20, 1.0, false, same), {}).empty());
    const std::string why = h.check_frame(0, 1.05, frame(21, 1.05, false, same, {8, 8, 40, 30}), {});
    CPPUNIT_ASSERT_MESSAGE(why, why.find("same pixels") != std::string::npos);
    CPPUNIT_ASSERT(has_notice(h.take_notices(), "cam0", CameraState::Frozen, "frozen"));
    // ROIs that do not overlap enough cannot tell, and do not clear it either way.
    CPPUNIT_ASSERT(!h.check_frame(0, 1.10, frame(22, 1.10, false, same), {}).empty());
    CPPUNIT_ASSERT(h.check_frame(0, 1.15, frame(23, 1.15, false, noisy(501)), {}).empty());
    CPPUNIT_ASSERT(h.trusted(0));
  }

  void a_still_view_of_a_moving_robot_is_frozen() {
    // A stamped source whose stamps advance but whose pixels do not: a
    // noise-free view may repeat where nothing moves, not where a robot is
    // commanded to drive.
    CameraHealth h({"cam0"});
    const cv::Mat clean(48, 64, CV_8UC3, cv::Scalar(50, 60, 70));
    CPPUNIT_ASSERT(h.check_frame(0, 0.00, frame(0, 0.00, true, clean), {}).empty());
    CPPUNIT_ASSERT(h.check_frame(0, 0.05, frame(1, 0.05, true, clean), {}).empty());  // idle: fine
    const std::string why = h.check_frame(0, 0.10, frame(2, 0.10, true, clean), {cv::Rect(10, 10, 30, 30)});
    CPPUNIT_ASSERT_MESSAGE(why, why.find("commanded to move") != std::string::npos);
    CPPUNIT_ASSERT(h.state(0) == CameraState::Frozen);
    // Frozen by its pixels: it stays frozen while they repeat, moving or not.
    CPPUNIT_ASSERT(!h.check_frame(0, 0.15, frame(3, 0.15, true, clean), {}).empty());
  }

  void an_unplugged_camera_is_retried_every_few_seconds_and_rejoins() {
    CameraHealthOptions o;
    o.reopen_every_s = 2.0;
    CameraHealth h({"cam0", "cam1"}, o);
    CPPUNIT_ASSERT(h.should_capture(0, 1.0));
    h.capture_failed(0, 1.0, "camera 'cam0': no frame (device gone)");
    CPPUNIT_ASSERT(h.state(0) == CameraState::Unplugged);
    CPPUNIT_ASSERT(has_notice(h.take_notices(), "cam0", CameraState::Unplugged, "reopened every 2.0 s"));
    CPPUNIT_ASSERT(!h.should_capture(0, 1.05));
    CPPUNIT_ASSERT(!h.should_capture(0, 2.95));
    CPPUNIT_ASSERT(h.should_capture(1, 1.05));  // the other camera is not affected
    CPPUNIT_ASSERT(h.should_capture(0, 3.0) && h.reopen_due(0, 3.0));
    h.capture_failed(0, 3.0, "still gone");  // no answer: the next try 2 s later, no new notice
    CPPUNIT_ASSERT(h.take_notices().empty());
    CPPUNIT_ASSERT(!h.should_capture(0, 4.0));
    CPPUNIT_ASSERT(h.reopen_due(0, 5.0));
    CPPUNIT_ASSERT(h.check_frame(0, 5.0, frame(0, 5.0, true, noisy(9)), {}).empty());  // its counter restarted
    CPPUNIT_ASSERT(h.state(0) == CameraState::Ok && h.should_capture(0, 5.05));
    CPPUNIT_ASSERT(has_notice(h.take_notices(), "cam0", CameraState::Ok, "rejoined"));
  }

  void a_moved_camera_is_named_and_left_out() {
    CameraHealth h({"cam0", "cam1"});
    // They agree on r0's place first ...
    h.compare_views(1.0, "r0", {{0, {30.0, 20.0}, 40}, {1, {30.1, 20.05}, 35}});
    CPPUNIT_ASSERT(h.take_notices().empty());
    // ... then cam1 sees it 3 in off, twice in a row (once is noise).
    h.compare_views(2.0, "r0", {{0, {30.02, 20.0}, 40}, {1, {33.0, 20.0}, 35}});
    CPPUNIT_ASSERT(h.take_notices().empty() && h.trusted(1));
    h.compare_views(3.0, "r0", {{0, {30.0, 19.98}, 40}, {1, {33.0, 20.1}, 35}});
    CPPUNIT_ASSERT(h.state(1) == CameraState::Moved && !h.trusted(1));
    CPPUNIT_ASSERT(h.trusted(0));
    const auto ns = h.take_notices();
    CPPUNIT_ASSERT_EQUAL(size_t(1), ns.size());
    CPPUNIT_ASSERT(has_notice(ns, "cam1", CameraState::Moved, "parked robot r0"));
    CPPUNIT_ASSERT(ns[0].detail.find("cam0") != std::string::npos);
    // Its frames do not bring it back: the calibration is still wrong.
    CPPUNIT_ASSERT(h.check_frame(1, 3.05, frame(1, 3.05, true, noisy(3)), {}).empty());
    CPPUNIT_ASSERT(h.state(1) == CameraState::Moved);
  }

  void two_cameras_that_disagree_without_history_are_both_named() {
    CameraHealthOptions o;
    o.disagreements_to_report = 1;
    CameraHealth h({"cam0", "cam1", "cam2"}, o);
    h.compare_views(1.0, "r0", {{0, {30.0, 20.0}, 40}, {2, {30.0, 24.0}, 35}});
    const auto ns = h.take_notices();
    CPPUNIT_ASSERT_EQUAL(size_t(2), ns.size());
    CPPUNIT_ASSERT(has_notice(ns, "cam0", CameraState::Moved, "cam2"));
    CPPUNIT_ASSERT(has_notice(ns, "cam2", CameraState::Moved, "both kept"));
    CPPUNIT_ASSERT(h.trusted(0) && h.trusted(2));
    // Three views: the odd one out is the one that moved.
    CameraHealth three({"cam0", "cam1", "cam2"}, o);
    three.compare_views(1.0, "r1", {{0, {50.0, 20.0}, 40}, {1, {50.1, 20.0}, 30}, {2, {47.0, 20.0}, 35}});
    CPPUNIT_ASSERT(three.state(2) == CameraState::Moved && three.trusted(0) && three.trusted(1));
  }

  void the_virtual_camera_freezes_for_real() {
    Scene scene(48, 36, {}, 3);
    VirtualCameraConfig vc;
    vc.id = "cam0";
    vc.size = {160, 120};
    CameraPose pose;
    pose.center_in = {24, 18};
    pose.px_per_in = 160 / 50.0;
    pose.size = {160, 120};
    vc.image_to_arena = homography_from_pose(pose);
    VirtualCamera cam(vc, scene, 7);
    CameraHealth h({"cam0"});
    const cv::Rect roi(40, 30, 60, 50);
    // A live virtual camera over an idle scene: new every frame (noise).
    for (int k = 0; k < 4; ++k) CPPUNIT_ASSERT(h.check_frame(0, 0.05 * k, cam.capture(0.05 * k, {roi}), {roi}).empty());
    const Frame last = cam.capture(0.20, {roi});
    CPPUNIT_ASSERT(h.check_frame(0, 0.20, last, {roi}).empty());
    cam.set_frozen(true);
    const Frame again = cam.capture(0.25, {roi});
    CPPUNIT_ASSERT_EQUAL(last.index, again.index);
    // The same picture (up to MJPEG's coding context: it was rendered whole).
    CPPUNIT_ASSERT(cv::norm(again.images.at(0), last.images.at(0), cv::NORM_INF) <= 6);
    CPPUNIT_ASSERT(!h.check_frame(0, 0.25, again, {roi}).empty());
    cam.set_frozen(false);
    CPPUNIT_ASSERT(h.check_frame(0, 0.30, cam.capture(0.30, {roi}), {roi}).empty());
    CPPUNIT_ASSERT(h.trusted(0));
  }

  void bad_options_are_named() {
    CameraHealthOptions o;
    o.reopen_every_s = 0;
    try {
      CameraHealth h({"cam0"}, o);
      CPPUNIT_FAIL("reopen_every_s 0 accepted");
    } catch (const std::invalid_argument& e) {
      CPPUNIT_ASSERT(std::string(e.what()).find("reopen_every_s") != std::string::npos);
    }
  }
};

CPPUNIT_TEST_SUITE_REGISTRATION(CameraHealthTest);
