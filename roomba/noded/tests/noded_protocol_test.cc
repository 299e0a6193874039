// mint-noded's protocol without the process: wire conversions, the request
// handler (malformed, oversized, wrong-version and invalid requests get an
// error reply and a log line; the driver is left as it was), and NodedClient
// against a NodedService served on an ipc:// endpoint by a thread (round
// trips, refusals, and a noded that stops answering: Failed, naming it).
#include <cppunit/extensions/HelperMacros.h>

#include <unistd.h>

#include <atomic>
#include <cmath>
#include <limits>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "mint/zmq_link.hpp"
#include "roomba/noded/noded_client.hpp"
#include "roomba/noded/noded_protocol.hpp"
#include "roomba/noded/noded_service.hpp"

using namespace mint;
using namespace mint::roomba;
using mint::v1::Error;
using mint::v1::NodedReply;
using mint::v1::NodedRequest;

namespace {

std::unique_ptr<noded::NodedRobot> virtual_robot(Pose2 start = {30, 40, 0.0}, unsigned seed = 3,
                                                 VirtualRobotLink::Medium medium = VirtualRobotLink::Medium::Pty) {
  VirtualRoombaConfig sim;
  sim.start = start;
  sim.seed = seed;
  DriverConfig driver;
  driver.initial_pose = start;
  return noded::NodedRobot::open_virtual(sim, driver, medium);
}

struct Logged {
  std::mutex mutex;
  std::vector<std::string> lines;
  noded::NodedService::LogFn fn() {
    return [this](const std::string& l) {
      const std::lock_guard<std::mutex> lock(mutex);
      lines.push_back(l);
    };
  }
  size_t size() {
    const std::lock_guard<std::mutex> lock(mutex);
    return lines.size();
  }
  std::string last() {
    const std::lock_guard<std::mutex> lock(mutex);
    return lines.empty() ? "" : lines.back();
  }
};

NodedReply round_trip(noded::NodedService& service, NodedRequest request, bool stamp = true) {
  if (stamp) {
    request.set_schema_version(noded::kSchemaVersion);
    request.set_request_id(7);
  }
  std::string bytes;
  request.SerializeToString(&bytes);
  const std::string out = service.handle(bytes.data(), bytes.size());
  NodedReply reply;
  CPPUNIT_ASSERT(reply.ParseFromString(out));
  CPPUNIT_ASSERT_EQUAL(noded::kSchemaVersion, reply.schema_version());
  return reply;
}

NodedReply parse(const std::string& bytes) {
  NodedReply reply;
  CPPUNIT_ASSERT(reply.ParseFromString(bytes));
  return reply;
}

// A NodedService answering on an ipc:// endpoint from a thread, until told
// to stop answering (the socket stays bound: requests pile up unanswered).
class ServerThread {
 public:
  explicit ServerThread(noded::NodedService& service)
      : endpoint_("ipc:///tmp/mint-noded-test-" + std::to_string(getpid()) + "-" + std::to_string(counter_++)),
        replier_(endpoint_, std::nullopt, 64 * 1024, nullptr) {
    thread_ = std::thread([this, &service] {
      while (!stop_) {
        std::unique_lock<std::mutex> lock(serving_);
        if (!answering_) {
          lock.unlock();
          std::this_thread::sleep_for(std::chrono::milliseconds(5));
          continue;
        }
        replier_.serve_one(20, [&](const void* d, size_t n, bool) { return service.handle(d, n); });
      }
    });
  }
  ~ServerThread() {
    stop_ = true;
    thread_.join();
  }
  const std::string& endpoint() const { return endpoint_; }
  // Returns once no request is being served or waited for.
  void stop_answering() {
    answering_ = false;
    const std::lock_guard<std::mutex> wait_for_the_one_in_progress(serving_);
  }

 private:
  static inline int counter_ = 0;
  std::string endpoint_;
  zmqlink::ZmqReplier replier_;
  std::mutex serving_;
  std::atomic<bool> stop_{false}, answering_{true};
  std::thread thread_;
};

}  // namespace

class NodedProtocolTest : public CppUnit::TestFixture {
  CPPUNIT_TEST_SUITE(NodedProtocolTest);
  CPPUNIT_TEST(conversions_round_trip);
  CPPUNIT_TEST(service_answers_steps_commands_and_advances);
  CPPUNIT_TEST(memory_link_answers_byte_for_byte_like_the_pty);
  CPPUNIT_TEST(malformed_oversized_and_wrong_version_are_rejected_and_logged);
  CPPUNIT_TEST(invalid_requests_are_refused_and_the_driver_is_untouched);
  CPPUNIT_TEST(client_round_trip_matches_the_driver);
  CPPUNIT_TEST(client_turns_failed_when_the_noded_stops_answering);
  CPPUNIT_TEST(client_refuses_a_noded_that_never_answers);
  CPPUNIT_TEST_SUITE_END();

 public:
  void conversions_round_trip() {
    StepEvent e;
    e.id = 42;
    e.kind = StepEvent::Kind::Completed;
    e.t_s = 3.25;
    e.residual = -0.125;
    e.lateral_in = 0.5;
    e.pose = {1.5, -2.25, 0.75};
    e.reason = "done";
    mint::v1::NodedStepEvent wire;
    noded::to_proto(e, wire);
    std::string bytes;
    wire.SerializeToString(&bytes);
    mint::v1::NodedStepEvent back_wire;
    CPPUNIT_ASSERT(back_wire.ParseFromString(bytes));
    const StepEvent back = noded::from_proto(back_wire);
    CPPUNIT_ASSERT_EQUAL(42L, back.id);
    CPPUNIT_ASSERT(back.kind == StepEvent::Kind::Completed);
    CPPUNIT_ASSERT_EQUAL(3.25, back.t_s);
    CPPUNIT_ASSERT_EQUAL(-0.125, back.residual);
    CPPUNIT_ASSERT_EQUAL(0.5, back.lateral_in);
    CPPUNIT_ASSERT_EQUAL(-2.25, back.pose.y);
    CPPUNIT_ASSERT_EQUAL(std::string("done"), back.reason);
    for (DriverState s :
         {DriverState::Starting, DriverState::Idle, DriverState::Moving, DriverState::Paused, DriverState::Failed})
      CPPUNIT_ASSERT(noded::from_proto(noded::to_proto(s)) == s);
    CPPUNIT_ASSERT_THROW(noded::from_proto(mint::v1::NodedDriverStatus::STATE_UNSPECIFIED), std::invalid_argument);
    back_wire.set_kind(static_cast<mint::v1::NodedStepEvent::Kind>(99));
    CPPUNIT_ASSERT_THROW(noded::from_proto(back_wire), std::invalid_argument);
  }

  void service_answers_steps_commands_and_advances() {
    auto robot = virtual_robot();
    Logged log;
    noded::NodedService service(*robot, {}, log.fn());
    NodedRequest hello;
    hello.mutable_hello();
    NodedReply r = round_trip(service, hello);
    CPPUNIT_ASSERT_EQUAL(uint64_t{7}, r.request_id());
    CPPUNIT_ASSERT(r.hello().virtual_time());
    CPPUNIT_ASSERT_EQUAL(std::string("SCI"), r.hello().protocol());
    CPPUNIT_ASSERT(r.hello().device().rfind("/dev/pts/", 0) == 0);
    CPPUNIT_ASSERT_EQUAL(mint::v1::NodedDriverStatus::STARTING, r.status().state());
    CPPUNIT_ASSERT_DOUBLES_EQUAL(30.0, r.renderer_truth().true_pose().x_in(), 1e-12);

    NodedRequest step;
    step.mutable_translate()->set_amount(10);
    step.mutable_translate()->set_speed_mm_s(150);
    r = round_trip(service, step);
    CPPUNIT_ASSERT(!r.has_error());
    CPPUNIT_ASSERT_EQUAL(int64_t{1}, r.step_id());
    CPPUNIT_ASSERT_EQUAL(1u, r.status().pending_steps());

    NodedRequest limit;
    limit.mutable_set_speed_limit()->set_mm_s(80);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(80.0, round_trip(service, limit).status().speed_limit_mm_s(), 1e-12);
    limit.mutable_set_speed_limit()->set_mm_s(500);
    round_trip(service, limit);

    NodedRequest advance;
    bool started = false, completed = false;
    for (int k = 1; k <= 200 && !completed; ++k) {
      advance.mutable_advance()->set_t_s(k * 0.05);
      r = round_trip(service, advance);
      CPPUNIT_ASSERT(!r.has_error());
      CPPUNIT_ASSERT_DOUBLES_EQUAL(k * 0.05, r.status().t_s(), 1e-9);
      for (const auto& e : r.status().events()) {
        started |= e.kind() == mint::v1::NodedStepEvent::STARTED;
        completed |= e.kind() == mint::v1::NodedStepEvent::COMPLETED;
      }
    }
    CPPUNIT_ASSERT(started && completed);
    CPPUNIT_ASSERT_EQUAL(mint::v1::NodedDriverStatus::IDLE, r.status().state());
    // The odometry and the truth are reported apart; the robot drove ~10 in.
    CPPUNIT_ASSERT_DOUBLES_EQUAL(40.0, r.status().odometry().x_in(), 0.2);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(40.0, r.renderer_truth().true_pose().x_in(), 1.0);
    CPPUNIT_ASSERT(r.status().odometry().x_in() != r.renderer_truth().true_pose().x_in());

    NodedRequest reset;
    reset.mutable_reset_pose()->set_x_in(50);
    reset.mutable_reset_pose()->set_y_in(41);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(50.0, round_trip(service, reset).status().odometry().x_in(), 1e-12);

    NodedRequest pause;
    pause.mutable_command()->set_kind(mint::v1::NodedCommandRequest::PAUSE);
    CPPUNIT_ASSERT_EQUAL(mint::v1::NodedDriverStatus::PAUSED, round_trip(service, pause).status().state());
    pause.mutable_command()->set_kind(mint::v1::NodedCommandRequest::RESUME);
    CPPUNIT_ASSERT_EQUAL(mint::v1::NodedDriverStatus::IDLE, round_trip(service, pause).status().state());
    CPPUNIT_ASSERT_EQUAL(size_t{0}, log.size());  // nothing was rejected
  }

  // The fuzz harness serves over the in-process link (no pty per input):
  // the same requests must get the same replies as over mint-noded's pty,
  // but for the device the Hello names.
  void memory_link_answers_byte_for_byte_like_the_pty() {
    auto pty_robot = virtual_robot();
    auto memory_robot = virtual_robot({30, 40, 0.0}, 3, VirtualRobotLink::Medium::Memory);
    Logged pty_log, memory_log;
    noded::NodedService pty(*pty_robot, {}, pty_log.fn());
    noded::NodedService memory(*memory_robot, {}, memory_log.fn());
    std::vector<NodedRequest> requests(12);
    requests[0].mutable_hello();
    requests[1].mutable_translate()->set_amount(20);
    requests[1].mutable_translate()->set_speed_mm_s(200);
    requests[2].mutable_rotate()->set_amount(1.5);
    requests[2].mutable_rotate()->set_speed_mm_s(100);
    requests[3].mutable_advance()->set_t_s(0.05);
    requests[4].mutable_advance()->set_t_s(3.3);
    requests[5].mutable_command()->set_kind(mint::v1::NodedCommandRequest::PAUSE);
    requests[6].mutable_advance()->set_t_s(4.0);
    requests[7].mutable_command()->set_kind(mint::v1::NodedCommandRequest::RESUME);
    requests[8].mutable_advance()->set_t_s(30.0);
    requests[9].mutable_translate()->set_amount(-5);
    requests[9].mutable_translate()->set_speed_mm_s(9999);  // refused: out of range
    requests[10].mutable_advance()->set_t_s(100.0);          // refused: beyond max_advance_s
    requests[11].mutable_status();
    for (size_t i = 0; i < requests.size(); ++i) {
      NodedReply a = round_trip(pty, requests[i]);
      NodedReply b = round_trip(memory, requests[i]);
      if (i == 0) {
        CPPUNIT_ASSERT_EQUAL(std::string("(in-process link)"), b.hello().device());
        a.mutable_hello()->clear_device();
        b.mutable_hello()->clear_device();
      }
      CPPUNIT_ASSERT_EQUAL_MESSAGE("reply " + std::to_string(i), a.DebugString(), b.DebugString());
    }
    CPPUNIT_ASSERT_EQUAL(size_t{2}, memory_log.size());
    CPPUNIT_ASSERT(pty_log.lines == memory_log.lines);
  }

  void malformed_oversized_and_wrong_version_are_rejected_and_logged() {
    auto robot = virtual_robot();
    Logged log;
    noded::NodedServiceOptions options;
    options.max_request_bytes = 256;
    noded::NodedService service(*robot, options, log.fn());

    const std::string garbage = "\xff\xff\xff\xff not a protobuf";
    NodedReply r = parse(service.handle(garbage.data(), garbage.size()));
    CPPUNIT_ASSERT_EQUAL(Error::MALFORMED, r.error().code());
    CPPUNIT_ASSERT(!r.has_status());
    CPPUNIT_ASSERT_EQUAL(size_t{1}, log.size());
    CPPUNIT_ASSERT(log.last().find("NodedRequest") != std::string::npos);

    const std::string big(257, '\0');
    r = parse(service.handle(big.data(), big.size()));
    CPPUNIT_ASSERT_EQUAL(Error::OVERSIZED, r.error().code());
    CPPUNIT_ASSERT_EQUAL(size_t{2}, log.size());
    CPPUNIT_ASSERT(log.last().find("257 bytes") != std::string::npos);

    NodedRequest old;
    old.set_schema_version(99);
    old.mutable_status();
    r = round_trip(service, old, false);
    CPPUNIT_ASSERT_EQUAL(Error::UNSUPPORTED_VERSION, r.error().code());
    old.set_schema_version(0);  // unset
    CPPUNIT_ASSERT_EQUAL(Error::UNSUPPORTED_VERSION, round_trip(service, old, false).error().code());
    CPPUNIT_ASSERT_EQUAL(size_t{4}, log.size());

    NodedRequest empty;  // right version, no body
    r = round_trip(service, empty);
    CPPUNIT_ASSERT_EQUAL(Error::MALFORMED, r.error().code());
    CPPUNIT_ASSERT_EQUAL(size_t{5}, log.size());

    // Still serving normally afterwards.
    NodedRequest status;
    status.mutable_status();
    r = round_trip(service, status);
    CPPUNIT_ASSERT(!r.has_error());
    CPPUNIT_ASSERT(r.has_status());
    CPPUNIT_ASSERT_EQUAL(size_t{5}, log.size());
  }

  void invalid_requests_are_refused_and_the_driver_is_untouched() {
    auto robot = virtual_robot();
    Logged log;
    noded::NodedService service(*robot, {}, log.fn());
    const double nan = std::numeric_limits<double>::quiet_NaN();
    std::vector<NodedRequest> bad(6);
    bad[0].mutable_translate()->set_amount(nan);
    bad[0].mutable_translate()->set_speed_mm_s(100);
    bad[1].mutable_rotate()->set_amount(1);
    bad[1].mutable_rotate()->set_speed_mm_s(900);  // the driver's own refusal
    bad[2].mutable_reset_pose()->set_theta_rad(std::numeric_limits<double>::infinity());
    bad[3].mutable_set_speed_limit()->set_mm_s(-1);
    bad[4].mutable_command()->set_kind(static_cast<mint::v1::NodedCommandRequest::Kind>(17));
    bad[5].mutable_advance()->set_t_s(1000);  // beyond max_advance_s
    for (size_t i = 0; i < bad.size(); ++i) {
      const NodedReply r = round_trip(service, bad[i]);
      CPPUNIT_ASSERT_EQUAL_MESSAGE(std::to_string(i), Error::INVALID_ARGUMENT, r.error().code());
      CPPUNIT_ASSERT_EQUAL(uint64_t{7}, r.request_id());
      CPPUNIT_ASSERT(!r.has_status());
      CPPUNIT_ASSERT_EQUAL(i + 1, log.size());
    }
    CPPUNIT_ASSERT_EQUAL(size_t{0}, robot->driver().pending_steps());
    CPPUNIT_ASSERT_DOUBLES_EQUAL(30.0, robot->driver().pose().x, 1e-12);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(0.0, robot->now(), 1e-12);

    NodedRequest advance;
    advance.mutable_advance()->set_t_s(1.0);
    round_trip(service, advance);
    advance.mutable_advance()->set_t_s(0.5);  // back in time
    const NodedReply r = round_trip(service, advance);
    CPPUNIT_ASSERT_EQUAL(Error::INVALID_ARGUMENT, r.error().code());
    CPPUNIT_ASSERT(r.error().message().find("back in time") != std::string::npos);
  }

  void client_round_trip_matches_the_driver() {
    // The same mission once through NodedClient and once on the driver in
    // process: same seeds, same calls at the same virtual times.
    auto robot = virtual_robot({20, 30, 0.5}, 11);
    Logged refusals;  // the speed-0 step below is refused and logged
    noded::NodedService service(*robot, {}, refusals.fn());
    ServerThread server(service);
    NodedClient client(server.endpoint());
    CPPUNIT_ASSERT(client.virtual_time());
    CPPUNIT_ASSERT(client.protocol() == Protocol::Sci);
    CPPUNIT_ASSERT(client.state() == DriverState::Starting);

    VirtualClock clock;
    VirtualRoombaConfig sim;
    sim.start = {20, 30, 0.5};
    sim.seed = 11;
    DriverConfig dcfg;
    dcfg.initial_pose = sim.start;
    VirtualRobotLink local(clock, sim, dcfg);

    for (RobotPort* port : {static_cast<RobotPort*>(&client), static_cast<RobotPort*>(&local.driver())}) {
      CPPUNIT_ASSERT_EQUAL(StepId{1}, port->enqueue_rotate(0.6, 120));
      CPPUNIT_ASSERT_EQUAL(StepId{2}, port->enqueue_translate(12, 200));
      CPPUNIT_ASSERT_EQUAL(size_t{2}, port->pending_steps());
      CPPUNIT_ASSERT_THROW(port->enqueue_translate(5, 0), std::invalid_argument);
    }
    int completed = 0;
    for (int k = 1; k <= 400 && (k < 10 || local.driver().pending_steps() > 0); ++k) {
      const double t = k * 0.05;
      client.advance_to(t);
      local.advance_to(t);
      if (k == 30) {  // a camera fix mid-move and a speed cap, on both
        client.reset_pose({25, 34, 0.9});
        local.driver().reset_pose({25, 34, 0.9});
        client.set_speed_limit(150);
        local.driver().set_speed_limit(150);
      }
      const auto remote_events = client.drain_events();
      const auto local_events = local.driver().drain_events();
      CPPUNIT_ASSERT_EQUAL(local_events.size(), remote_events.size());
      for (size_t i = 0; i < local_events.size(); ++i) {
        CPPUNIT_ASSERT(local_events[i].kind == remote_events[i].kind);
        CPPUNIT_ASSERT_EQUAL(local_events[i].residual, remote_events[i].residual);
        completed += local_events[i].kind == StepEvent::Kind::Completed;
      }
      CPPUNIT_ASSERT(client.state() == local.driver().state());
      CPPUNIT_ASSERT_EQUAL(local.driver().pending_steps(), client.pending_steps());
      CPPUNIT_ASSERT_EQUAL(local.driver().pose().x, client.pose().x);
      CPPUNIT_ASSERT_EQUAL(local.driver().pose().theta, client.pose().theta);
      CPPUNIT_ASSERT_EQUAL(local.driver().speed_limit(), client.speed_limit());
      CPPUNIT_ASSERT_EQUAL(local.robot().true_pose().y, client.renderer_truth()->y);
    }
    CPPUNIT_ASSERT_EQUAL(2, completed);
    CPPUNIT_ASSERT_EQUAL(size_t{1}, refusals.size());
    CPPUNIT_ASSERT(refusals.last().find("speed") != std::string::npos);
    CPPUNIT_ASSERT(client.state() == DriverState::Idle);
  }

  void client_turns_failed_when_the_noded_stops_answering() {
    auto robot = virtual_robot();
    noded::NodedService service(*robot);
    ServerThread server(service);
    NodedClientOptions options;
    options.timeout_ms = 200;
    NodedClient client(server.endpoint(), options);
    client.enqueue_translate(20, 200);
    client.advance_to(1.0);
    CPPUNIT_ASSERT(client.state() == DriverState::Moving);
    server.stop_answering();
    const auto t0 = std::chrono::steady_clock::now();
    client.advance_to(1.05);
    const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    CPPUNIT_ASSERT(waited >= 0.19 && waited < 2.0);
    CPPUNIT_ASSERT(client.state() == DriverState::Failed);
    CPPUNIT_ASSERT(client.lost());
    const std::string reason = client.failure_reason();
    CPPUNIT_ASSERT_MESSAGE(reason, reason.find("driver process " + server.endpoint() + " not answering") == 0);
    CPPUNIT_ASSERT_EQUAL(size_t{0}, client.pending_steps());
    // Lost for good: no more round trips, no waiting.
    const auto t1 = std::chrono::steady_clock::now();
    CPPUNIT_ASSERT_EQUAL(StepId{0}, client.enqueue_translate(5, 100));
    client.cancel_all();
    client.advance_to(1.1);
    CPPUNIT_ASSERT(std::chrono::steady_clock::now() - t1 < std::chrono::milliseconds(50));
    CPPUNIT_ASSERT_EQUAL(reason, client.failure_reason());
  }

  void client_refuses_a_noded_that_never_answers() {
    auto robot = virtual_robot();
    noded::NodedService service(*robot);
    ServerThread server(service);
    server.stop_answering();
    NodedClientOptions options;
    options.timeout_ms = 100;
    try {
      NodedClient client(server.endpoint(), options);
      CPPUNIT_FAIL("a silent noded was accepted");
    } catch (const std::runtime_error& e) {
      CPPUNIT_ASSERT_MESSAGE(e.what(), std::string(e.what()).find("not answering") != std::string::npos);
    }
  }
};

CPPUNIT_TEST_SUITE_REGISTRATION(NodedProtocolTest);
