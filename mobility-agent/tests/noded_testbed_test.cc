// Robots driven through mint-noded processes inside the ClosedLoopTestbed
// (Controller, SIFT tracker, virtual cameras): the testbed file's noded
// fields; the closed loop through a noded equals the in-process run; the
// testbed checks a noded against the file; and a noded killed mid-move
// fails that robot's move, naming the process, while the other robot's
// move completes; a serial robot (mint-roomba-sim's pty behind a by-id
// link) unplugged mid-move is out of control, and once re-plugged, its
// noded has reopened it and a full scan found it, it takes a move again.
#include <cppunit/extensions/HelperMacros.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <thread>

#include "mobility-agent/bench/nav_world.hpp"
#include "testbed/testbed_config.hpp"
#include "mobility-agent/closed_loop_testbed.hpp"
#include "tests/support/child_process.hpp"
#include "tracker/tags.hpp"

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

// The true pose mint-roomba-sim prints on stderr (--print-pose), read from
// its log as the lines come: the physical robot, for the cameras' renderer.
class SimTruth {
 public:
  explicit SimTruth(const fs::path& log) : log_(log) {}
  std::optional<Pose2> latest() {
    if (!file_.is_open()) file_.open(log_);
    file_.clear();  // past the end last time: the sim writes on
    char buf[4096];
    while (file_.read(buf, sizeof buf), file_.gcount() > 0) partial_.append(buf, static_cast<size_t>(file_.gcount()));
    size_t nl;
    while ((nl = partial_.find('\n')) != std::string::npos) {
      double t, x, y, theta;
      if (std::sscanf(partial_.c_str(), "t=%lf x=%lf y=%lf theta=%lf", &t, &x, &y, &theta) == 4)
        last_ = Pose2{x, y, theta};
      partial_.erase(0, nl + 1);
    }
    return last_;
  }

 private:
  fs::path log_;
  std::ifstream file_;
  std::string partial_;
  std::optional<Pose2> last_;
};

// A mint-roomba-sim on a new pty, plugged in behind `by_id` (re-pointed
// atomically, as udev does).
std::unique_ptr<Child> plug_in_sim(const fs::path& dir, const fs::path& by_id, const fs::path& log, const Pose2& at) {
  std::ostringstream start;
  start << at.x << "," << at.y << "," << at.theta;
  auto sim = std::make_unique<Child>(std::vector<std::string>{MINT_ROOMBA_SIM_BIN, "--protocol", "sci", "--ideal",
                                                              "--start", start.str(), "--print-pose", "0.02"},
                                     log);
  const std::string pty = sim->line();
  if (pty.rfind("/dev/pts/", 0) != 0) throw std::runtime_error("mint-roomba-sim gave no pty: '" + pty + "'");
  fs::remove(dir / "next");
  fs::create_symlink(pty, dir / "next");
  fs::rename(dir / "next", by_id);
  return sim;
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
  CPPUNIT_TEST(replugged_serial_robot_rejoins_after_a_full_scan);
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

  // Item 2 of issue 11 end to end, on the wall clock: a serial robot (the
  // sim's pty behind a udev-style by-id link) driven through its mint-noded
  // by the closed loop; the cable is pulled mid-move (the sim killed), the
  // robot is plugged back in a few inches from where it stopped (carried
  // while unplugged) on a new pty behind the same link. The controller
  // holds it out of control until the noded has reopened the device and a
  // full scan has found it where it now is; then a new move arrives.
  void replugged_serial_robot_rejoins_after_a_full_scan() {
    TempDir dir;
    const fs::path by_id = dir.path / "usb-iRobot_Roomba-if00-port0";
    const Pose2 start{14, 14, 0};
    std::unique_ptr<Child> sim = plug_in_sim(dir.path, by_id, dir.path / "sim.log", start);
    auto truth = std::make_unique<SimTruth>(dir.path / "sim.log");
    const std::string endpoint = "ipc://" + (dir.path / "noded.sock").string();
    // A loaded test machine can starve the sim for longer than the 0.1 s a
    // robot may stay silent; the pulled cable is seen at once (hang-up) anyway.
    Child noded(
        {MINT_NODED_BIN, "--robot", by_id.string(), "--protocol", "sci", "--reply-timeout", "0.5", "--bind", endpoint},
        dir.path / "noded.log");
    CPPUNIT_ASSERT_EQUAL(endpoint, noded.line());
    TestbedConfig cfg = make_testbed(72, 54, 1, 1);
    add_robot(cfg, start);
    cfg.robots[0].noded = endpoint;
    ClosedLoopTestbed tb(cfg, {}, TestbedTime::Wall);
    // A real robot: the test draws it where the sim says it is (the photons).
    tb.scene().add_robot("r0", tracker::load_tag_image(cfg.robots[0].tag_image()), cfg.robots[0].tag_in, 0, start);

    std::vector<AgentEvent> events;
    std::vector<MoveOutcome> outcomes;
    const auto t0 = std::chrono::steady_clock::now();
    double t = 0;
    Pose2 drawn = start;
    // Cycles on the wall clock until `done` (true) or `limit_s` more seconds (false).
    auto run_until = [&](double limit_s, auto done) {
      const double give_up = t + limit_s;
      while (t < give_up) {
        if (const auto p = truth->latest()) {
          const double dt = cfg.cycle_s;
          tb.scene().set_robot_state("r0", *p, {(p->x - drawn.x) / dt, (p->y - drawn.y) / dt});
          drawn = *p;
        }
        t += cfg.cycle_s;
        std::this_thread::sleep_until(t0 + std::chrono::microseconds(static_cast<long>(t * 1e6)));
        const StepReport rep = tb.advance_to(t);
        for (const auto& e : rep.events) events.push_back(e);
        for (const auto& o : rep.outcomes) outcomes.push_back(o);
        if (done()) return true;
      }
      return false;
    };
    auto event = [&](const std::string& kind, const std::string& part) -> const AgentEvent* {
      for (const auto& e : events)
        if (e.robot == "r0" && event_kind_name(e.kind) == kind && contains(e.detail, part)) return &e;
      return nullptr;
    };
    // What happened, for a failure's message (a loaded machine can starve the sim).
    auto history = [&] {
      std::string h;
      for (const auto& e : events)
        if (e.kind != EventKind::Step)
          h += "\n  " + std::to_string(e.t_s) + " " + event_kind_name(e.kind) + ": " + e.detail;
      for (const auto& o : outcomes)
        h += "\n  move " + std::to_string(o.id) + " at " + std::to_string(o.t_s) + ": " + reason_text(o.reason);
      return h;
    };
    auto refused = [&](const std::string& part) {
      try {
        tb.submit({99, "r0", {30, 40}, 200.0, t});
      } catch (const std::invalid_argument& e) {
        return contains(e.what(), part);
      }
      return false;
    };

    bool ok = false;
    CPPUNIT_ASSERT_MESSAGE("never tracked",
                           run_until(5.0, [&] { return tb.last_pose("r0")->source == PoseOrigin::Sift; }));
    tb.submit({1, "r0", {58, 14}, 200.0, t});
    CPPUNIT_ASSERT(run_until(5.0, [&] { return drawn.x > start.x + 6; }));  // driving
    sim.reset();                                                            // SIGKILL: the cable is pulled mid-move
    ok = run_until(3.0, [&] { return event("fault", "may still be moving"); });
    CPPUNIT_ASSERT_MESSAGE("no runaway fault" + history(), ok);
    CPPUNIT_ASSERT(!outcomes.empty());
    CPPUNIT_ASSERT_EQUAL(1L, static_cast<long>(outcomes[0].id));
    CPPUNIT_ASSERT(!outcomes[0].arrived);
    CPPUNIT_ASSERT_MESSAGE(reason_text(outcomes[0].reason), contains(reason_text(outcomes[0].reason), "robot failed"));
    CPPUNIT_ASSERT(refused("out of control"));

    // Plugged back in, 5 in to the side of where it stopped.
    const Pose2 replugged{drawn.x, drawn.y + 5, drawn.theta};
    sim = plug_in_sim(dir.path, by_id, dir.path / "sim2.log", replugged);
    truth = std::make_unique<SimTruth>(dir.path / "sim2.log");
    ok = run_until(5.0, [&] { return event("found", "link back"); });
    CPPUNIT_ASSERT_MESSAGE("link never back" + history(), ok);
    const double link_back = event("found", "link back")->t_s;
    ok = run_until(5.0, [&] { return event("resume", "rejoined"); });
    CPPUNIT_ASSERT_MESSAGE("never rejoined" + history(), ok);
    const AgentEvent* rejoined = event("resume", "rejoined: link back and found by a full scan");
    CPPUNIT_ASSERT(rejoined && rejoined->t_s >= link_back);
    const auto seen = tb.last_pose("r0");
    CPPUNIT_ASSERT_MESSAGE(std::to_string(seen->pose.y) + " vs " + std::to_string(replugged.y),
                           std::hypot(seen->pose.x - replugged.x, seen->pose.y - replugged.y) < 0.5);

    // It takes moves again, and this one arrives.
    const Point2 goal{30, 40};
    tb.submit({2, "r0", goal, 200.0, t});
    ok = run_until(12.0, [&] { return outcomes.size() >= 2; });
    CPPUNIT_ASSERT_MESSAGE("second move never ended" + history(), ok);
    CPPUNIT_ASSERT_EQUAL(2L, static_cast<long>(outcomes[1].id));
    CPPUNIT_ASSERT_MESSAGE(history(), outcomes[1].arrived);
    CPPUNIT_ASSERT_MESSAGE(std::to_string(drawn.x) + ", " + std::to_string(drawn.y),
                           std::hypot(drawn.x - goal.x, drawn.y - goal.y) < 0.5);
  }
};

CPPUNIT_TEST_SUITE_REGISTRATION(NodedTestbedTest);
