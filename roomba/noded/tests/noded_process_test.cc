// mint-noded as its own process: a virtual-time move through it equals the
// same move on the in-process driver (byte for byte the same run), CURVE
// on a TCP port, a serial robot (mint-roomba-sim's pty) on the wall clock
// stopped when the agent falls silent, and clear errors for bad flags.
#include <cppunit/extensions/HelperMacros.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "mint/zmq_link.hpp"
#include "roomba/lockstep.hpp"
#include "roomba/noded/noded_client.hpp"
#include "tests/support/child_process.hpp"

using namespace mint;
using namespace mint::roomba;
using mint::testsupport::Child;
using mint::testsupport::TempDir;
namespace fs = std::filesystem;

namespace {

int exit_code_of(const std::vector<std::string>& args, const fs::path& stderr_file) {
  Child c(args, stderr_file);
  return c.wait_exit();
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

}  // namespace

class NodedProcessTest : public CppUnit::TestFixture {
  CPPUNIT_TEST_SUITE(NodedProcessTest);
  CPPUNIT_TEST(virtual_move_through_the_process_equals_the_in_process_driver);
  CPPUNIT_TEST(curve_on_a_tcp_port);
  CPPUNIT_TEST(serial_robot_stops_when_the_agent_falls_silent);
  CPPUNIT_TEST(bad_flags_and_unsafe_binds_exit_with_clear_errors);
  CPPUNIT_TEST_SUITE_END();

 public:
  void virtual_move_through_the_process_equals_the_in_process_driver() {
    for (const char* protocol : {"sci", "oi"}) {
      TempDir dir;
      const std::string endpoint = "ipc://" + (dir.path / "noded.sock").string();
      Child noded({MINT_NODED_BIN, "--robot", "virtual", "--protocol", protocol, "--start", "30,40,90", "--seed", "5",
                   "--bind", endpoint},
                  dir.path / "noded.log");
      CPPUNIT_ASSERT_EQUAL(endpoint, noded.line());
      NodedClient client(endpoint);
      CPPUNIT_ASSERT(client.virtual_time());

      VirtualClock clock;
      VirtualRoombaConfig sim;
      sim.start = {30, 40, kPi / 2};
      sim.seed = 5;
      DriverConfig dcfg;
      dcfg.protocol = parse_protocol(protocol);
      dcfg.initial_pose = sim.start;
      VirtualRobotLink local(clock, sim, dcfg);

      for (RobotPort* port : {static_cast<RobotPort*>(&client), static_cast<RobotPort*>(&local.driver())}) {
        port->enqueue_translate(15, 200);
        port->enqueue_rotate(-kPi / 2, 100);
        port->enqueue_translate(-6, 100);
      }
      int completed = 0;
      for (int k = 1; k <= 600 && (k < 10 || local.driver().pending_steps() > 0); ++k) {
        client.advance_to(k * 0.05);
        local.advance_to(k * 0.05);
        for (const auto& e : local.driver().drain_events()) completed += e.kind == StepEvent::Kind::Completed;
        CPPUNIT_ASSERT(client.state() == local.driver().state());
      }
      CPPUNIT_ASSERT_EQUAL(3, completed);
      CPPUNIT_ASSERT_EQUAL(size_t{0}, client.pending_steps());
      const Pose2 truth = local.robot().true_pose(), remote_truth = *client.renderer_truth();
      CPPUNIT_ASSERT_EQUAL(truth.x, remote_truth.x);
      CPPUNIT_ASSERT_EQUAL(truth.y, remote_truth.y);
      CPPUNIT_ASSERT_EQUAL(truth.theta, remote_truth.theta);
      CPPUNIT_ASSERT_EQUAL(local.driver().pose().x, client.pose().x);
      CPPUNIT_ASSERT_EQUAL(local.driver().pose().y, client.pose().y);
      // ~15 in up, then ~6 in back along -x after the right turn.
      CPPUNIT_ASSERT_DOUBLES_EQUAL(24.0, truth.x, 1.0);
      CPPUNIT_ASSERT_DOUBLES_EQUAL(55.0, truth.y, 1.0);
      noded.signal(SIGTERM);
      CPPUNIT_ASSERT_EQUAL(0, noded.wait_exit());
    }
  }

  void curve_on_a_tcp_port() {
    TempDir dir;
    const std::string keys = dir.path.string();
    CPPUNIT_ASSERT_EQUAL(0, exit_code_of({MINT_NODED_BIN, "--gen-curve-keys", keys}, dir.path / "gen.log"));
    // A non-loopback address is allowed with keys; port 0 ('*') picks a free one.
    Child noded({MINT_NODED_BIN, "--robot", "virtual", "--protocol", "oi", "--start", "20,20,0", "--bind",
                 "tcp://0.0.0.0:*", "--curve-keys", keys},
                dir.path / "noded.log");
    const std::string bound = noded.line();
    CPPUNIT_ASSERT_MESSAGE(bound, bound.rfind("tcp://0.0.0.0:", 0) == 0);
    const std::string endpoint = "tcp://127.0.0.1:" + bound.substr(bound.rfind(':') + 1);
    NodedClientOptions options;
    options.server_public_z85 = zmqlink::read_curve_key(keys + "/noded.public");
    NodedClient client(endpoint, options);
    CPPUNIT_ASSERT(client.protocol() == Protocol::Oi);
    client.advance_to(0.5);
    CPPUNIT_ASSERT(client.state() == DriverState::Idle);
    // Without the server's key the handshake never completes.
    NodedClientOptions plain;
    plain.timeout_ms = 300;
    CPPUNIT_ASSERT_THROW(NodedClient(endpoint, plain), std::runtime_error);
    NodedClientOptions wrong;
    wrong.timeout_ms = 300;
    wrong.server_public_z85 = zmqlink::generate_curve_keypair().public_z85;
    CPPUNIT_ASSERT_THROW(NodedClient(endpoint, wrong), std::runtime_error);
  }

  void serial_robot_stops_when_the_agent_falls_silent() {
    TempDir dir;
    Child sim({MINT_ROOMBA_SIM_BIN, "--protocol", "oi", "--ideal"}, dir.path / "sim.log");
    const std::string pty = sim.line();
    CPPUNIT_ASSERT_MESSAGE(pty, pty.rfind("/dev/pts/", 0) == 0);
    const std::string endpoint = "ipc://" + (dir.path / "noded.sock").string();
    Child noded({MINT_NODED_BIN, "--robot", pty, "--protocol", "oi", "--agent-timeout", "0.3", "--bind", endpoint},
                dir.path / "noded.log");
    CPPUNIT_ASSERT_EQUAL(endpoint, noded.line());
    NodedClient client(endpoint);
    CPPUNIT_ASSERT(!client.virtual_time());
    CPPUNIT_ASSERT_EQUAL(pty, client.device());
    CPPUNIT_ASSERT_THROW(client.advance_to(1.0), std::invalid_argument);  // wall clock: no advancing
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    while (client.state() == DriverState::Starting && std::chrono::steady_clock::now() < give_up) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      client.refresh();
    }
    CPPUNIT_ASSERT(client.state() == DriverState::Idle);
    client.enqueue_translate(100, 100);  // 25 s of driving if nobody stopped it
    for (int k = 0; k < 50; ++k) {       // 1 s of heartbeats: it drives (ramped up to 100 mm/s)
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      client.refresh();
    }
    CPPUNIT_ASSERT(client.state() == DriverState::Moving);
    const double moved = client.pose().x;
    CPPUNIT_ASSERT(moved > 0.5);
    std::this_thread::sleep_for(std::chrono::milliseconds(800));  // the agent falls silent
    client.refresh();
    CPPUNIT_ASSERT(client.state() == DriverState::Idle);
    CPPUNIT_ASSERT_EQUAL(size_t{0}, client.pending_steps());
    bool cancelled = false;
    for (const auto& e : client.drain_events()) cancelled |= e.kind == StepEvent::Kind::Cancelled;
    CPPUNIT_ASSERT(cancelled);
    // Stopped after the timeout (0.3 s) and a poll, long before the silence
    // ended (0.8 s at 100 mm/s = 3.15 in); the margin is for a loaded machine.
    const double stopped_at = client.pose().x;
    CPPUNIT_ASSERT_MESSAGE(std::to_string(stopped_at - moved), stopped_at - moved < 0.7 * 3.94);
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    client.refresh();
    CPPUNIT_ASSERT_DOUBLES_EQUAL(stopped_at, client.pose().x, 0.05);
    noded.signal(SIGTERM);
    CPPUNIT_ASSERT_EQUAL(0, noded.wait_exit());
    CPPUNIT_ASSERT(slurp(dir.path / "noded.log").find("agent silent") != std::string::npos);
  }

  void bad_flags_and_unsafe_binds_exit_with_clear_errors() {
    TempDir dir;
    const fs::path log = dir.path / "err.log";
    const auto fails_with = [&](int code, const std::vector<std::string>& args, const std::string& message) {
      std::vector<std::string> argv{MINT_NODED_BIN};
      argv.insert(argv.end(), args.begin(), args.end());
      CPPUNIT_ASSERT_EQUAL_MESSAGE(args.empty() ? "" : args.back(), code, exit_code_of(argv, log));
      const std::string err = slurp(log);
      CPPUNIT_ASSERT_MESSAGE(err, err.find(message) != std::string::npos);
    };
    fails_with(0, {"--help"}, "");
    fails_with(2, {}, "--robot is required");
    fails_with(2, {"--robot", "virtual"}, "--protocol is required");
    fails_with(2, {"--robot", "virtual", "--protocol", "xyz"}, "--protocol must be sci or oi");
    fails_with(2, {"--robot", "virtual", "--protocol", "sci"}, "needs --start");
    fails_with(2, {"--robot", "virtual", "--protocol", "sci", "--start", "1,2"}, "--start needs X,Y,DEG");
    fails_with(2, {"--robot", "virtual", "--protocol", "sci", "--start", "1,2,x"}, "--start needs a number");
    fails_with(2, {"--robot", "virtual", "--protocol", "sci", "--start", "20,20,0", "--seed", "-3"}, "--seed");
    fails_with(2, {"--robot", "virtual", "--protocol", "sci", "--start", "20,20,0", "--bogus"},
               "unknown option '--bogus'");
    fails_with(2, {"--robot", "virtual", "--protocol", "sci", "--start", "20,20,0", "--max-speed", "900"},
               "--max-speed");
    fails_with(2, {"--robot", "/dev/ttyUSB0", "--protocol", "sci", "--oi-stream"}, "--oi-stream needs --protocol oi");
    fails_with(2, {"--robot", "virtual", "--protocol", "sci", "--start", "20,20,0", "--bind"}, "--bind needs a value");
    fails_with(1, {"--robot", "virtual", "--protocol", "sci", "--start", "20,20,0", "--bind", "tcp://0.0.0.0:5599"},
               "refusing to bind tcp://0.0.0.0:5599 without CURVE keys");
    fails_with(1, {"--robot", (dir.path / "no-such-tty").string(), "--protocol", "oi"}, "no-such-tty");
    fails_with(1, {"--robot", "virtual", "--protocol", "sci", "--start", "20,20,0", "--curve-keys", dir.path.string()},
               "noded.public");
  }
};

CPPUNIT_TEST_SUITE_REGISTRATION(NodedProcessTest);
