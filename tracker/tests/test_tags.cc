// Tags: generated tags are deterministic, distinct, asymmetric and
// feature-rich; bad specs fail with the name; SIFT keypoints are unbiased.
#include <cppunit/extensions/HelperMacros.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "tracker/sift_features.hpp"
#include "tracker/tags.hpp"

using namespace mint::tracker;

class TagsTest : public CppUnit::TestFixture {
  CPPUNIT_TEST_SUITE(TagsTest);
  CPPUNIT_TEST(builtin_tags_are_deterministic_and_distinct);
  CPPUNIT_TEST(builtin_tags_are_asymmetric);
  CPPUNIT_TEST(builtin_tags_are_feature_rich_at_camera_scale);
  CPPUNIT_TEST(bad_specs_fail_with_their_name);
  CPPUNIT_TEST(sift_keypoints_have_no_quarter_pixel_bias);
  CPPUNIT_TEST(library_lookup_and_duplicates);
  CPPUNIT_TEST(descriptor_distances_match_opencv);
  CPPUNIT_TEST_SUITE_END();

  static double mean_abs_diff(const cv::Mat& a, const cv::Mat& b) { return cv::norm(a, b, cv::NORM_L1) / a.total(); }

 public:
  void builtin_tags_are_deterministic_and_distinct() {
    for (int i = 0; i < kBuiltinTagCount; ++i) {
      const cv::Mat a = make_builtin_tag(i, 128), b = make_builtin_tag(i, 128);
      CPPUNIT_ASSERT_EQUAL(0.0, cv::norm(a, b, cv::NORM_INF));
      for (int j = 0; j < i; ++j) CPPUNIT_ASSERT(mean_abs_diff(a, make_builtin_tag(j, 128)) > 20.0);
    }
    CPPUNIT_ASSERT(kBuiltinTagCount >= 12);
  }

  void builtin_tags_are_asymmetric() {
    for (int i = 0; i < kBuiltinTagCount; ++i) {
      const cv::Mat a = make_builtin_tag(i, 128);
      cv::Mat r;
      for (int code : {cv::ROTATE_90_CLOCKWISE, cv::ROTATE_180, cv::ROTATE_90_COUNTERCLOCKWISE}) {
        cv::rotate(a, r, code);
        CPPUNIT_ASSERT(mean_abs_diff(a, r) > 20.0);
      }
      for (int flip : {0, 1}) {
        cv::flip(a, r, flip);
        CPPUNIT_ASSERT(mean_abs_diff(a, r) > 20.0);
      }
    }
  }

  void builtin_tags_are_feature_rich_at_camera_scale() {
    // An 8 in tag on 8.89 px/in cameras, at the default SIFT scale (0.6x: ~43 px).
    const TagTrainingOptions opt = training_for(8.89, SiftOptions{}.roi_scale);
    for (int i = 0; i < 12; ++i) {
      const TagModel m = train_tag("builtin:" + std::to_string(i), make_builtin_tag(i), 8.0, opt);
      CPPUNIT_ASSERT(m.descriptors.rows >= 100);
      CPPUNIT_ASSERT_EQUAL(static_cast<size_t>(m.descriptors.rows), m.points_in.size());
      // Spread over the whole tag, not clustered on one corner.
      double sx = 0, sy = 0;
      for (const auto& p : m.points_in) {
        CPPUNIT_ASSERT(std::abs(p.x) <= 4.3 && std::abs(p.y) <= 4.3);
        sx += p.x * p.x, sy += p.y * p.y;
      }
      CPPUNIT_ASSERT(std::sqrt(sx / m.points_in.size()) > 1.5 && std::sqrt(sy / m.points_in.size()) > 1.5);
    }
  }

  void bad_specs_fail_with_their_name() {
    auto message_of = [](const std::string& spec) {
      try {
        load_tag_image(spec);
      } catch (const TagError& e) {
        return std::string(e.what());
      }
      return std::string("no error");
    };
    CPPUNIT_ASSERT(message_of("builtin:99").find("99") != std::string::npos);
    CPPUNIT_ASSERT(message_of("builtin:x").find("builtin:x") != std::string::npos);
    CPPUNIT_ASSERT(message_of("/nonexistent/okapi.png").find("/nonexistent/okapi.png") != std::string::npos);
    // A blank image has no features: training says so instead of tracking garbage.
    CPPUNIT_ASSERT_THROW(train_tag("blank", cv::Mat(256, 256, CV_8UC1, cv::Scalar(128)), 8.0), TagError);
  }

  void sift_keypoints_have_no_quarter_pixel_bias() {
    // Gaussian blobs at known sub-pixel centres: the nearest keypoint must
    // sit on them (uncorrected OpenCV 4.6 is 0.25 px off in x and y).
    double sum_dx = 0, sum_dy = 0;
    int n = 0;
    for (double cx : {40.0, 40.3, 40.6}) {
      const double cy = 41.0 + (cx - 40.0) / 2;
      cv::Mat img(81, 81, CV_32FC1);
      for (int y = 0; y < img.rows; ++y)
        for (int x = 0; x < img.cols; ++x)
          img.at<float>(y, x) =
              static_cast<float>(40 + 180 * std::exp(-((x - cx) * (x - cx) + (y - cy) * (y - cy)) / (2 * 3.0 * 3.0)));
      cv::Mat img8;
      img.convertTo(img8, CV_8U);
      SiftOptions o;
      o.roi_scale = 1.0;
      o.max_features = 0;
      const Features f = detect_sift(img8, {0, 0}, o);
      CPPUNIT_ASSERT(!f.points.empty());
      cv::Point2f best = f.points[0];
      for (const auto& p : f.points)
        if (std::hypot(p.x - cx, p.y - cy) < std::hypot(best.x - cx, best.y - cy)) best = p;
      sum_dx += best.x - cx, sum_dy += best.y - cy, ++n;
    }
    CPPUNIT_ASSERT(std::abs(sum_dx / n) < 0.08);
    CPPUNIT_ASSERT(std::abs(sum_dy / n) < 0.08);
  }

  void descriptor_distances_match_opencv() {
    // Matching's distances (one matrix product) are OpenCV's within float
    // rounding, for real SIFT descriptors, contiguous or not.
    const TagModel tag = train_tag("builtin:2", make_builtin_tag(2), 8.0);
    CPPUNIT_ASSERT(tag.descriptors.rows > 40);
    const cv::Mat query = tag.descriptors.rowRange(3, 14), train = tag.descriptors.rowRange(0, 39);
    cv::Mat want;
    cv::batchDistance(query, train, want, CV_32F, cv::noArray(), cv::NORM_L2SQR);
    const cv::Mat got = squared_distances(query, train);
    CPPUNIT_ASSERT_EQUAL(query.rows, got.rows);
    CPPUNIT_ASSERT_EQUAL(train.rows, got.cols);
    // Descriptor rows have a squared norm of ~2.6e5: 0.5 is ~2e-6 of it.
    for (int i = 0; i < got.rows; ++i)
      for (int j = 0; j < got.cols; ++j) CPPUNIT_ASSERT(std::abs(got.at<float>(i, j) - want.at<float>(i, j)) < 0.5f);
    for (int i = 0; i < query.rows; ++i) CPPUNIT_ASSERT(got.at<float>(i, i + 3) < 0.5f);  // a row against itself
    cv::Mat wide;  // rows that are not contiguous (a view into a wider matrix)
    cv::hconcat(train, train, wide);
    CPPUNIT_ASSERT_EQUAL(0.0, cv::norm(squared_distances(query, wide.colRange(0, 128)), got, cv::NORM_INF));
    bool threw = false;
    try {
      squared_distances(query, query.colRange(0, 64));
    } catch (const std::invalid_argument& e) {
      threw = std::string(e.what()).find("128 and 64") != std::string::npos;
    }
    CPPUNIT_ASSERT(threw);
  }

  void library_lookup_and_duplicates() {
    TagLibrary lib({"builtin:0", "builtin:1"}, 8.0);
    CPPUNIT_ASSERT_EQUAL(static_cast<size_t>(2), lib.size());
    CPPUNIT_ASSERT(lib.contains("builtin:1"));
    CPPUNIT_ASSERT_THROW(lib.at("builtin:7"), TagError);
    CPPUNIT_ASSERT_THROW(lib.add(lib.at("builtin:0")), TagError);
  }
};

CPPUNIT_TEST_SUITE_REGISTRATION(TagsTest);
