// pose_source: model — the closed loop (drivers over real SCI/OI bytes,
// virtual Roombas, controller, planner) with the tracker's measured error
// model instead of rendering and SIFT: poses say "model", a move arrives,
// a parked robot's poses scatter as the model file says, runs repeat per
// seed, and a bad model file is named with its line.
#include <cppunit/extensions/HelperMacros.h>

#include <cmath>
#include <cstdio>
#include <fstream>

#include <unistd.h>

#include "mobility-agent/agent_factory.hpp"
#include "mobility-agent/bench/nav_world.hpp"
#include "tracker/error_model.hpp"

using namespace mint;
using namespace mint::agent;
using namespace mint::agent::navbench;

namespace {

TestbedConfig model_testbed(unsigned seed = 1) {
  TestbedConfig cfg = make_testbed(72, 54, 1, 1, 0.0, seed);
  cfg.pose_source = PoseSource::Model;
  add_robot(cfg, {14, 14, 0});
  return cfg;
}

std::string write_file(const std::string& name, const std::string& text) {
  const std::string path = "/tmp/mint-model-test-" + std::to_string(::getpid()) + "-" + name;
  std::ofstream(path) << text;
  return path;
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

}  // namespace

class ModelTestbedTest : public CppUnit::TestFixture {
  CPPUNIT_TEST_SUITE(ModelTestbedTest);
  CPPUNIT_TEST(move_arrives_with_model_poses);
  CPPUNIT_TEST(parked_robot_scatters_as_the_model_file_says);
  CPPUNIT_TEST(same_seed_same_run);
  CPPUNIT_TEST(bad_model_file_is_named_with_its_line);
  CPPUNIT_TEST_SUITE_END();

 public:
  void move_arrives_with_model_poses() {
    const TestbedConfig cfg = model_testbed();
    ClosedLoopTestbed tb(cfg);
    CPPUNIT_ASSERT(PoseOrigin::Model == tb.pose_source());
    const Point2 goal{56, 38};
    tb.submit({1, "r0", goal, 200.0, 0.0});
    std::vector<MoveOutcome> outcomes;
    long poses = 0, cycles = 0;
    bool all_model = true;
    for (double t = 0.05; t < 30.0 && outcomes.empty(); t += cfg.cycle_s, ++cycles) {
      const StepReport r = tb.advance_to(t);
      outcomes.insert(outcomes.end(), r.outcomes.begin(), r.outcomes.end());
      for (const auto& p : r.poses) {
        ++poses;
        all_model = all_model && p.source == PoseOrigin::Model && p.cameras == 1 && p.inliers > 0 && p.error_in > 0;
      }
    }
    CPPUNIT_ASSERT_EQUAL(size_t(1), outcomes.size());
    CPPUNIT_ASSERT_EQUAL(std::string("arrived"), reason_text(outcomes[0].reason));
    const Pose2 at = tb.true_pose("r0");
    CPPUNIT_ASSERT(std::hypot(at.x - goal.x, at.y - goal.y) < 0.3);
    CPPUNIT_ASSERT(all_model);
    CPPUNIT_ASSERT(poses > 0.9 * cycles);  // a pose every cycle while moving
  }

  void parked_robot_scatters_as_the_model_file_says() {
    // 1000 s parked: one rescan a second, 1000 poses against the truth.
    const tracker::ErrorModel m = tracker::default_error_model();
    TestbedConfig cfg = model_testbed();
    ClosedLoopTestbed tb(cfg);
    std::vector<double> along, across, heading;
    for (double t = 0.05; t < 1000.0; t += cfg.cycle_s)
      for (const auto& p : tb.advance_to(t).poses) {
        const Pose2 truth = tb.true_pose("r0");
        const double dx = p.pose.x - truth.x, dy = p.pose.y - truth.y;
        along.push_back(dx * std::cos(truth.theta) + dy * std::sin(truth.theta));
        across.push_back(-dx * std::sin(truth.theta) + dy * std::cos(truth.theta));
        heading.push_back(wrap_angle(p.pose.theta - truth.theta) * 180 / kPi);
      }
    CPPUNIT_ASSERT(along.size() >= 990 && along.size() <= 1010);
    const auto check = [](const std::vector<double>& v, const tracker::AxisError& a, const char* what) {
      double mean = 0, var = 0;
      for (double x : v) mean += x;
      mean /= v.size();
      for (double x : v) var += (x - mean) * (x - mean);
      const double sigma = std::sqrt(var / (v.size() - 1));
      // 1000 nearly independent samples: the deviation within 12 %, the mean
      // within 4 standard errors.
      CPPUNIT_ASSERT_MESSAGE(what, std::fabs(sigma - a.sigma) <= 0.12 * a.sigma);
      CPPUNIT_ASSERT_MESSAGE(what, std::fabs(mean - a.bias) <= 4 * a.sigma / std::sqrt(v.size()));
    };
    check(along, m.along_in, "along");
    check(across, m.across_in, "across");
    check(heading, m.heading_deg, "heading");
  }

  void same_seed_same_run() {
    const auto run_once = [](unsigned seed) {
      const TestbedConfig cfg = model_testbed(seed);
      ClosedLoopTestbed tb(cfg);
      tb.submit({1, "r0", {50, 30}, 250.0, 0.0});
      std::vector<double> xs;
      for (double t = 0.05; t < 8.0; t += cfg.cycle_s)
        for (const auto& p : tb.advance_to(t).poses) xs.push_back(p.pose.x), xs.push_back(p.pose.theta);
      return xs;
    };
    const auto a = run_once(3);
    CPPUNIT_ASSERT(a.size() > 100);
    CPPUNIT_ASSERT(a == run_once(3));
    CPPUNIT_ASSERT(a != run_once(4));
  }

  void bad_model_file_is_named_with_its_line() {
    std::string text = tracker::format_error_model(tracker::default_error_model());
    text.replace(text.find("latency_ms:"), 11, "latency_ms: slow #");
    const std::string model = write_file("model.yaml", text);
    const std::string head =
        "arena: {width_in: 72, height_in: 54}\n"
        "cameras:\n"
        "  - {id: cam0, source: virtual, size: [640, 480], center_in: [36, 27]}\n"
        "robots:\n"
        "  - {id: r0, tag: \"builtin:0\", link: virtual, protocol: sci, start: [14, 14, 0]}\n";
    const std::string file = write_file("testbed.yaml", head + "pose_source: model\nerror_model: " + model + "\n");
    std::string e;
    try {
      make_agent(load_testbed(file));
    } catch (const TestbedError& err) {
      e = err.what();
    }
    CPPUNIT_ASSERT_MESSAGE(e, contains(e, file + ":7: error_model: " + model + ":"));
    CPPUNIT_ASSERT_MESSAGE(e, contains(e, "latency_ms must be a number, not 'slow'"));
    // A model file with another pose source is a mistake, not ignored.
    const std::string sift = write_file("sift.yaml", head + "error_model: " + model + "\n");
    e.clear();
    try {
      load_testbed(sift);
    } catch (const TestbedError& err) {
      e = err.what();
    }
    CPPUNIT_ASSERT_MESSAGE(e, contains(e, sift + ":6: error_model is the file of pose_source: model"));
    for (const auto& f : {model, file, sift}) std::remove(f.c_str());
  }
};

CPPUNIT_TEST_SUITE_REGISTRATION(ModelTestbedTest);
