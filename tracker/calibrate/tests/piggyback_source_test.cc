// PiggybackSource: the marker check's ROIs ride on the tracker's own
// capture of a real camera (one read of the stream per cycle, not two); the
// tracker gets exactly the ROIs it asked for; the extra ones come from the
// same frame; an idle camera is read for them alone.
#include <cppunit/extensions/HelperMacros.h>

#include "tracker/calibrate/piggyback_source.hpp"

using namespace mint;
using namespace mint::tracker;
using namespace mint::tracker::calibrate;

namespace {

// A camera stream: every capture is a new frame (its index in every pixel).
class CountingStream final : public FrameSource {
 public:
  const std::string& id() const override { return id_; }
  cv::Size size() const override { return {64, 48}; }
  Frame capture(double t_s, const std::vector<cv::Rect>& rois) override {
    ++reads;
    const cv::Mat full(size(), CV_8UC3, cv::Scalar::all(static_cast<double>(reads)));
    return crop_frame(id_, static_cast<uint64_t>(reads), t_s, full, rois);
  }
  int reads = 0;

 private:
  std::string id_ = "usb0";
};

}  // namespace

class PiggybackSourceTest : public CppUnit::TestFixture {
  CPPUNIT_TEST_SUITE(PiggybackSourceTest);
  CPPUNIT_TEST(extra_rois_ride_on_the_trackers_capture);
  CPPUNIT_TEST(a_whole_frame_capture_stays_whole);
  CPPUNIT_TEST(an_idle_camera_is_read_for_the_extra_rois_alone);
  CPPUNIT_TEST_SUITE_END();

 public:
  void extra_rois_ride_on_the_trackers_capture() {
    auto stream = std::make_shared<CountingStream>();
    PiggybackSource source(stream);
    CPPUNIT_ASSERT(!source.take_delivered());
    source.request({cv::Rect(40, 30, 10, 10), cv::Rect(100, 100, 5, 5) /* outside: dropped */, cv::Rect(0, 0, 8, 8)});
    CPPUNIT_ASSERT(source.pending());
    const std::vector<cv::Rect> asked = {cv::Rect(10, 10, 20, 20), cv::Rect(60, 40, 10, 10) /* clipped */};
    const Frame f = source.capture(1.0, asked);
    CPPUNIT_ASSERT_EQUAL(1, stream->reads);  // one read of the stream
    CPPUNIT_ASSERT_EQUAL(size_t(2), f.rois.size());
    CPPUNIT_ASSERT(f.rois[0] == asked[0] && f.rois[1] == cv::Rect(60, 40, 4, 8));
    CPPUNIT_ASSERT_EQUAL(size_t(2), f.images.size());
    CPPUNIT_ASSERT(!source.pending());
    const auto extra = source.take_delivered();
    CPPUNIT_ASSERT(extra);
    CPPUNIT_ASSERT_EQUAL(size_t(2), extra->rois.size());
    CPPUNIT_ASSERT(extra->rois[0] == cv::Rect(40, 30, 10, 10) && extra->rois[1] == cv::Rect(0, 0, 8, 8));
    CPPUNIT_ASSERT_EQUAL(f.index, extra->index);  // the same frame
    CPPUNIT_ASSERT_EQUAL(1, static_cast<int>(extra->images[1].at<cv::Vec3b>(0, 0)[0]));
    CPPUNIT_ASSERT(!source.take_delivered());  // once
    // Nothing pending: the capture is the stream's own.
    const Frame g = source.capture(2.0, asked);
    CPPUNIT_ASSERT_EQUAL(2, stream->reads);
    CPPUNIT_ASSERT_EQUAL(size_t(2), g.rois.size());
    CPPUNIT_ASSERT(!source.take_delivered());
  }

  void a_whole_frame_capture_stays_whole() {
    auto stream = std::make_shared<CountingStream>();
    PiggybackSource source(stream);
    source.request({cv::Rect(0, 0, 4, 4)});
    const Frame f = source.capture(0.0, {});  // no ROIs: the whole frame
    CPPUNIT_ASSERT_EQUAL(size_t(1), f.rois.size());
    CPPUNIT_ASSERT(f.rois[0] == cv::Rect(0, 0, 64, 48));
    CPPUNIT_ASSERT(source.take_delivered()->rois.at(0) == cv::Rect(0, 0, 4, 4));
  }

  void an_idle_camera_is_read_for_the_extra_rois_alone() {
    auto stream = std::make_shared<CountingStream>();
    PiggybackSource source(stream);
    source.capture_pending(0.5);  // nothing asked: no read
    CPPUNIT_ASSERT_EQUAL(0, stream->reads);
    source.request({cv::Rect(1, 2, 3, 4)});
    source.capture_pending(0.5);
    CPPUNIT_ASSERT_EQUAL(1, stream->reads);
    const auto extra = source.take_delivered();
    CPPUNIT_ASSERT(extra && extra->rois.size() == 1 && extra->rois[0] == cv::Rect(1, 2, 3, 4));
    CPPUNIT_ASSERT(!source.pending());
  }
};

CPPUNIT_TEST_SUITE_REGISTRATION(PiggybackSourceTest);
