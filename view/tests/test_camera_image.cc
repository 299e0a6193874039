// The camera panel's JPEG: ROI pixels where the tracker found them, the
// rest of the frame dark, and clear errors for pixels that do not fit.
#include <cppunit/extensions/HelperMacros.h>

#include <stdexcept>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "view/camera_image.hpp"

using mint::agent::CameraRoi;
using mint::agent::CameraRois;

class CameraImageTest : public CppUnit::TestFixture {
  CPPUNIT_TEST_SUITE(CameraImageTest);
  CPPUNIT_TEST(roi_pixels_land_where_the_tracker_searched);
  CPPUNIT_TEST(bad_rois_are_named);
  CPPUNIT_TEST_SUITE_END();

  static CameraRoi white_roi(int x, int y, int w, int h) {
    CameraRoi roi{"cam0", "r0", 1.5, x, y, w, h, std::vector<unsigned char>(static_cast<size_t>(w) * h * 3, 250), {}};
    roi.matched_px = {{x + 20.0, y + 20.0}};
    return roi;
  }

 public:
  void roi_pixels_land_where_the_tracker_searched() {
    CameraRois rois{"", 640, 480, {white_roi(300, 200, 80, 60)}};
    const std::string jpeg = mint::view::camera_jpeg(rois);
    const cv::Mat image = cv::imdecode(std::vector<unsigned char>(jpeg.begin(), jpeg.end()), cv::IMREAD_COLOR);
    CPPUNIT_ASSERT_EQUAL(640, image.cols);
    CPPUNIT_ASSERT_EQUAL(480, image.rows);
    const cv::Vec3b inside = image.at<cv::Vec3b>(250, 360), outside = image.at<cv::Vec3b>(50, 50);
    CPPUNIT_ASSERT(inside[0] > 200 && inside[1] > 200 && inside[2] > 200);
    CPPUNIT_ASSERT(outside[0] < 60 && outside[1] < 60 && outside[2] < 60);
    // The matched feature is ringed green on the ROI's pixels.
    const cv::Vec3b ring = image.at<cv::Vec3b>(220, 324);  // JPEG halves the chroma: a 2 px ring
    CPPUNIT_ASSERT(ring[1] > ring[2] + 40);
  }

  void bad_rois_are_named() {
    CameraRois outside{"", 640, 480, {white_roi(600, 200, 80, 60)}};
    CPPUNIT_ASSERT_THROW_MESSAGE("outside the frame", mint::view::camera_jpeg(outside), std::invalid_argument);
    CameraRois short_pixels{"", 640, 480, {white_roi(10, 10, 80, 60)}};
    short_pixels.rois[0].bgr.resize(100);
    try {
      mint::view::camera_jpeg(short_pixels);
      CPPUNIT_FAIL("pixels of the wrong size accepted");
    } catch (const std::invalid_argument& e) {
      CPPUNIT_ASSERT(std::string(e.what()).find("ROI of r0 in cam0") != std::string::npos);
    }
    CameraRois no_size{"", 0, 0, {}};
    CPPUNIT_ASSERT_THROW(mint::view::camera_jpeg(no_size), std::invalid_argument);
  }
};

CPPUNIT_TEST_SUITE_REGISTRATION(CameraImageTest);
