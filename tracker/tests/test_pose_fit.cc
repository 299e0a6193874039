// Pose fit: exact recovery, robustness to outliers, and rejection (not a
// wrong pose) when there are too few inliers or the scale is not the tag's.
#include <cppunit/extensions/HelperMacros.h>

#include <cmath>
#include <random>

#include "tracker/pose_fit.hpp"

using namespace mint;
using namespace mint::tracker;

class PoseFitTest : public CppUnit::TestFixture {
  CPPUNIT_TEST_SUITE(PoseFitTest);
  CPPUNIT_TEST(recovers_pose_with_noise_and_outliers);
  CPPUNIT_TEST(too_few_inliers_is_rejected);
  CPPUNIT_TEST(wrong_scale_is_rejected);
  CPPUNIT_TEST(is_deterministic);
  CPPUNIT_TEST_SUITE_END();

  static void make(const Pose2& pose, double scale, int n, int outliers, double noise, std::vector<cv::Point2f>& tag,
                   std::vector<cv::Point2d>& arena, unsigned seed = 3) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-4, 4), far(-40, 40);
    std::normal_distribution<double> g(0, noise);
    tag.clear(), arena.clear();
    const double c = std::cos(pose.theta) * scale, s = std::sin(pose.theta) * scale;
    for (int i = 0; i < n + outliers; ++i) {
      const cv::Point2f t(static_cast<float>(u(rng)), static_cast<float>(u(rng)));
      tag.push_back(t);
      if (i < n)
        arena.emplace_back(pose.x + c * t.x - s * t.y + g(rng), pose.y + s * t.x + c * t.y + g(rng));
      else
        arena.emplace_back(pose.x + far(rng), pose.y + far(rng));
    }
  }

 public:
  void recovers_pose_with_noise_and_outliers() {
    std::vector<cv::Point2f> tag;
    std::vector<cv::Point2d> arena;
    const Pose2 truth{50.3, 41.7, 2.9};
    make(truth, 1.0, 30, 15, 0.02, tag, arena);
    const PoseFit f = fit_tag_pose(tag, arena);
    CPPUNIT_ASSERT_MESSAGE(f.reason, f.ok);
    CPPUNIT_ASSERT_EQUAL(30, f.inliers);
    CPPUNIT_ASSERT(distance(f.pose, truth) < 0.02);
    CPPUNIT_ASSERT(std::abs(wrap_angle(f.pose.theta - truth.theta)) < 0.005);
    // The error estimate is of the right size (noise / sqrt(n)).
    CPPUNIT_ASSERT(f.covariance(0, 0) > 0 && std::sqrt(f.covariance(0, 0)) < 0.02);
  }

  void too_few_inliers_is_rejected() {
    std::vector<cv::Point2f> tag;
    std::vector<cv::Point2d> arena;
    make({10, 10, 0.5}, 1.0, 5, 20, 0.02, tag, arena);
    const PoseFit f = fit_tag_pose(tag, arena);
    CPPUNIT_ASSERT(!f.ok);
    CPPUNIT_ASSERT(f.reason.find("inliers") != std::string::npos);
    CPPUNIT_ASSERT(!fit_tag_pose({}, {}).ok);
  }

  void wrong_scale_is_rejected() {
    std::vector<cv::Point2f> tag;
    std::vector<cv::Point2d> arena;
    make({10, 10, 0.5}, 1.3, 30, 0, 0.01, tag, arena);
    const PoseFit f = fit_tag_pose(tag, arena);
    CPPUNIT_ASSERT(!f.ok);
    CPPUNIT_ASSERT(f.reason.find("scale") != std::string::npos);
  }

  void is_deterministic() {
    std::vector<cv::Point2f> tag;
    std::vector<cv::Point2d> arena;
    make({70, 20, -1.0}, 1.0, 20, 20, 0.05, tag, arena, 9);
    const PoseFit a = fit_tag_pose(tag, arena), b = fit_tag_pose(tag, arena);
    CPPUNIT_ASSERT(a.ok && b.ok);
    CPPUNIT_ASSERT_EQUAL(a.pose.x, b.pose.x);
    CPPUNIT_ASSERT_EQUAL(a.pose.theta, b.pose.theta);
  }
};

CPPUNIT_TEST_SUITE_REGISTRATION(PoseFitTest);
