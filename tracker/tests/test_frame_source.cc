// Frame sources: still images and image sequences through cv::VideoCapture;
// unreadable files, wrong sizes and exhausted streams give errors naming
// the camera and the file.
#include <cppunit/extensions/HelperMacros.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <unistd.h>

#include <opencv2/imgcodecs.hpp>

#include "tracker/frame_source.hpp"

using namespace mint::tracker;

class FrameSourceTest : public CppUnit::TestFixture {
  CPPUNIT_TEST_SUITE(FrameSourceTest);
  CPPUNIT_TEST(still_image_rois_are_crops);
  CPPUNIT_TEST(unreadable_image_names_camera_and_file);
  CPPUNIT_TEST(wrong_frame_size_is_an_error);
  CPPUNIT_TEST(image_sequence_ends_with_a_clear_error);
  CPPUNIT_TEST(a_file_source_stamps_its_frames_and_reopens);
  CPPUNIT_TEST_SUITE_END();

  std::string dir_;

  static std::string message(FrameSource& s) {
    try {
      s.capture(0.0, {});
    } catch (const FrameSourceError& e) {
      return e.what();
    }
    return "no error";
  }

 public:
  void setUp() override {
    char tmpl[] = "/tmp/mint-frame-source-XXXXXX";
    const char* d = mkdtemp(tmpl);
    CPPUNIT_ASSERT(d != nullptr);
    dir_ = d;
  }
  void tearDown() override {
    for (const char* f : {"/a.png", "/broken.png", "/seq_0000.png", "/seq_0001.png"}) std::remove((dir_ + f).c_str());
    rmdir(dir_.c_str());
  }

  void still_image_rois_are_crops() {
    cv::Mat img(48, 64, CV_8UC3);
    cv::randu(img, 0, 255);
    cv::imwrite(dir_ + "/a.png", img);
    auto src = open_capture_source("camA", dir_ + "/a.png", {64, 48});
    const Frame f = src->capture(1.5, {cv::Rect(10, 5, 20, 10), cv::Rect(60, 40, 20, 20), cv::Rect(100, 100, 5, 5)});
    CPPUNIT_ASSERT_EQUAL(static_cast<size_t>(2), f.images.size());  // the one fully outside is dropped
    CPPUNIT_ASSERT_EQUAL(0.0, cv::norm(f.images[0], img(cv::Rect(10, 5, 20, 10)), cv::NORM_INF));
    CPPUNIT_ASSERT(f.rois[1] == cv::Rect(60, 40, 4, 8));  // clipped
    CPPUNIT_ASSERT_EQUAL(1.5, f.time_s);
  }

  void unreadable_image_names_camera_and_file() {
    FILE* fp = std::fopen((dir_ + "/broken.png").c_str(), "w");
    std::fputs("not a png", fp);
    std::fclose(fp);
    ImageFileSource src("camB", dir_ + "/broken.png", {64, 48});
    const std::string m = message(src);
    CPPUNIT_ASSERT_MESSAGE(m, m.find("camB") != std::string::npos && m.find("broken.png") != std::string::npos);
  }

  void wrong_frame_size_is_an_error() {
    cv::imwrite(dir_ + "/a.png", cv::Mat(48, 64, CV_8UC3, cv::Scalar(1, 2, 3)));
    ImageFileSource src("camC", dir_ + "/a.png", {640, 480});
    const std::string m = message(src);
    CPPUNIT_ASSERT_MESSAGE(m, m.find("camC") != std::string::npos && m.find("64x48") != std::string::npos &&
                                  m.find("640x480") != std::string::npos);
  }

  void image_sequence_ends_with_a_clear_error() {
    cv::imwrite(dir_ + "/seq_0000.png", cv::Mat(48, 64, CV_8UC3, cv::Scalar(10, 10, 10)));
    cv::imwrite(dir_ + "/seq_0001.png", cv::Mat(48, 64, CV_8UC3, cv::Scalar(20, 20, 20)));
    CaptureSource src("camD", dir_ + "/seq_%04d.png", {64, 48});
    CPPUNIT_ASSERT_EQUAL(10, static_cast<int>(src.capture(0, {}).images[0].at<cv::Vec3b>(0, 0)[0]));
    CPPUNIT_ASSERT_EQUAL(20, static_cast<int>(src.capture(0.05, {}).images[0].at<cv::Vec3b>(0, 0)[0]));
    const std::string m = message(src);
    CPPUNIT_ASSERT_MESSAGE(m, m.find("camD") != std::string::npos && m.find("no frame") != std::string::npos);
    CPPUNIT_ASSERT_THROW(CaptureSource("camE", dir_ + "/missing_%04d.png", {64, 48}), FrameSourceError);
  }

  void a_file_source_stamps_its_frames_and_reopens() {
    cv::imwrite(dir_ + "/seq_0000.png", cv::Mat(48, 64, CV_8UC3, cv::Scalar(10, 10, 10)));
    cv::imwrite(dir_ + "/seq_0001.png", cv::Mat(48, 64, CV_8UC3, cv::Scalar(20, 20, 20)));
    CaptureSource src("camF", dir_ + "/seq_%04d.png", {64, 48});
    // The file's frame position: a repeated frame would repeat it.
    const Frame a = src.capture(0, {}), b = src.capture(0.05, {});
    CPPUNIT_ASSERT(a.stamped && b.stamped);
    CPPUNIT_ASSERT_EQUAL(uint64_t(0), a.index);
    CPPUNIT_ASSERT_EQUAL(uint64_t(1), b.index);
    CPPUNIT_ASSERT_THROW(src.capture(0.1, {}), FrameSourceError);  // the end: as a device gone
    src.reopen();
    const Frame again = src.capture(0.15, {});
    CPPUNIT_ASSERT_EQUAL(10, static_cast<int>(again.images[0].at<cv::Vec3b>(0, 0)[0]));
    // A still image has no stamps: only its pixels can tell.
    cv::imwrite(dir_ + "/a.png", cv::Mat(48, 64, CV_8UC3, cv::Scalar(1, 2, 3)));
    CPPUNIT_ASSERT(!ImageFileSource("camG", dir_ + "/a.png", {64, 48}).capture(0, {}).stamped);
  }
};

CPPUNIT_TEST_SUITE_REGISTRATION(FrameSourceTest);
