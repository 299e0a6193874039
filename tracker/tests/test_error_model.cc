// The tracker's error model (pose_source: model): the file reads back what
// was written and names file and line of a bad value; the estimator
// recovers known statistics; the model tracker reproduces the file's noise,
// detection chain and views, deterministically per seed.
#include <cppunit/extensions/HelperMacros.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>

#include <unistd.h>

#include "tracker/error_model.hpp"
#include "tracker/model_tracker.hpp"

using namespace mint;
using namespace mint::tracker;

namespace {

ErrorModel sample_model() {
  ErrorModel m;
  m.measured_by = "test \"quoted\"";
  m.measured_at = "2026-12-16T19:00:00Z";
  m.measured_on = "in-code: a model with round figures";
  m.samples = 1000;
  m.along_in = {0.004, 0.012, 0.6};
  m.across_in = {-0.002, 0.008, 0.3};
  m.heading_deg = {0.01, 0.15, 0.5};
  m.detect_rate = 0.99;
  m.lose_per_cycle = 0.01;
  m.regain_per_cycle = 0.9;
  m.losses_seen = 10;
  m.reported_error_in = 0.02;
  m.inliers = 40;
  m.latency_ms = 3.5;
  return m;
}

// One camera over (0..72, 0..54) in: 640x480 px at 8.89 px/in.
std::vector<CameraModel> one_camera() {
  CameraPose pose;
  pose.center_in = {36, 27};
  return {CameraModel("cam0", {640, 480}, homography_from_pose(pose))};
}

std::string error_parsing(const std::string& text) {
  try {
    parse_error_model(text, "m.yaml");
  } catch (const ErrorModelError& e) {
    return e.what();
  }
  return "";
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

struct Moments {
  double mean = 0, sigma = 0, correlation = 0;
};
Moments moments(const std::vector<double>& v) {
  Moments m;
  for (double x : v) m.mean += x;
  m.mean /= v.size();
  double var = 0, cov = 0;
  for (size_t i = 0; i < v.size(); ++i) {
    var += (v[i] - m.mean) * (v[i] - m.mean);
    if (i) cov += (v[i] - m.mean) * (v[i - 1] - m.mean);
  }
  m.sigma = std::sqrt(var / v.size());
  m.correlation = cov / var;
  return m;
}

}  // namespace

class ErrorModelTest : public CppUnit::TestFixture {
  CPPUNIT_TEST_SUITE(ErrorModelTest);
  CPPUNIT_TEST(written_model_reads_back);
  CPPUNIT_TEST(bad_values_name_file_and_line);
  CPPUNIT_TEST(builtin_default_is_measured);
  CPPUNIT_TEST(estimator_recovers_known_statistics);
  CPPUNIT_TEST(model_tracker_reproduces_the_noise);
  CPPUNIT_TEST(detection_chain_and_views);
  CPPUNIT_TEST(static_robots_are_rescanned_like_the_tracker);
  CPPUNIT_TEST(deterministic_per_seed);
  CPPUNIT_TEST_SUITE_END();

 public:
  void written_model_reads_back() {
    const ErrorModel m = sample_model();
    const std::string path = "/tmp/mint-error-model-" + std::to_string(::getpid()) + ".yaml";
    write_error_model(m, path);
    const ErrorModel r = load_error_model(path);
    std::remove(path.c_str());
    CPPUNIT_ASSERT_EQUAL(m.measured_by, r.measured_by);
    CPPUNIT_ASSERT_EQUAL(m.measured_on, r.measured_on);
    CPPUNIT_ASSERT_EQUAL(m.samples, r.samples);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(m.along_in.sigma, r.along_in.sigma, 1e-9);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(m.across_in.bias, r.across_in.bias, 1e-9);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(m.heading_deg.correlation, r.heading_deg.correlation, 1e-9);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(m.lose_per_cycle, r.lose_per_cycle, 1e-12);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(m.regain_per_cycle, r.regain_per_cycle, 1e-12);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(m.latency_ms, r.latency_ms, 1e-12);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(m.inliers, r.inliers, 1e-12);
  }

  void bad_values_name_file_and_line() {
    const std::string good = format_error_model(sample_model());
    CPPUNIT_ASSERT_EQUAL(std::string(), error_parsing(good));
    std::string bad = good;
    const size_t at = bad.find("sigma: 0.012");
    bad.replace(at, 12, "sigma: big");
    const std::string line = std::to_string(1 + std::count(bad.begin(), bad.begin() + at, '\n'));
    const std::string e = error_parsing(bad);
    CPPUNIT_ASSERT_MESSAGE(e, contains(e, "m.yaml:" + line + ": along_in.sigma must be a number, not 'big'"));
    bad = good;
    bad.replace(bad.find("rate: 0.99"), 10, "rate: 1.5");
    CPPUNIT_ASSERT_MESSAGE(error_parsing(bad), contains(error_parsing(bad), "detection.rate must be in [0, 1]"));
    const std::string unknown = error_parsing(good + "surprise: 1\n");
    CPPUNIT_ASSERT_MESSAGE(unknown, contains(unknown, "unknown field 'surprise'"));
    const std::string missing = error_parsing(good.substr(0, good.find("latency_ms")));
    CPPUNIT_ASSERT_MESSAGE(missing, contains(missing, "has no 'latency_ms'"));
    CPPUNIT_ASSERT(contains(error_parsing("a: [1"), "m.yaml:"));
  }

  void builtin_default_is_measured() {
    const ErrorModel m = default_error_model();
    CPPUNIT_ASSERT(contains(m.measured_by, "mint-bench-tracking"));
    CPPUNIT_ASSERT(contains(m.measured_on, "virtual cameras"));
    CPPUNIT_ASSERT(m.samples >= 1000);
    CPPUNIT_ASSERT(m.along_in.sigma > 0 && m.across_in.sigma > 0 && m.heading_deg.sigma > 0);
  }

  void estimator_recovers_known_statistics() {
    std::mt19937 rng(5);
    std::normal_distribution<double> n(0, 1);
    ErrorModelEstimator est;
    const double rho = 0.5, sa = 0.02, sc = 0.01;
    for (int seq = 0; seq < 20; ++seq) {
      double ea = n(rng) * sa, ec = n(rng) * sc;
      for (int k = 0; k < 500; ++k) {
        ea = rho * ea + std::sqrt(1 - rho * rho) * sa * n(rng);
        ec = rho * ec + std::sqrt(1 - rho * rho) * sc * n(rng);
        const Pose2 truth{50, 40, kPi / 2};  // facing +y: along is +y, across is -x
        const bool found = k % 50 != 49;     // one loss of one cycle in every 50
        est.add("s" + std::to_string(seq), found, {truth.x - ec + 0.0, truth.y + ea + 0.005, truth.theta}, truth, 0.03,
                30);
      }
    }
    const ErrorModel m = est.estimate();
    CPPUNIT_ASSERT_EQUAL(10000L, m.samples);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(0.98, m.detect_rate, 1e-9);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(0.005, m.along_in.bias, 0.002);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(sa, m.along_in.sigma, 0.05 * sa);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(sc, m.across_in.sigma, 0.05 * sc);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(rho, m.along_in.correlation, 0.05);
    CPPUNIT_ASSERT_EQUAL(200L, m.losses_seen);  // 10 one-cycle losses in each of 20 runs
    CPPUNIT_ASSERT_DOUBLES_EQUAL(200.0 / 9800, m.lose_per_cycle, 1e-9);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(1.0, m.regain_per_cycle, 1e-9);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(0.03, m.reported_error_in, 1e-9);
    ErrorModelEstimator few;
    few.add("a", true, {}, {});
    CPPUNIT_ASSERT_THROW(few.estimate(), ErrorModelError);
  }

  void model_tracker_reproduces_the_noise() {
    ErrorModel m = sample_model();
    m.lose_per_cycle = 0;
    ModelTracker mt(m, {"r0"}, one_camera(), 3);
    const Pose2 truth{30, 20, 0.3};
    std::vector<double> along, across, heading;
    for (int k = 0; k < 20000; ++k) {
      const auto tr = mt.track(k * 0.05, {{"r0", truth, {}, true}}, {truth}, {{0, 0}});
      CPPUNIT_ASSERT(!tr[0].lost && tr[0].measured);
      CPPUNIT_ASSERT(tr[0].source == agent::PoseOrigin::Model);
      const double dx = tr[0].pose.x - truth.x, dy = tr[0].pose.y - truth.y;
      along.push_back(dx * std::cos(truth.theta) + dy * std::sin(truth.theta));
      across.push_back(-dx * std::sin(truth.theta) + dy * std::cos(truth.theta));
      heading.push_back(wrap_angle(tr[0].pose.theta - truth.theta) * 180 / kPi);
    }
    const Moments a = moments(along), c = moments(across), h = moments(heading);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(m.along_in.bias, a.mean, 0.001);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(m.along_in.sigma, a.sigma, 0.05 * m.along_in.sigma);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(m.along_in.correlation, a.correlation, 0.05);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(m.across_in.bias, c.mean, 0.001);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(m.across_in.sigma, c.sigma, 0.05 * m.across_in.sigma);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(m.heading_deg.sigma, h.sigma, 0.05 * m.heading_deg.sigma);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(m.heading_deg.bias, h.mean, 0.01);
  }

  void detection_chain_and_views() {
    ErrorModel m = sample_model();
    m.lose_per_cycle = 0.1;
    m.regain_per_cycle = 0.4;  // stationary detection 0.4 / 0.5 = 0.8
    ModelTracker mt(m, {"r0", "r1"}, one_camera(), 4);
    const Pose2 seen{30, 20, 0}, unseen{100, 20, 0};  // r1 beyond the camera's 72 in
    long found = 0, n = 20000;
    for (long k = 0; k < n; ++k) {
      const auto tr = mt.track(k * 0.05, {{"r0", seen, {}, true}, {"r1", unseen, {}, true}}, {seen, unseen}, {{}, {}});
      found += !tr[0].lost;
      CPPUNIT_ASSERT(tr[1].lost);
      if (!tr[0].lost) CPPUNIT_ASSERT_EQUAL(std::string("cam0"), tr[0].cameras.at(0));
      if (k == 0) CPPUNIT_ASSERT_EQUAL(std::string("outside every camera's view"), tr[1].reason);
    }
    CPPUNIT_ASSERT_DOUBLES_EQUAL(0.8, double(found) / n, 0.02);
  }

  void static_robots_are_rescanned_like_the_tracker() {
    ModelTracker mt(sample_model(), {"r0", "r1"}, one_camera(), 5);
    const Pose2 a{20, 20, 0}, b{50, 30, 0};
    int measured_a = 0, measured_b = 0;
    for (int k = 0; k <= 200; ++k) {  // 10 s at 50 ms, both parked after the first cycle
      const auto tr = mt.track(k * 0.05, {{"r0", a, {}, false}, {"r1", b, {}, false}}, {a, b}, {{}, {}});
      measured_a += tr[0].measured;
      measured_b += tr[1].measured;
      if (!tr[0].measured) CPPUNIT_ASSERT(tr[0].measured_at_s < k * 0.05);
    }
    // Once at start, then one rescan a second each (one robot per cycle).
    CPPUNIT_ASSERT(measured_a >= 10 && measured_a <= 12);
    CPPUNIT_ASSERT(measured_b >= 10 && measured_b <= 12);
  }

  void deterministic_per_seed() {
    const auto run = [](unsigned seed) {
      ModelTracker mt(sample_model(), {"r0"}, one_camera(), seed);
      std::vector<double> xs;
      for (int k = 0; k < 100; ++k) {
        const Pose2 p{20 + 0.2 * k, 20, 0};
        const auto tr = mt.track(k * 0.05, {{"r0", p, {4, 0}, true}}, {p}, {{4, 0}});
        xs.push_back(tr[0].pose.x);
      }
      return xs;
    };
    CPPUNIT_ASSERT(run(7) == run(7));
    CPPUNIT_ASSERT(run(7) != run(8));
  }
};

CPPUNIT_TEST_SUITE_REGISTRATION(ErrorModelTest);
