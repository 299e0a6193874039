// The JPEG codec: the same bytes as OpenCV's imencode and the same pixels as
// its imdecode (the virtual camera's MJPEG degradation, and so the tracking
// figures, must not change with the codec); garbage is an error, not a crash.
#include <cppunit/extensions/HelperMacros.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "tracker/jpeg_codec.hpp"

using namespace mint::tracker;

class JpegCodecTest : public CppUnit::TestFixture {
  CPPUNIT_TEST_SUITE(JpegCodecTest);
  CPPUNIT_TEST(same_bytes_and_pixels_as_opencv);
  CPPUNIT_TEST(a_region_of_a_bigger_image_is_coded_as_itself);
  CPPUNIT_TEST(garbage_and_bad_arguments_are_errors);
  CPPUNIT_TEST_SUITE_END();

  static cv::Mat noisy_image(int w, int h) {
    cv::Mat img(h, w, CV_8UC3);
    cv::RNG rng(7);
    rng.fill(img, cv::RNG::UNIFORM, 0, 255);
    cv::GaussianBlur(img, img, {5, 5}, 1.5);  // some structure for the DCT
    return img;
  }

 public:
  void same_bytes_and_pixels_as_opencv() {
    for (int quality : {50, 85, 95}) {
      const cv::Mat img = noisy_image(97, 61);  // not a multiple of the 16 px MCU
      std::vector<uchar> theirs;
      CPPUNIT_ASSERT(cv::imencode(".jpg", img, theirs, {cv::IMWRITE_JPEG_QUALITY, quality}));
      const std::vector<std::uint8_t> ours = encode_jpeg(img, quality);
      CPPUNIT_ASSERT(std::vector<uchar>(ours.begin(), ours.end()) == theirs);
      const cv::Mat decoded = decode_jpeg_bgr(ours);
      const cv::Mat reference = cv::imdecode(theirs, cv::IMREAD_COLOR);
      CPPUNIT_ASSERT_EQUAL(0.0, cv::norm(decoded, reference, cv::NORM_INF));
      CPPUNIT_ASSERT(cv::norm(decoded, img, cv::NORM_L1) > 0);  // it is lossy: really coded
    }
    cv::Mat gray(40, 40, CV_8UC1, cv::Scalar(128));
    std::vector<uchar> theirs;
    cv::imencode(".jpg", gray, theirs, {cv::IMWRITE_JPEG_QUALITY, 80});
    const std::vector<std::uint8_t> ours = encode_jpeg(gray, 80);
    CPPUNIT_ASSERT(std::vector<uchar>(ours.begin(), ours.end()) == theirs);
  }

  void a_region_of_a_bigger_image_is_coded_as_itself() {
    const cv::Mat big = noisy_image(120, 90);
    const cv::Mat roi = big(cv::Rect(13, 7, 50, 40));  // not continuous
    CPPUNIT_ASSERT(encode_jpeg(roi, 85) == encode_jpeg(roi.clone(), 85));
    CPPUNIT_ASSERT(decode_jpeg_bgr(encode_jpeg(roi, 85)).size() == roi.size());
  }

  void garbage_and_bad_arguments_are_errors() {
    CPPUNIT_ASSERT_THROW(decode_jpeg_bgr({1, 2, 3, 4}), JpegError);
    CPPUNIT_ASSERT_THROW(decode_jpeg_bgr({}), JpegError);
    std::vector<std::uint8_t> cut = encode_jpeg(noisy_image(32, 32), 85);
    cut.resize(20);  // a header cut short
    CPPUNIT_ASSERT_THROW(decode_jpeg_bgr(cut), JpegError);
    CPPUNIT_ASSERT_THROW(encode_jpeg(cv::Mat(), 85), JpegError);
    CPPUNIT_ASSERT_THROW(encode_jpeg(noisy_image(8, 8), 0), JpegError);
    CPPUNIT_ASSERT_THROW(encode_jpeg(cv::Mat(8, 8, CV_32FC1), 85), JpegError);
  }
};

CPPUNIT_TEST_SUITE_REGISTRATION(JpegCodecTest);
