// mint-agent over ZeroMQ: an AgentServer in-process (own thread, ephemeral
// loopback port) around the kinematic testbed, and a RemoteAgent client.
#include <cppunit/extensions/HelperMacros.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <zmq.hpp>

#include "mobility-agent/agent_factory.hpp"
#include "mobility-agent/daemon/agent_protocol.hpp"
#include "mobility-agent/daemon/agent_server.hpp"
#include "mobility-agent/daemon/remote_agent.hpp"
#include "mobility-agent/kinematic_agent.hpp"

using namespace mint;
using namespace mint::agent;

namespace {

TestbedConfig two_robots() {
  TestbedConfig tb;
  tb.file = "in-memory.yaml";
  tb.pose_source = PoseSource::GroundTruth;
  RobotConfig r0;
  r0.id = "r0";
  r0.start = {20, 20, 0};
  RobotConfig r1;
  r1.id = "r1";
  r1.start = {100, 80, 1.0};
  tb.robots = {r0, r1};
  return tb;
}

// A mint-agent in a thread of the test: the agent make_agent() picks for the
// testbed, served on tcp://127.0.0.1:<ephemeral>.
class InProcessAgent {
 public:
  explicit InProcessAgent(const TestbedConfig& config, AgentServerOptions options = loopback())
      : config_(config),
        agent_(make_agent(config_)),
        service_(*agent_, config_, {},
                 [this](const std::string& line) {
                   log_count_++;
                   last_log_ = line;
                 }),
        server_(service_, std::move(options)) {
    thread_ = std::thread([this] { server_.serve(stop_); });
  }
  ~InProcessAgent() { stop(); }
  void stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }
  const std::string& endpoint() const { return server_.endpoint(); }
  int log_count() const { return log_count_; }

  static AgentServerOptions loopback() {
    AgentServerOptions o;
    o.endpoint = "tcp://127.0.0.1:*";
    return o;
  }

 private:
  TestbedConfig config_;
  std::unique_ptr<MobilityAgent> agent_;
  std::atomic<int> log_count_{0};
  std::string last_log_;  // written by the server thread only
  AgentService service_;
  AgentServer server_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

// Sends raw bytes as one frame and parses the reply.
mint::v1::AgentReply raw_round_trip(const std::string& endpoint, const std::string& bytes) {
  zmq::context_t ctx(1);
  zmq::socket_t s(ctx, zmq::socket_type::req);
  s.set(zmq::sockopt::linger, 0);
  s.set(zmq::sockopt::rcvtimeo, 2000);
  s.connect(endpoint);
  s.send(zmq::buffer(bytes), zmq::send_flags::none);
  zmq::message_t msg;
  CPPUNIT_ASSERT_MESSAGE("server answered", s.recv(msg, zmq::recv_flags::none).has_value());
  mint::v1::AgentReply reply;
  CPPUNIT_ASSERT(reply.ParseFromArray(msg.data(), static_cast<int>(msg.size())));
  return reply;
}

// Runs both robots to their targets in lockstep; returns every outcome.
std::vector<MoveOutcome> drive(MobilityAgent& agent, std::vector<PoseReport>& poses) {
  agent.submit({1, "r0", {70, 20}, 254.0, 0.0});
  agent.submit({2, "r1", {60, 40}, 300.0, 0.0});
  std::vector<MoveOutcome> outcomes;
  for (int k = 1; k <= 400 && agent.busy(); ++k) {
    const auto step = agent.advance_to(k * 0.05);
    outcomes.insert(outcomes.end(), step.outcomes.begin(), step.outcomes.end());
    poses.insert(poses.end(), step.poses.begin(), step.poses.end());
  }
  return outcomes;
}

// Milliseconds a call took before it threw std::runtime_error naming `endpoint`.
template <typename Call>
long ms_until_runtime_error(Call call, const std::string& endpoint) {
  const auto t0 = std::chrono::steady_clock::now();
  try {
    call();
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    CPPUNIT_ASSERT_MESSAGE("error names the endpoint: " + what, what.find(endpoint) != std::string::npos);
    return static_cast<long>(
        std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() - t0).count());
  }
  CPPUNIT_FAIL("expected std::runtime_error");
  return -1;
}

}  // namespace

class AgentDaemonTest : public CppUnit::TestFixture {
  CPPUNIT_TEST_SUITE(AgentDaemonTest);
  CPPUNIT_TEST(hello_describes_the_testbed);
  CPPUNIT_TEST(remote_moves_match_embedded);
  CPPUNIT_TEST(unknown_robot_is_an_invalid_argument);
  CPPUNIT_TEST(time_cannot_go_back);
  CPPUNIT_TEST(a_long_advance_goes_in_steps);
  CPPUNIT_TEST(operator_stop_over_the_wire);
  CPPUNIT_TEST(malformed_oversized_and_wrong_version_get_error_replies);
  CPPUNIT_TEST(absent_agent_fails_within_timeout);
  CPPUNIT_TEST(killed_agent_fails_within_timeout);
  CPPUNIT_TEST(non_loopback_bind_needs_curve_keys);
  CPPUNIT_TEST(curve_keys_on_both_ends);
  CPPUNIT_TEST_SUITE_END();

 public:
  void hello_describes_the_testbed() {
    InProcessAgent server(two_robots());
    RemoteAgent remote(server.endpoint());
    CPPUNIT_ASSERT(PoseOrigin::GroundTruth == remote.pose_source());
    CPPUNIT_ASSERT_EQUAL(std::string(wire::kServerVersion), remote.info().server_version);
    CPPUNIT_ASSERT_EQUAL(std::string("in-memory.yaml"), remote.info().testbed_file);
    CPPUNIT_ASSERT_EQUAL(size_t(2), remote.info().robots.size());
    CPPUNIT_ASSERT_EQUAL(std::string("r1"), remote.info().robots[1]);
    CPPUNIT_ASSERT(!remote.busy());
    const auto start = remote.last_pose("r1");
    CPPUNIT_ASSERT(start);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(100.0, start->pose.x, 1e-9);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(1.0, start->pose.theta, 1e-9);
    CPPUNIT_ASSERT(!remote.last_pose("nobody"));
  }

  // The view's stop button on a remote agent: both moves end with reason
  // "operator stop", new moves are refused naming it until resumed.
  void operator_stop_over_the_wire() {
    InProcessAgent server(two_robots());
    RemoteAgent remote(server.endpoint());
    remote.submit({1, "r0", {70, 20}, 254.0, 0.0});
    remote.submit({2, "r1", {60, 40}, 300.0, 0.0});
    remote.advance_to(0.5);
    CPPUNIT_ASSERT(!remote.operator_stopped());
    remote.operator_stop("test");
    CPPUNIT_ASSERT(remote.operator_stopped());
    const StepReport step = remote.advance_to(0.55);
    CPPUNIT_ASSERT_EQUAL(size_t(2), step.outcomes.size());
    for (const MoveOutcome& o : step.outcomes) {
      CPPUNIT_ASSERT(!o.arrived);
      CPPUNIT_ASSERT_EQUAL(kOperatorStopReason, reason_text(o.reason));
    }
    CPPUNIT_ASSERT(!remote.busy());
    try {
      remote.submit({3, "r0", {70, 20}, 254.0, 0.6});
      CPPUNIT_FAIL("a move was accepted during an operator stop");
    } catch (const std::invalid_argument& e) {
      CPPUNIT_ASSERT_MESSAGE(e.what(), std::string(e.what()).find(kOperatorStopReason) != std::string::npos);
    }
    remote.operator_resume("test");
    CPPUNIT_ASSERT(!remote.operator_stopped());
    remote.submit({4, "r0", {70, 20}, 254.0, 0.6});
    CPPUNIT_ASSERT(remote.busy());
  }

  void remote_moves_match_embedded() {
    KinematicAgent embedded(two_robots());
    std::vector<PoseReport> embedded_poses;
    const auto expected = drive(embedded, embedded_poses);
    CPPUNIT_ASSERT_EQUAL(size_t(2), expected.size());

    InProcessAgent server(two_robots());
    RemoteAgent remote(server.endpoint());
    std::vector<PoseReport> remote_poses;
    const auto got = drive(remote, remote_poses);
    CPPUNIT_ASSERT(!remote.busy());
    CPPUNIT_ASSERT_EQUAL(expected.size(), got.size());
    for (size_t i = 0; i < got.size(); ++i) {
      CPPUNIT_ASSERT_EQUAL(expected[i].id, got[i].id);
      CPPUNIT_ASSERT_EQUAL(expected[i].robot, got[i].robot);
      CPPUNIT_ASSERT(got[i].arrived);
      CPPUNIT_ASSERT_EQUAL(reason_text(expected[i].reason), reason_text(got[i].reason));
      CPPUNIT_ASSERT_DOUBLES_EQUAL(expected[i].t_s, got[i].t_s, 1e-12);
      CPPUNIT_ASSERT_DOUBLES_EQUAL(expected[i].final_pose.x, got[i].final_pose.x, 1e-12);
      CPPUNIT_ASSERT_DOUBLES_EQUAL(expected[i].final_pose.y, got[i].final_pose.y, 1e-12);
      CPPUNIT_ASSERT_DOUBLES_EQUAL(expected[i].final_pose.theta, got[i].final_pose.theta, 1e-12);
      CPPUNIT_ASSERT_DOUBLES_EQUAL(expected[i].path_in, got[i].path_in, 1e-12);
    }
    CPPUNIT_ASSERT_DOUBLES_EQUAL(60.0, got[1].final_pose.x, 0.5);  // r1 really went to (60, 40)
    CPPUNIT_ASSERT_DOUBLES_EQUAL(40.0, got[1].final_pose.y, 0.5);
    CPPUNIT_ASSERT_EQUAL(embedded_poses.size(), remote_poses.size());
    CPPUNIT_ASSERT(!remote_poses.empty());
    CPPUNIT_ASSERT_EQUAL(std::string(pose_origin_name(embedded_poses.back().source)),
                         std::string(pose_origin_name(remote_poses.back().source)));
    CPPUNIT_ASSERT_DOUBLES_EQUAL(embedded_poses.back().pose.x, remote_poses.back().pose.x, 1e-12);
  }

  void unknown_robot_is_an_invalid_argument() {
    InProcessAgent server(two_robots());
    RemoteAgent remote(server.endpoint());
    try {
      remote.submit({7, "ghost", {10, 10}, 200.0, 0.0});
      CPPUNIT_FAIL("expected std::invalid_argument");
    } catch (const std::invalid_argument& e) {
      CPPUNIT_ASSERT_MESSAGE(e.what(), std::string(e.what()).find("ghost") != std::string::npos);
    }
    CPPUNIT_ASSERT_EQUAL(1, server.log_count());
    CPPUNIT_ASSERT(!remote.busy());  // still serving, nothing queued
    remote.submit({8, "r0", {30, 20}, 200.0, 0.0});
    CPPUNIT_ASSERT(remote.busy());
  }

  void time_cannot_go_back() {
    InProcessAgent server(two_robots());
    RemoteAgent remote(server.endpoint());
    remote.advance_to(1.0);
    CPPUNIT_ASSERT_THROW(remote.advance_to(0.5), std::invalid_argument);
    CPPUNIT_ASSERT_NO_THROW(remote.advance_to(1.0));
  }

  void a_long_advance_goes_in_steps() {
    InProcessAgent server(two_robots());
    // On the wire, one request covers at most kMaxAdvancePerRequestS: a huge
    // one would keep the daemon cycling (and its reply growing) for ever.
    mint::v1::AgentRequest far;
    far.set_schema_version(wire::kSchemaVersion);
    far.mutable_advance()->set_t_s(1e300);
    auto reply = raw_round_trip(server.endpoint(), far.SerializeAsString());
    CPPUNIT_ASSERT_EQUAL(mint::v1::Error::INVALID_ARGUMENT, reply.error().code());
    CPPUNIT_ASSERT(reply.error().message().find("advance in steps") != std::string::npos);
    // The client does the steps: 1500 s is three requests, one report.
    RemoteAgent remote(server.endpoint());
    remote.submit({1, "r0", {70, 20}, 254.0, 0.0});
    const StepReport report = remote.advance_to(1500.0);
    CPPUNIT_ASSERT_EQUAL(std::size_t{1}, report.outcomes.size());
    CPPUNIT_ASSERT_NO_THROW(remote.advance_to(1500.05));
  }

  void malformed_oversized_and_wrong_version_get_error_replies() {
    InProcessAgent server(two_robots());
    auto reply = raw_round_trip(server.endpoint(), std::string("\xff\xff\xff\xff garbage", 12));
    CPPUNIT_ASSERT_EQUAL(mint::v1::Error::MALFORMED, reply.error().code());

    reply = raw_round_trip(server.endpoint(), std::string(100 * 1024, 'x'));
    CPPUNIT_ASSERT_EQUAL(mint::v1::Error::OVERSIZED, reply.error().code());

    mint::v1::AgentRequest wrong_version;
    wrong_version.set_schema_version(wire::kSchemaVersion + 1);
    wrong_version.mutable_busy();
    reply = raw_round_trip(server.endpoint(), wrong_version.SerializeAsString());
    CPPUNIT_ASSERT_EQUAL(mint::v1::Error::UNSUPPORTED_VERSION, reply.error().code());

    mint::v1::AgentRequest no_body;
    no_body.set_schema_version(wire::kSchemaVersion);
    reply = raw_round_trip(server.endpoint(), no_body.SerializeAsString());
    CPPUNIT_ASSERT_EQUAL(mint::v1::Error::MALFORMED, reply.error().code());

    mint::v1::AgentRequest nan_target;
    nan_target.set_schema_version(wire::kSchemaVersion);
    nan_target.mutable_submit()->set_robot("r0");
    nan_target.mutable_submit()->set_target_x_in(std::nan(""));
    nan_target.mutable_submit()->set_speed_mm_s(200);
    reply = raw_round_trip(server.endpoint(), nan_target.SerializeAsString());
    CPPUNIT_ASSERT_EQUAL(mint::v1::Error::INVALID_ARGUMENT, reply.error().code());

    CPPUNIT_ASSERT_EQUAL(5, server.log_count());  // one line per rejection
    RemoteAgent remote(server.endpoint());        // and it keeps serving
    CPPUNIT_ASSERT(!remote.busy());
  }

  void absent_agent_fails_within_timeout() {
    // A port that was just free: bind one, note it, close it.
    std::string endpoint;
    {
      zmq::context_t ctx(1);
      zmq::socket_t s(ctx, zmq::socket_type::rep);
      s.bind("tcp://127.0.0.1:*");
      endpoint = s.get(zmq::sockopt::last_endpoint);
    }
    RemoteAgentOptions options;
    options.timeout_ms = 200;
    const long ms = ms_until_runtime_error([&] { RemoteAgent remote(endpoint, options); }, endpoint);
    CPPUNIT_ASSERT(ms >= 150 && ms < 1500);
  }

  void killed_agent_fails_within_timeout() {
    auto server = std::make_unique<InProcessAgent>(two_robots());
    const std::string endpoint = server->endpoint();
    RemoteAgentOptions options;
    options.timeout_ms = 200;
    RemoteAgent remote(endpoint, options);
    remote.submit({1, "r0", {70, 20}, 254.0, 0.0});
    remote.advance_to(0.5);
    server.reset();  // the agent dies mid-move
    const long ms = ms_until_runtime_error([&] { remote.advance_to(1.0); }, endpoint);
    CPPUNIT_ASSERT(ms < 1500);
    // Every later call fails the same way (a fresh socket each time, no hang).
    ms_until_runtime_error([&] { (void)remote.busy(); }, endpoint);
  }

  void non_loopback_bind_needs_curve_keys() {
    AgentServerOptions options;
    options.endpoint = "tcp://0.0.0.0:*";
    try {
      InProcessAgent server(two_robots(), options);
      CPPUNIT_FAIL("bound a non-loopback address without CURVE keys");
    } catch (const std::runtime_error& e) {
      CPPUNIT_ASSERT_MESSAGE(e.what(), std::string(e.what()).find("CURVE") != std::string::npos);
    }
  }

  void curve_keys_on_both_ends() {
    AgentServerOptions options = InProcessAgent::loopback();
    options.curve = zmqlink::generate_curve_keypair();
    InProcessAgent server(two_robots(), options);
    RemoteAgentOptions client;
    client.server_public_z85 = options.curve->public_z85;
    RemoteAgent remote(server.endpoint(), client);
    CPPUNIT_ASSERT(PoseOrigin::GroundTruth == remote.pose_source());

    // Without the server's key the handshake never completes: a timeout.
    RemoteAgentOptions plain;
    plain.timeout_ms = 200;
    ms_until_runtime_error([&] { RemoteAgent r(server.endpoint(), plain); }, server.endpoint());
  }
};

CPPUNIT_TEST_SUITE_REGISTRATION(AgentDaemonTest);
