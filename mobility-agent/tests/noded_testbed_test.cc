// Robots driven through mint-noded processes inside the ClosedLoopTestbed
// (Controller, SIFT tracker, virtual cameras): the testbed file's noded
// fields; the closed loop through a noded equals the in-process run; the
// testbed checks a noded against the file; and a noded killed mid-move
// fails that robot's move, naming the process, while the other robot's
// move completes.
#include <cppunit/extensions/HelperMacros.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <memory>
#include <string>

#include "mobility-agent/bench/nav_world.hpp"
#include "testbed/testbed_config.hpp"
#include "mobility-agent/closed_loop_testbed.hpp"
#include "tests/support/child_process.hpp"

using namespace mint;
using namespace mint::agent;
using namespace mint::agent::navbench;
using mint::testsupport::Child;
using mint::testsupport::TempDir;
namespace fs = std::filesystem;

namespace {

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

// A virtual-robot noded on ipc:// in `dir`, serving once this returns.
struct Noded {
  std::string endpoint;
  std::unique_ptr<Child> process;
};
Noded start_noded(const fs::path& dir, const std::string& name, const std::string& protocol, const std::string& start,
                  unsigned seed) {
  Noded n;
  n.endpoint = "ipc://" + (dir / (name + ".sock")).string();
  n.process = std::make_unique<Child>(
      std::vector<std::string>{MINT_NODED_BIN, "--robot", "virtual", "--protocol", protocol, "--start", start, "--seed",
                               std::to_string(seed), "--bind", n.endpoint},
      dir / (name + ".log"));
  const std::string bound = n.process->line();
  if (bound != n.endpoint) throw std::runtime_error("noded " + name + " did not come up: '" + bound + "'");
  return n;
}

std::string error_of(const fs::path& file, const std::string& yaml) {
  std::ofstream(file) << yaml;
  try {
    load_testbed(file.string());
  } catch (const TestbedError& e) {
    return e.what();
  }
  return "(no error)";
}

std::string construction_error(const TestbedConfig& cfg) {
  try {
    ClosedLoopTestbed tb(cfg);
  } catch (const TestbedError& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

class NodedTestbedTest : public CppUnit::TestFixture {
  CPPUNIT_TEST_SUITE(NodedTestbedTest);
  CPPUNIT_TEST(testbed_file_names_nodeds);
  CPPUNIT_TEST(bad_noded_fields_name_the_line);
  CPPUNIT_TEST(testbed_checks_the_noded_against_the_file);
  CPPUNIT_TEST(closed_loop_through_a_noded_equals_in_process);
  CPPUNIT_TEST(killed_noded_fails_its_robot_only);
  CPPUNIT_TEST_SUITE_END();

 public:
  void testbed_file_names_nodeds() {
    TempDir dir;
    const fs::path key = dir.path / "noded.public";
    std::ofstream(key) << std::string(40, 'k') << "\n";
    const fs::path file = dir.path / "testbed.yaml";
    std::ofstream(file)
        << "arena: {width_in: 72, height_in: 54}\n"
           "noded_timeout_ms: 300\n"
           "robots:\n"
           "  - {id: r0, noded: \"ipc:///tmp/r0.sock\"}\n"
           "  - {id: r1, noded: \"tcp://10.1.2.3:5580\", noded_public_key: noded.public, protocol: oi,\n"
           "     start: [20, 20, 90]}\n"
           "  - {id: r2, start: [50, 30, 0]}\n";
    const TestbedConfig cfg = load_testbed(file.string());
    CPPUNIT_ASSERT_EQUAL(300, cfg.noded_timeout_ms);
    CPPUNIT_ASSERT_EQUAL(std::string("ipc:///tmp/r0.sock"), cfg.robots[0].noded);
    CPPUNIT_ASSERT(!cfg.robots[0].start_given);  // the noded's own start
    CPPUNIT_ASSERT(cfg.robots[0].noded_public_z85.empty());
    CPPUNIT_ASSERT_EQUAL(std::string(40, 'k'), cfg.robots[1].noded_public_z85);
    CPPUNIT_ASSERT_EQUAL(key.string(), cfg.robots[1].noded_public_key_file);
    CPPUNIT_ASSERT(cfg.robots[1].start_given);
    CPPUNIT_ASSERT(cfg.robots[2].noded.empty());
    CPPUNIT_ASSERT_EQUAL(1000, TestbedConfig{}.noded_timeout_ms);
  }

  void bad_noded_fields_name_the_line() {
    TempDir dir;
    const fs::path file = dir.path / "testbed.yaml";
    const std::string head = "arena: {width_in: 72, height_in: 54}\nrobots:\n  - {id: r0, start: [20, 20, 0]}\n";
    std::string e = error_of(file, head + "  - {id: r1, noded: \"udp://127.0.0.1:5580\"}\n");
    CPPUNIT_ASSERT_MESSAGE(e, contains(e, "testbed.yaml:4: robot r1 noded must be a tcp://HOST:PORT or ipc://PATH"));
    e = error_of(file, head + "  - {id: r1, noded: \"tcp://127.0.0.1\"}\n");
    CPPUNIT_ASSERT_MESSAGE(e, contains(e, ":4: robot r1 noded tcp://127.0.0.1 needs a port"));
    e = error_of(file, head + "  - {id: r1, noded: \"tcp://10.1.2.3:5580\"}\n");
    CPPUNIT_ASSERT_MESSAGE(e, contains(e, ":4: robot r1 noded tcp://10.1.2.3:5580 is not on this machine") &&
                                  contains(e, "noded_public_key"));
    e = error_of(file, head + "  - {id: r1, noded: \"tcp://10.1.2.3:5580\", noded_public_key: none.public}\n");
    CPPUNIT_ASSERT_MESSAGE(e,
                           contains(e, ":4: robot r1 noded_public_key: ") && contains(e, "none.public: cannot read"));
    e = error_of(file, head + "  - {id: r1, start: [40, 20, 0], noded_public_key: k.public}\n");
    CPPUNIT_ASSERT_MESSAGE(e, contains(e, ":4: robot r1 has a noded_public_key but no noded"));
    e = error_of(file, head + "  - {id: r1, noded: \"ipc:///tmp/r1\", link: /dev/ttyUSB0}\n");
    CPPUNIT_ASSERT_MESSAGE(e, contains(e, ":4: robot r1 has a noded: its link is the noded's"));
    e = error_of(file, head + "  - {id: r1, noded: \"ipc:///tmp/r1\", baud: 57600}\n");
    CPPUNIT_ASSERT_MESSAGE(e, contains(e, ":4: robot r1 has a noded: its baud is the noded's"));
    e = error_of(file, head + "  - {id: r1, noded: \"ipc:///tmp/r1\"}\npose_source: ground-truth\n");
    CPPUNIT_ASSERT_MESSAGE(e, contains(e, ":4: robot r1 has a noded, which pose_source: ground-truth"));
    e = error_of(file, head + "noded_timeout_ms: 0\n");
    CPPUNIT_ASSERT_MESSAGE(e, contains(e, ":4: noded_timeout_ms must be positive"));
    e = error_of(file, head + "noded_timeout_ms: 90000\n");
    CPPUNIT_ASSERT_MESSAGE(e, contains(e, ":4: noded_timeout_ms must be between 1 and 60000"));
  }

  void testbed_checks_the_noded_against_the_file() {
    TempDir dir;
    const Noded noded = start_noded(dir.path, "r0", "oi", "20,20,0", 1000);
    TestbedConfig cfg = make_testbed(72, 54, 1, 1);
    add_robot(cfg, {0, 0, 0}, "sci");
    cfg.robots[0].noded = noded.endpoint;
    cfg.robots[0].line = 9;
    std::string e = construction_error(cfg);
    CPPUNIT_ASSERT_MESSAGE(
        e, contains(e, ":9: robot r0 noded " + noded.endpoint + " speaks OI") && contains(e, "says protocol sci"));
    cfg.robots[0].protocol = mint::testbed::Protocol::Oi;
    cfg.robots[0].start = {30, 20, 0};
    cfg.robots[0].start_given = true;
    e = construction_error(cfg);
    CPPUNIT_ASSERT_MESSAGE(e, contains(e, "has its virtual Roomba at (20.000000, 20.000000, 0.000000 deg)"));
    cfg.robots[0].start_given = false;
    {
      ClosedLoopTestbed tb(cfg);  // the noded's start is the robot's
      CPPUNIT_ASSERT_DOUBLES_EQUAL(20.0, tb.true_pose("r0").x, 1e-12);
      CPPUNIT_ASSERT_THROW(tb.link("r0"), std::invalid_argument);
      tb.advance_to(0.1);
    }
    e = construction_error(cfg);
    CPPUNIT_ASSERT_MESSAGE(e, contains(e, "is at t = 0.100000 s already: each run needs a freshly started noded"));
    cfg.robots[0].noded = "ipc://" + (dir.path / "nobody.sock").string();
    TestbedConfig quick = cfg;
    quick.noded_timeout_ms = 100;
    e = construction_error(quick);
    CPPUNIT_ASSERT_MESSAGE(e, contains(e, ":9: robot r0: driver process " + quick.robots[0].noded + " not answering"));
  }

  void closed_loop_through_a_noded_equals_in_process() {
    // The in-process robot 0 of seed 1 has the virtual Roomba seed 1000.
    TempDir dir;
    const Noded noded = start_noded(dir.path, "r0", "sci", "14,14,0", 1000);
    TestbedConfig local_cfg = make_testbed(72, 54, 1, 1);
    add_robot(local_cfg, {14, 14, 0});
    TestbedConfig remote_cfg = local_cfg;
    remote_cfg.robots[0].noded = noded.endpoint;
    ClosedLoopTestbed local(local_cfg), remote(remote_cfg);
    const Point2 goal{40, 30};
    local.submit({1, "r0", goal, 200.0, 0.0});
    remote.submit({1, "r0", goal, 200.0, 0.0});
    MoveOutcome local_outcome, remote_outcome;
    double t = 0;
    for (int k = 1; k <= 400 && (local.busy() || remote.busy()); ++k) {
      t = k * local_cfg.cycle_s;
      for (const auto& o : local.advance_to(t).outcomes) local_outcome = o;
      for (const auto& o : remote.advance_to(t).outcomes) remote_outcome = o;
      const Pose2 a = local.true_pose("r0"), b = remote.true_pose("r0");
      CPPUNIT_ASSERT_EQUAL_MESSAGE("t = " + std::to_string(t), a.x, b.x);
      CPPUNIT_ASSERT_EQUAL(a.y, b.y);
      CPPUNIT_ASSERT_EQUAL(a.theta, b.theta);
    }
    CPPUNIT_ASSERT(!local.busy() && !remote.busy());
    CPPUNIT_ASSERT(local_outcome.arrived && remote_outcome.arrived);
    CPPUNIT_ASSERT_EQUAL(local_outcome.t_s, remote_outcome.t_s);
    CPPUNIT_ASSERT_EQUAL(local_outcome.final_pose.x, remote_outcome.final_pose.x);
    CPPUNIT_ASSERT(std::hypot(remote.true_pose("r0").x - goal.x, remote.true_pose("r0").y - goal.y) < 0.3);
  }

  void killed_noded_fails_its_robot_only() {
    TempDir dir;
    Noded n0 = start_noded(dir.path, "r0", "sci", "14,14,0", 1000);
    Noded n1 = start_noded(dir.path, "r1", "oi", "14,40,0", 1001);
    TestbedConfig cfg = make_testbed(72, 54, 1, 1);
    cfg.noded_timeout_ms = 300;
    add_robot(cfg, {14, 14, 0});
    add_robot(cfg, {14, 40, 0}, "oi");
    cfg.robots[0].noded = n0.endpoint;
    cfg.robots[1].noded = n1.endpoint;
    ClosedLoopTestbed tb(cfg);
    tb.submit({1, "r0", {58, 14}, 200.0, 0.0});
    tb.submit({2, "r1", {58, 40}, 200.0, 0.0});
    Pose2 r0_when_killed;
    const RunStats s = run(tb, cfg, 40.0, [&](double t) {
      if (std::fabs(t - 1.0) < 1e-6) {  // mid-move: r0 is driving
        r0_when_killed = tb.true_pose("r0");
        n0.process->signal(SIGKILL);
        n0.process->wait_exit();
      }
      return true;
    });
    CPPUNIT_ASSERT(!s.timed_out);
    CPPUNIT_ASSERT(r0_when_killed.x > 15.0);  // it had started moving
    const MoveOutcome* failed = outcome_of(s, 1);
    CPPUNIT_ASSERT(failed);
    CPPUNIT_ASSERT(!failed->arrived);
    CPPUNIT_ASSERT_MESSAGE(reason_text(failed->reason),
                           contains(reason_text(failed->reason), "driver process " + n0.endpoint + " not answering"));
    CPPUNIT_ASSERT(failed->t_s < 1.2);  // reported in the cycle that found it silent
    const MoveOutcome* other = outcome_of(s, 2);
    CPPUNIT_ASSERT(other);
    CPPUNIT_ASSERT_MESSAGE(reason_text(other->reason), other->arrived);
    CPPUNIT_ASSERT(std::hypot(tb.true_pose("r1").x - 58, tb.true_pose("r1").y - 40) < 0.3);
    CPPUNIT_ASSERT_EQUAL(0, s.collisions);
  }
};

CPPUNIT_TEST_SUITE_REGISTRATION(NodedTestbedTest);
