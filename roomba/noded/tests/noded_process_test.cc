// mint-noded as its own process: a virtual-time move through it equals the
// same move on the in-process driver (byte for byte the same run), CURVE
// on a TCP port serving only its allow-listed client, key files' modes,
// every drive command expiring (a silent agent, garbage from another socket
// or Hello probes from a live agent with a hung control loop renew nothing), a serial robot (mint-roomba-sim's pty) on the wall clock
// stopped when the agent falls silent, and clear errors for bad flags.
#include <cppunit/extensions/HelperMacros.h>

#include <atomic>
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
#include "roomba/noded/noded_protocol.hpp"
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
  CPPUNIT_TEST(unsafe_keys_are_refused);
  CPPUNIT_TEST(serial_robot_stops_when_the_agent_falls_silent);
  CPPUNIT_TEST(serial_robot_stops_when_the_control_loop_hangs);
  CPPUNIT_TEST(replugged_serial_device_is_reopened);
  CPPUNIT_TEST(restarted_noded_is_rejoined);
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
    // The secret half is the owner's alone.
    CPPUNIT_ASSERT(fs::status(dir.path / "noded.secret").permissions() ==
                   (fs::perms::owner_read | fs::perms::owner_write));
    // The agent's client identity, the only client this noded serves.
    const zmqlink::CurveKeyPair agent = zmqlink::generate_curve_keypair();
    zmqlink::write_curve_keypair(keys, "client", agent);
    // Off loopback: keys and an allow-list; port 0 ('*') picks a free one.
    Child noded({MINT_NODED_BIN, "--robot", "virtual", "--protocol", "oi", "--start", "20,20,0", "--bind",
                 "tcp://0.0.0.0:*", "--curve-keys", keys, "--allow-client-key", keys + "/client.public"},
                dir.path / "noded.log");
    const std::string bound = noded.line();
    CPPUNIT_ASSERT_MESSAGE(bound, bound.rfind("tcp://0.0.0.0:", 0) == 0);
    const std::string endpoint = "tcp://127.0.0.1:" + bound.substr(bound.rfind(':') + 1);
    NodedClientOptions options;
    options.server_public_z85 = zmqlink::read_curve_key(keys + "/noded.public");
    options.curve = agent;
    NodedClient client(endpoint, options);
    CPPUNIT_ASSERT(client.protocol() == Protocol::Oi);
    client.advance_to(0.5);
    CPPUNIT_ASSERT(client.state() == DriverState::Idle);
    // A client that knows the server's (public) key but is not on the list
    // gets no reply at all, and the noded logs it.
    NodedClientOptions stranger = options;
    stranger.timeout_ms = 300;
    stranger.curve = zmqlink::generate_curve_keypair();
    CPPUNIT_ASSERT_THROW(NodedClient(endpoint, stranger), std::runtime_error);
    client.advance_to(1.0);  // the agent still is served
    CPPUNIT_ASSERT(client.state() == DriverState::Idle);
    const std::string log = slurp(dir.path / "noded.log");
    CPPUNIT_ASSERT_MESSAGE(log,
                           log.find("refused a client from 127.0.0.1") != std::string::npos &&
                               log.find(stranger.curve->public_z85 + " is not on the allow-list") != std::string::npos);
    // Without the server's key the handshake never completes.
    NodedClientOptions plain;
    plain.timeout_ms = 300;
    CPPUNIT_ASSERT_THROW(NodedClient(endpoint, plain), std::runtime_error);
    NodedClientOptions wrong;
    wrong.timeout_ms = 300;
    wrong.server_public_z85 = zmqlink::generate_curve_keypair().public_z85;
    wrong.curve = agent;
    CPPUNIT_ASSERT_THROW(NodedClient(endpoint, wrong), std::runtime_error);
  }

  void unsafe_keys_are_refused() {
    TempDir dir;
    const std::string keys = dir.path.string();
    CPPUNIT_ASSERT_EQUAL(0, exit_code_of({MINT_NODED_BIN, "--gen-curve-keys", keys}, dir.path / "gen.log"));
    const std::vector<std::string> robot = {MINT_NODED_BIN, "--robot", "virtual", "--protocol",
                                            "sci",          "--start", "20,20,0"};
    const auto run = [&](std::vector<std::string> extra, const std::string& log) {
      std::vector<std::string> args = robot;
      args.insert(args.end(), extra.begin(), extra.end());
      return exit_code_of(args, dir.path / log);
    };
    // Off loopback with keys but no allow-list: anyone with the public key would be served.
    CPPUNIT_ASSERT_EQUAL(1, run({"--bind", "tcp://0.0.0.0:5599", "--curve-keys", keys}, "a.log"));
    CPPUNIT_ASSERT(slurp(dir.path / "a.log").find("without an allow-list") != std::string::npos);
    // A secret key others may read is refused, naming the file and its mode.
    fs::permissions(dir.path / "noded.secret", fs::perms::group_read | fs::perms::others_read, fs::perm_options::add);
    CPPUNIT_ASSERT_EQUAL(1, run({"--curve-keys", keys}, "b.log"));
    const std::string b = slurp(dir.path / "b.log");
    CPPUNIT_ASSERT_MESSAGE(
        b, b.find((dir.path / "noded.secret").string() + ": CURVE secret key file has mode 0644") != std::string::npos);
  }

  void serial_robot_stops_when_the_agent_falls_silent() {
    // Another socket sends garbage every 100 ms meanwhile: it renews nothing.
    silence_stops_the_robot(Noise::Garbage);
  }

  void serial_robot_stops_when_the_control_loop_hangs() {
    // The agent is alive (a second connection says Hello every 100 ms) but
    // its control loop sends nothing: the drive command's lease runs out.
    silence_stops_the_robot(Noise::HelloProbes);
  }

  // The robot's cable pulled (the pty closes) mid-move and plugged back in
  // as a new device behind the same udev-style symlink: the noded reports
  // the loss, reopens the path, stops the robot again and it takes steps.
  void replugged_serial_device_is_reopened() {
    TempDir dir;
    const fs::path by_id = dir.path / "usb-Roomba-if00";
    auto plug_in = [&](Child& sim) {
      const std::string pty = sim.line();
      CPPUNIT_ASSERT_MESSAGE(pty, pty.rfind("/dev/pts/", 0) == 0);
      fs::remove(dir.path / "next");
      fs::create_symlink(pty, dir.path / "next");
      fs::rename(dir.path / "next", by_id);  // atomically, as udev does
    };
    auto sim = std::make_unique<Child>(std::vector<std::string>{MINT_ROOMBA_SIM_BIN, "--protocol", "oi", "--ideal"},
                                       dir.path / "sim.log");
    plug_in(*sim);
    const std::string endpoint = "ipc://" + (dir.path / "noded.sock").string();
    Child noded({MINT_NODED_BIN, "--robot", by_id.string(), "--protocol", "oi", "--bind", endpoint},
                dir.path / "noded.log");
    CPPUNIT_ASSERT_EQUAL(endpoint, noded.line());
    NodedClient client(endpoint);
    CPPUNIT_ASSERT(wait_for(
        client, [&] { return client.state() == DriverState::Idle; }, 5));
    client.enqueue_translate(100, 100);
    CPPUNIT_ASSERT(wait_for(
        client, [&] { return client.pose().x > 0.3; }, 5));
    sim.reset();  // SIGKILL: the cable is pulled
    CPPUNIT_ASSERT(wait_for(
        client, [&] { return client.state() == DriverState::Failed; }, 3));
    std::vector<DriverEvent> events = client.drain_driver_events();
    CPPUNIT_ASSERT(!events.empty() && events.front().kind == DriverEvent::Kind::LinkLost);
    sim = std::make_unique<Child>(std::vector<std::string>{MINT_ROOMBA_SIM_BIN, "--protocol", "oi", "--ideal"},
                                  dir.path / "sim2.log");
    plug_in(*sim);
    CPPUNIT_ASSERT(wait_for(
        client, [&] { return client.state() == DriverState::Idle; }, 5));
    bool restored = false;
    for (const DriverEvent& e : client.drain_driver_events()) restored |= e.kind == DriverEvent::Kind::LinkRestored;
    CPPUNIT_ASSERT(restored);
    const double before = client.pose().x;
    client.enqueue_translate(2, 100);  // it rejoins: takes and drives a step
    CPPUNIT_ASSERT(wait_for(
        client, [&] { return client.pose().x > before + 0.3; }, 5));
  }

  // A wall-clock noded killed and started again on the same endpoint: the
  // agent's client reports the loss, asks again, and the robot rejoins.
  void restarted_noded_is_rejoined() {
    TempDir dir;
    Child sim({MINT_ROOMBA_SIM_BIN, "--protocol", "sci", "--ideal"}, dir.path / "sim.log");
    const std::string pty = sim.line();
    const std::string endpoint = "ipc://" + (dir.path / "noded.sock").string();
    const std::vector<std::string> args = {MINT_NODED_BIN, "--robot", pty, "--protocol", "sci", "--bind", endpoint};
    auto noded = std::make_unique<Child>(args, dir.path / "noded.log");
    CPPUNIT_ASSERT_EQUAL(endpoint, noded->line());
    NodedClientOptions options;
    options.timeout_ms = 1000;  // a loaded CI machine may take a few hundred ms to answer
    NodedClient client(endpoint, options);
    CPPUNIT_ASSERT(wait_for(
        client, [&] { return client.state() == DriverState::Idle; }, 5));
    noded.reset();  // SIGKILL
    client.refresh();
    CPPUNIT_ASSERT(client.lost() && client.state() == DriverState::Failed);
    std::vector<DriverEvent> events = client.drain_driver_events();
    CPPUNIT_ASSERT(events.size() == 1 && events[0].kind == DriverEvent::Kind::LinkLost);
    noded = std::make_unique<Child>(args, dir.path / "noded.log", true);
    CPPUNIT_ASSERT_EQUAL(endpoint, noded->line());
    CPPUNIT_ASSERT(wait_for(
        client, [&] { return client.state() == DriverState::Idle; }, 5));
    CPPUNIT_ASSERT(!client.lost());
    // The new noded may still be opening the pty when the first Hello comes,
    // so a loss and restoration may repeat; the link must end restored, with
    // losses and restorations alternating.
    events = client.drain_driver_events();
    CPPUNIT_ASSERT(!events.empty() && events.back().kind == DriverEvent::Kind::LinkRestored);
    for (std::size_t k = 0; k < events.size(); ++k)
      CPPUNIT_ASSERT(events[k].kind ==
                     (k % 2 == 0 ? DriverEvent::Kind::LinkRestored : DriverEvent::Kind::LinkLost));
  }

 private:
  enum class Noise { Garbage, HelloProbes };

  // A serial noded on mint-roomba-sim; the agent starts a 100 in move,
  // drives 1 s, then falls silent for 1.6 s while `noise` goes on. The
  // lease (0.6 s) and the sim's reply timeout (0.5 s) leave room for a
  // loaded CI machine that starves a process for a few hundred ms.
  void silence_stops_the_robot(Noise noise) {
    TempDir dir;
    Child sim({MINT_ROOMBA_SIM_BIN, "--protocol", "oi", "--ideal"}, dir.path / "sim.log");
    const std::string pty = sim.line();
    CPPUNIT_ASSERT_MESSAGE(pty, pty.rfind("/dev/pts/", 0) == 0);
    const std::string endpoint = "ipc://" + (dir.path / "noded.sock").string();
    Child noded({MINT_NODED_BIN, "--robot", pty, "--protocol", "oi", "--agent-timeout", "0.6", "--reply-timeout", "0.5",
                 "--bind", endpoint},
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
    for (int k = 0; k < 50; ++k) {       // 1 s of the control loop: it drives (ramped up to 100 mm/s)
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      client.refresh();
    }
    CPPUNIT_ASSERT_MESSAGE(client.failure_reason(), client.state() == DriverState::Moving);
    const double moved = client.pose().x;
    CPPUNIT_ASSERT(moved > 0.5);
    {
      std::atomic<bool> quiet{false};
      long answered = 0;
      std::thread noisy([&] { answered = make_noise(endpoint, noise, quiet); });
      std::this_thread::sleep_for(std::chrono::milliseconds(1600));  // the control loop falls silent
      quiet = true;
      noisy.join();
      CPPUNIT_ASSERT(answered >= 5);  // the noded answered the noise all along
    }
    client.refresh();
    CPPUNIT_ASSERT(client.state() == DriverState::Idle);
    CPPUNIT_ASSERT_EQUAL(size_t{0}, client.pending_steps());
    bool cancelled = false;
    for (const auto& e : client.drain_events()) cancelled |= e.kind == StepEvent::Kind::Cancelled;
    CPPUNIT_ASSERT(cancelled);
    // Reported to the agent as a watchdog stop, not as a failure.
    const std::vector<DriverEvent> driver_events = client.drain_driver_events();
    CPPUNIT_ASSERT_EQUAL(size_t{1}, driver_events.size());
    CPPUNIT_ASSERT(driver_events[0].kind == DriverEvent::Kind::WatchdogStop);
    CPPUNIT_ASSERT_MESSAGE(driver_events[0].detail, driver_events[0].detail.find("command lease expired") == 0);
    // Stopped after the lease (0.6 s) and a poll, long before the silence
    // ended (1.6 s at 100 mm/s = 6.3 in); the margin is for a loaded machine.
    const double stopped_at = client.pose().x;
    CPPUNIT_ASSERT_MESSAGE(std::to_string(stopped_at - moved), stopped_at - moved < 0.7 * 1.6 * 3.94);
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    client.refresh();
    CPPUNIT_ASSERT_DOUBLES_EQUAL(stopped_at, client.pose().x, 0.05);
    noded.signal(SIGTERM);
    CPPUNIT_ASSERT_EQUAL(0, noded.wait_exit());
    CPPUNIT_ASSERT(slurp(dir.path / "noded.log").find("agent silent") != std::string::npos);
  }

  // Refreshes every 20 ms until `done` or `seconds` passed.
  template <typename Done>
  static bool wait_for(NodedClient& client, Done done, double seconds) {
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::milliseconds(static_cast<int>(seconds * 1000));
    for (;;) {
      client.refresh();
      if (done()) return true;
      if (std::chrono::steady_clock::now() > give_up) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }

  // Until `quiet`: a request every 100 ms on its own connection; returns
  // how many were answered.
  static long make_noise(const std::string& endpoint, Noise noise, const std::atomic<bool>& quiet) {
    zmq::context_t context(1);
    zmqlink::Requester requester(context, endpoint, zmqlink::RequesterOptions{300, "", std::nullopt, 1 << 20});
    long answered = 0;
    for (std::uint64_t k = 1; !quiet; ++k) {
      std::string bytes = "\x0a\xffnot a request at all";
      if (noise == Noise::HelloProbes) {
        mint::v1::NodedRequest hello;
        hello.set_schema_version(noded::kSchemaVersion);
        hello.set_request_id(1000 + k);
        hello.mutable_hello();
        hello.SerializeToString(&bytes);
      }
      std::string problem;
      answered += requester.round_trip(bytes, problem).has_value();
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    return answered;
  }

 public:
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
    fails_with(2, {"--robot", "/dev/ttyUSB0", "--protocol", "sci", "--reply-timeout", "0"},
               "--reply-timeout must be in (0, 5] seconds");
    fails_with(2, {"--robot", "virtual", "--protocol", "sci", "--start", "20,20,0", "--reply-timeout", "0.5"},
               "--reply-timeout is for serial robots");
    fails_with(2, {"--robot", "virtual", "--protocol", "sci", "--start", "20,20,0", "--bind"}, "--bind needs a value");
    fails_with(1, {"--robot", "virtual", "--protocol", "sci", "--start", "20,20,0", "--bind", "tcp://0.0.0.0:5599"},
               "refusing to bind tcp://0.0.0.0:5599 without CURVE keys");
    fails_with(1, {"--robot", (dir.path / "no-such-tty").string(), "--protocol", "oi"}, "no-such-tty");
    fails_with(1, {"--robot", "virtual", "--protocol", "sci", "--start", "20,20,0", "--curve-keys", dir.path.string()},
               "noded.public");
  }
};

CPPUNIT_TEST_SUITE_REGISTRATION(NodedProcessTest);
