// Camera server: loopback round trip (features good enough for a pose),
// malformed / oversized / wrong-version / inconsistent requests get error
// replies (never a crash), a dead server's cameras come back missing while
// the others are served, CURVE is enforced off loopback.
#include <cppunit/extensions/HelperMacros.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <future>
#include <thread>

#include "tracker/pose_fit.hpp"
#include "tracker/server/camera_service.hpp"
#include "tracker/server/zmq_transport.hpp"
#include "tracker/virtual_camera.hpp"

using namespace mint;
using namespace mint::tracker::server;
using mint::v1::Error;

namespace {

const Pose2 kRobotPose{40.0, 30.0, 0.6};

// One virtual camera over a small arena with one robot; clean renders so the
// test is about the server, not the tracker's robustness.
struct World {
  tracker::Scene scene{80, 60, {}, 3};
  std::shared_ptr<tracker::VirtualCamera> camera;
  tracker::CameraModel model;
  tracker::TagLibrary tags;

  static tracker::CameraPose pose() {
    tracker::CameraPose p;
    p.center_in = {40, 30};
    p.px_per_in = 8.89;
    return p;
  }
  explicit World(const std::string& id = "cam0") : model(id, {640, 480}, tracker::homography_from_pose(pose())) {
    scene.add_robot("r0", tracker::load_tag_image("builtin:0"), 8.0, 0, kRobotPose);
    tracker::VirtualCameraConfig cfg;
    cfg.id = id;
    cfg.image_to_arena = model.image_to_arena_homography();
    cfg.render = tracker::clean_render_options();
    camera = std::make_shared<tracker::VirtualCamera>(cfg, scene, 11);
    tags = tracker::TagLibrary({"builtin:0", "builtin:1"}, 8.0,
                               tracker::training_for(8.89, tracker::MatchOptions{}.sift.roi_scale));
  }
  CameraService service(std::vector<std::string>* log = nullptr, ServiceOptions options = {}) {
    LogFn fn = [log](const std::string& line) {
      if (log) log->push_back(line);
    };
    return CameraService({{model, camera}}, tags, options, fn, &scene);
  }
  cv::Rect robot_roi() const { return model.roi_for_disc({kRobotPose.x, kRobotPose.y}, 8.0); }
};

mint::v1::CameraRequest track_request(const std::string& camera, cv::Rect r,
                                      std::vector<std::string> tags = {"builtin:0"}) {
  mint::v1::CameraRequest req;
  req.set_schema_version(kSchemaVersion);
  req.set_request_id(42);
  auto* t = req.mutable_track();
  t->set_frame_id(7);
  t->set_frame_time_s(1.5);
  auto* roi = t->add_rois();
  roi->set_roi_id(3);
  roi->set_camera_id(camera);
  roi->set_x(r.x);
  roi->set_y(r.y);
  roi->set_width(r.width);
  roi->set_height(r.height);
  for (const auto& tag : tags) roi->add_tag_ids(tag);
  return req;
}

mint::v1::CameraReply parse(const std::string& bytes) {
  mint::v1::CameraReply reply;
  CPPUNIT_ASSERT(reply.ParseFromString(bytes));
  return reply;
}

// Pose of the tag from served pairs, through the camera model.
tracker::PoseFit fit_from(const tracker::CameraModel& model, const std::vector<tracker::TagMatches>& matches) {
  std::vector<cv::Point2f> tag_pts, img;
  for (const auto& m : matches)
    for (const auto& p : m.pairs) {
      tag_pts.push_back(p.tag_in);
      img.push_back(p.image_px);
    }
  return tracker::fit_tag_pose(tag_pts, model.image_to_arena(img));
}

struct ServerThread {
  ZmqCameraServer server;
  std::atomic<bool> stop{false};
  std::thread thread;
  ServerThread(CameraService& service, ServerTransportOptions options) : server(service, std::move(options)) {
    thread = std::thread([this] { server.serve(stop); });
  }
  ~ServerThread() {
    stop = true;
    thread.join();
  }
};

}  // namespace

class CameraServerTest : public CppUnit::TestFixture {
  CPPUNIT_TEST_SUITE(CameraServerTest);
  CPPUNIT_TEST(service_matches_features_of_the_requested_tag);
  CPPUNIT_TEST(malformed_bytes_get_an_error_reply);
  CPPUNIT_TEST(oversized_request_gets_an_error_reply);
  CPPUNIT_TEST(unknown_version_and_empty_body_are_rejected);
  CPPUNIT_TEST(bad_rois_get_per_roi_errors);
  CPPUNIT_TEST(camera_gone_is_a_camera_failure);
  CPPUNIT_TEST(a_frozen_camera_is_refused_and_an_unplugged_one_retried);
  CPPUNIT_TEST(loopback_round_trip_through_the_pool);
  CPPUNIT_TEST(describe_carries_the_lens);
  CPPUNIT_TEST(raw_garbage_over_zeromq_then_still_serving);
  CPPUNIT_TEST(dead_server_is_reported_and_others_still_served);
  CPPUNIT_TEST(non_loopback_bind_requires_curve);
  CPPUNIT_TEST(curve_round_trip);
  CPPUNIT_TEST(virtual_scene_moves_the_rendered_robot);
  CPPUNIT_TEST(bad_virtual_scene_and_feature_count_are_rejected);
  CPPUNIT_TEST(virtual_scene_travels_through_the_pool);
  CPPUNIT_TEST(a_full_scan_gets_the_longer_deadline);
  CPPUNIT_TEST_SUITE_END();

  std::unique_ptr<World> world_;

 public:
  void setUp() override { world_ = std::make_unique<World>(); }
  void tearDown() override { world_.reset(); }

  void service_matches_features_of_the_requested_tag() {
    auto service = world_->service();
    const auto reply = service.handle(track_request("cam0", world_->robot_roi()));
    CPPUNIT_ASSERT(!reply.has_error() || reply.error().code() == Error::OK);
    CPPUNIT_ASSERT_EQUAL(uint64_t(42), reply.request_id());
    CPPUNIT_ASSERT_EQUAL(uint64_t(7), reply.track().frame_id());
    CPPUNIT_ASSERT_EQUAL(1, reply.track().results_size());
    const auto& r = reply.track().results(0);
    CPPUNIT_ASSERT_EQUAL(uint32_t(3), r.roi_id());
    CPPUNIT_ASSERT_EQUAL(Error::OK, r.error().code());
    CPPUNIT_ASSERT_EQUAL(1, r.matches_size());
    CPPUNIT_ASSERT_EQUAL(std::string("builtin:0"), r.matches(0).tag_id());
    CPPUNIT_ASSERT(r.matches(0).pairs_size() >= 15);
    // Image points lie inside the ROI.
    const cv::Rect roi = world_->robot_roi();
    for (const auto& p : r.matches(0).pairs())
      CPPUNIT_ASSERT(p.image_x() >= roi.x - 1 && p.image_x() <= roi.br().x && p.image_y() >= roi.y - 1 &&
                     p.image_y() <= roi.br().y);
  }

  void malformed_bytes_get_an_error_reply() {
    std::vector<std::string> log;
    auto service = world_->service(&log);
    const std::string garbage = "\xff\xff\xff\xff this is not protobuf";
    const auto reply = parse(service.handle(garbage.data(), garbage.size()));
    CPPUNIT_ASSERT_EQUAL(Error::MALFORMED, reply.error().code());
    CPPUNIT_ASSERT_EQUAL(kSchemaVersion, reply.schema_version());
    CPPUNIT_ASSERT_EQUAL(size_t(1), log.size());
    CPPUNIT_ASSERT(log[0].find("not a mint.v1.CameraRequest") != std::string::npos);
  }

  void oversized_request_gets_an_error_reply() {
    std::vector<std::string> log;
    ServiceOptions opts;
    opts.max_request_bytes = 1024;
    auto service = world_->service(&log, opts);
    const std::string big(4096, 'x');
    const auto reply = parse(service.handle(big.data(), big.size()));
    CPPUNIT_ASSERT_EQUAL(Error::OVERSIZED, reply.error().code());
    CPPUNIT_ASSERT(reply.error().message().find("4096") != std::string::npos);
    // Too many ROIs in a request of acceptable size.
    auto req = track_request("cam0", world_->robot_roi());
    for (int i = 0; i < 70; ++i) *req.mutable_track()->add_rois() = req.track().rois(0);
    CPPUNIT_ASSERT_EQUAL(Error::OVERSIZED, world_->service().handle(req).error().code());
    CPPUNIT_ASSERT_EQUAL(size_t(1), log.size());
  }

  void unknown_version_and_empty_body_are_rejected() {
    auto service = world_->service();
    auto req = track_request("cam0", world_->robot_roi());
    req.set_schema_version(99);
    auto reply = service.handle(req);
    CPPUNIT_ASSERT_EQUAL(Error::UNSUPPORTED_VERSION, reply.error().code());
    CPPUNIT_ASSERT(!reply.has_track());
    req.set_schema_version(0);
    CPPUNIT_ASSERT_EQUAL(Error::UNSUPPORTED_VERSION, service.handle(req).error().code());
    mint::v1::CameraRequest empty;
    empty.set_schema_version(kSchemaVersion);
    CPPUNIT_ASSERT_EQUAL(Error::INVALID_ARGUMENT, service.handle(empty).error().code());
  }

  void bad_rois_get_per_roi_errors() {
    std::vector<std::string> log;
    auto service = world_->service(&log);
    auto req = track_request("nocam", {10, 10, 50, 50});
    auto add = [&](const std::string& cam, cv::Rect r, const std::string& tag) {
      auto* roi = req.mutable_track()->add_rois();
      roi->set_roi_id(req.track().rois_size());
      roi->set_camera_id(cam);
      roi->set_x(r.x), roi->set_y(r.y), roi->set_width(r.width), roi->set_height(r.height);
      roi->add_tag_ids(tag);
    };
    add("cam0", {700, 10, 50, 50}, "builtin:0");                 // outside the frame
    add("cam0", {10, 10, -5, 50}, "builtin:0");                  // negative size
    add("cam0", {2147483600, 10, 2147483000, 50}, "builtin:0");  // would overflow int
    add("cam0", {10, 10, 50, 50}, "no-such-tag");
    add("cam0", world_->robot_roi(), "builtin:0");  // the good one
    const auto reply = service.handle(req);
    const auto& res = reply.track().results();
    CPPUNIT_ASSERT_EQUAL(6, res.size());
    CPPUNIT_ASSERT_EQUAL(Error::UNKNOWN_CAMERA, res[0].error().code());
    CPPUNIT_ASSERT_EQUAL(Error::INVALID_ARGUMENT, res[1].error().code());
    CPPUNIT_ASSERT_EQUAL(Error::INVALID_ARGUMENT, res[2].error().code());
    CPPUNIT_ASSERT_EQUAL(Error::INVALID_ARGUMENT, res[3].error().code());
    CPPUNIT_ASSERT_EQUAL(Error::UNKNOWN_TAG, res[4].error().code());
    CPPUNIT_ASSERT_EQUAL(Error::OK, res[5].error().code());
    CPPUNIT_ASSERT(res[5].matches_size() == 1 && res[5].matches(0).pairs_size() >= 15);
    CPPUNIT_ASSERT_EQUAL(size_t(5), log.size());
  }

  void camera_gone_is_a_camera_failure() {
    std::vector<std::string> log;
    auto service = world_->service(&log);
    world_->camera->set_connected(false);
    const auto reply = service.handle(track_request("cam0", world_->robot_roi()));
    CPPUNIT_ASSERT_EQUAL(Error::CAMERA_FAILURE, reply.track().results(0).error().code());
    CPPUNIT_ASSERT(reply.track().results(0).error().message().find("cam0") != std::string::npos);
    CPPUNIT_ASSERT_EQUAL(size_t(1), log.size());
  }

  void a_frozen_camera_is_refused_and_an_unplugged_one_retried() {
    std::vector<std::string> log;
    auto service = world_->service(&log);
    auto at = [&](double t) {
      auto req = track_request("cam0", world_->robot_roi());
      req.mutable_track()->set_frame_time_s(t);
      return service.handle(req).track().results(0).error();
    };
    CPPUNIT_ASSERT_EQUAL(Error::OK, at(1.0).code());
    // Stuck: the same frame (same index) again is not served as this frame.
    world_->camera->set_frozen(true);
    const Error frozen = at(1.05);
    CPPUNIT_ASSERT_EQUAL(Error::CAMERA_FAILURE, frozen.code());
    CPPUNIT_ASSERT_MESSAGE(frozen.message(), frozen.message().find("camera cam0 frozen") != std::string::npos);
    world_->camera->set_frozen(false);
    CPPUNIT_ASSERT_EQUAL(Error::OK, at(1.10).code());
    // Unplugged: not asked again until its reopen is due (2 s), then it rejoins.
    world_->camera->set_connected(false);
    CPPUNIT_ASSERT_EQUAL(Error::CAMERA_FAILURE, at(1.15).code());
    world_->camera->set_connected(true);
    const Error waiting = at(1.20);
    CPPUNIT_ASSERT_MESSAGE(waiting.message(), waiting.code() == Error::CAMERA_FAILURE &&
                                                  waiting.message().find("reopened every") != std::string::npos);
    CPPUNIT_ASSERT_EQUAL(Error::OK, at(3.20).code());
    bool rejoined = false;
    for (const auto& line : log) rejoined = rejoined || line.find("camera cam0 answers again") != std::string::npos;
    CPPUNIT_ASSERT(rejoined);
  }

  void loopback_round_trip_through_the_pool() {
    auto service = world_->service();
    ServerTransportOptions opts;
    opts.endpoint = "tcp://127.0.0.1:*";
    ServerThread st(service, opts);
    ClientOptions copts;
    copts.timeout_ms = 3000;
    CameraClientPool pool({{st.server.endpoint(), ""}}, copts);
    CPPUNIT_ASSERT(pool.discover().empty());
    CPPUNIT_ASSERT_EQUAL(size_t(1), pool.cameras().size());
    CPPUNIT_ASSERT_EQUAL(std::string("cam0"), pool.cameras()[0].camera_id);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(world_->model.image_to_arena_homography()(0, 0),
                                 pool.cameras()[0].image_to_arena(0, 0), 1e-12);
    CPPUNIT_ASSERT(!pool.cameras()[0].lens);
    const PoolReply reply = pool.track(9, 2.0, {{5, "cam0", world_->robot_roi(), {"builtin:0"}}});
    CPPUNIT_ASSERT(reply.failed_servers.empty());
    CPPUNIT_ASSERT_EQUAL(size_t(1), reply.results.size());
    const RoiMatches& r = reply.results[0];
    CPPUNIT_ASSERT_MESSAGE(r.error, r.ok);
    CPPUNIT_ASSERT_EQUAL(uint32_t(5), r.roi_id);
    const tracker::PoseFit fit = fit_from(world_->model, r.matches);
    CPPUNIT_ASSERT_MESSAGE(fit.reason, fit.ok);
    CPPUNIT_ASSERT(distance(fit.pose, kRobotPose) < 0.1);
    CPPUNIT_ASSERT(std::abs(wrap_angle(fit.pose.theta - kRobotPose.theta)) < 0.01);
  }

  void describe_carries_the_lens() {
    const tracker::LensDistortion lens{cv::Matx33d(600, 0, 319.5, 0, 600, 239.5, 0, 0, 1), {-0.07, 0.01, 0, 0}};
    const tracker::CameraModel calibrated("cam0", {640, 480}, world_->model.image_to_arena_homography(), lens);
    CameraService service({{calibrated, world_->camera}}, world_->tags, {}, [](const std::string&) {});
    ServerThread st(service, {"tcp://127.0.0.1:*", std::nullopt});
    ClientOptions copts;
    copts.timeout_ms = 3000;
    CameraClientPool pool({{st.server.endpoint(), ""}}, copts);
    CPPUNIT_ASSERT(pool.discover().empty());
    const RemoteCamera& cam = pool.cameras().at(0);
    CPPUNIT_ASSERT(cam.lens.has_value());
    CPPUNIT_ASSERT_EQUAL(size_t(4), cam.lens->coefficients.size());
    const Point2 a = cam.model().image_to_arena(cv::Point2d(600, 40));
    const Point2 b = calibrated.image_to_arena(cv::Point2d(600, 40));
    CPPUNIT_ASSERT(distance(a, b) < 1e-9);
  }

  void raw_garbage_over_zeromq_then_still_serving() {
    std::vector<std::string> log;
    ServiceOptions sopts;
    sopts.max_request_bytes = 2048;
    auto service = world_->service(&log, sopts);
    ServerThread st(service, {"tcp://127.0.0.1:*", std::nullopt, 1 << 20});
    zmq::context_t ctx;
    zmq::socket_t req(ctx, zmq::socket_type::req);
    req.set(zmq::sockopt::rcvtimeo, 3000);
    req.set(zmq::sockopt::linger, 0);
    req.connect(st.server.endpoint());
    const auto ask = [&](const std::string& bytes) {
      req.send(zmq::buffer(bytes), zmq::send_flags::none);
      zmq::message_t msg;
      CPPUNIT_ASSERT(req.recv(msg, zmq::recv_flags::none));
      return parse(msg.to_string());
    };
    CPPUNIT_ASSERT_EQUAL(Error::MALFORMED, ask("\x08\x01\x12garbage").error().code());
    CPPUNIT_ASSERT_EQUAL(Error::OVERSIZED, ask(std::string(100000, '\x01')).error().code());
    // Empty bytes parse as an empty message: no version.
    CPPUNIT_ASSERT_EQUAL(Error::UNSUPPORTED_VERSION, ask("").error().code());
    // Multipart request.
    req.send(zmq::str_buffer("part1"), zmq::send_flags::sndmore);
    req.send(zmq::str_buffer("part2"), zmq::send_flags::none);
    zmq::message_t msg;
    CPPUNIT_ASSERT(req.recv(msg, zmq::recv_flags::none));
    CPPUNIT_ASSERT_EQUAL(Error::MALFORMED, parse(msg.to_string()).error().code());
    // Still serving real requests afterwards.
    std::string good;
    track_request("cam0", world_->robot_roi()).SerializeToString(&good);
    const auto reply = ask(good);
    CPPUNIT_ASSERT_EQUAL(Error::OK, reply.track().results(0).error().code());
    CPPUNIT_ASSERT(log.size() >= 2);
  }

  void dead_server_is_reported_and_others_still_served() {
    World other("cam1");
    auto service0 = world_->service();
    auto service1 = other.service();
    ServerThread s0(service0, {"tcp://127.0.0.1:*", std::nullopt});
    auto s1 = std::make_unique<ServerThread>(service1, ServerTransportOptions{"tcp://127.0.0.1:*", std::nullopt});
    ClientOptions copts;
    copts.timeout_ms = 700;
    CameraClientPool pool({{s0.server.endpoint(), ""}, {s1->server.endpoint(), ""}}, copts);
    CPPUNIT_ASSERT(pool.discover().empty());
    CPPUNIT_ASSERT_EQUAL(size_t(2), pool.cameras().size());
    const std::vector<CameraRoi> rois = {{1, "cam0", world_->robot_roi(), {"builtin:0"}},
                                         {2, "cam1", other.robot_roi(), {"builtin:0"}}};
    PoolReply both = pool.track(1, 0.1, rois);
    CPPUNIT_ASSERT(both.results[0].ok && both.results[1].ok);
    const std::string dead_endpoint = s1->server.endpoint();
    s1.reset();  // camera server 1 goes away mid-run
    const auto t0 = std::chrono::steady_clock::now();
    PoolReply one = pool.track(2, 0.15, rois);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    CPPUNIT_ASSERT(one.results[0].ok);
    CPPUNIT_ASSERT(!one.results[1].ok);
    CPPUNIT_ASSERT(one.results[1].error.find("no reply") != std::string::npos);
    CPPUNIT_ASSERT_EQUAL(size_t(1), one.failed_servers.size());
    CPPUNIT_ASSERT(one.failed_servers[0].find(dead_endpoint) != std::string::npos);
    CPPUNIT_ASSERT(ms < copts.timeout_ms + 1000);
    // And again: the pool keeps working with the survivor.
    PoolReply again = pool.track(3, 0.2, rois);
    CPPUNIT_ASSERT(again.results[0].ok && !again.results[1].ok);
  }

  void non_loopback_bind_requires_curve() {
    auto service = world_->service();
    CPPUNIT_ASSERT(is_loopback_endpoint("tcp://127.0.0.1:5560"));
    CPPUNIT_ASSERT(is_loopback_endpoint("ipc:///tmp/x"));
    CPPUNIT_ASSERT(!is_loopback_endpoint("tcp://0.0.0.0:5560"));
    CPPUNIT_ASSERT(!is_loopback_endpoint("tcp://*:5560"));
    CPPUNIT_ASSERT(!is_loopback_endpoint("tcp://127.0.0.1.evil.com:5560"));
    try {
      ZmqCameraServer server(service, {"tcp://0.0.0.0:*", std::nullopt});
      CPPUNIT_FAIL("expected a refusal");
    } catch (const std::runtime_error& e) {
      CPPUNIT_ASSERT(std::string(e.what()).find("CURVE") != std::string::npos);
    }
  }

  void curve_round_trip() {
    auto service = world_->service();
    const CurveKeyPair keys = generate_curve_keypair();
    ServerThread st(service, {"tcp://127.0.0.1:*", keys});
    ClientOptions copts;
    copts.timeout_ms = 3000;
    CameraClientPool pool({{st.server.endpoint(), keys.public_z85}}, copts);
    const PoolReply reply = pool.track(1, 0.0, {{1, "cam0", world_->robot_roi(), {"builtin:0"}}});
    CPPUNIT_ASSERT_MESSAGE(reply.results[0].error, reply.results[0].ok);
    // Without the server's key the handshake never completes.
    copts.timeout_ms = 300;
    CameraClientPool plain({{st.server.endpoint(), ""}}, copts);
    const auto failures = plain.discover();
    CPPUNIT_ASSERT_EQUAL(size_t(1), failures.size());
  }

  void virtual_scene_moves_the_rendered_robot() {
    auto service = world_->service();
    const Pose2 moved{60.0, 15.0, -1.1};
    auto req = track_request("cam0", world_->model.roi_for_disc({moved.x, moved.y}, 8.0));
    // Before: nothing at the new place.
    auto reply = service.handle(req);
    CPPUNIT_ASSERT_EQUAL(Error::OK, reply.track().results(0).error().code());
    CPPUNIT_ASSERT(reply.track().results(0).matches(0).pairs_size() < 8);
    auto* robot = req.mutable_track()->mutable_virtual_scene()->add_robots();
    robot->set_robot_id("r0");
    robot->set_x_in(moved.x);
    robot->set_y_in(moved.y);
    robot->set_theta_rad(moved.theta);
    reply = service.handle(req);
    CPPUNIT_ASSERT_EQUAL(Error::OK, reply.track().results(0).error().code());
    std::vector<tracker::TagMatches> matches;
    for (const auto& m : reply.track().results(0).matches()) {
      matches.push_back({m.tag_id(), {}});
      for (const auto& p : m.pairs())
        matches.back().pairs.push_back({{p.image_x(), p.image_y()}, {p.tag_x(), p.tag_y()}, p.response()});
    }
    const tracker::PoseFit fit = fit_from(world_->model, matches);
    CPPUNIT_ASSERT_MESSAGE(fit.reason, fit.ok);
    CPPUNIT_ASSERT(distance(fit.pose, moved) < 0.1);
    CPPUNIT_ASSERT(std::abs(wrap_angle(fit.pose.theta - moved.theta)) < 0.01);
    // A server without virtual cameras ignores the scene.
    CameraService real({{world_->model, world_->camera}}, world_->tags, {}, [](const std::string&) {});
    CPPUNIT_ASSERT_EQUAL(Error::OK, real.handle(req).track().results(0).error().code());
  }

  void bad_virtual_scene_and_feature_count_are_rejected() {
    std::vector<std::string> log;
    auto service = world_->service(&log);
    auto req = track_request("cam0", world_->robot_roi());
    auto* robot = req.mutable_track()->mutable_virtual_scene()->add_robots();
    robot->set_robot_id("nobody");
    auto reply = service.handle(req);
    CPPUNIT_ASSERT_EQUAL(Error::INVALID_ARGUMENT, reply.error().code());
    CPPUNIT_ASSERT(reply.error().message().find("robot 'nobody' is not in this server's testbed") != std::string::npos);
    robot->set_robot_id("r0");
    robot->set_x_in(std::nan(""));
    reply = service.handle(req);
    CPPUNIT_ASSERT_EQUAL(Error::INVALID_ARGUMENT, reply.error().code());
    CPPUNIT_ASSERT(reply.error().message().find("non-finite") != std::string::npos);
    // The rejected scene did not move the robot.
    CPPUNIT_ASSERT(distance(world_->scene.robot("r0").pose, kRobotPose) < 1e-9);
    req.mutable_track()->clear_virtual_scene();
    req.mutable_track()->mutable_rois(0)->set_max_features(1000000);
    reply = service.handle(req);
    CPPUNIT_ASSERT_EQUAL(Error::OVERSIZED, reply.track().results(0).error().code());
    CPPUNIT_ASSERT_EQUAL(size_t(3), log.size());
    // A whole frame with many features finds the tag like its ROI does.
    req.mutable_track()->mutable_rois(0)->set_x(0), req.mutable_track()->mutable_rois(0)->set_y(0);
    req.mutable_track()->mutable_rois(0)->set_width(640), req.mutable_track()->mutable_rois(0)->set_height(480);
    req.mutable_track()->mutable_rois(0)->set_max_features(1500);
    reply = service.handle(req);
    CPPUNIT_ASSERT_EQUAL(Error::OK, reply.track().results(0).error().code());
    CPPUNIT_ASSERT(reply.track().results(0).matches(0).pairs_size() >= 15);
  }

  void virtual_scene_travels_through_the_pool() {
    auto service = world_->service();
    ServerThread st(service, {"tcp://127.0.0.1:*", std::nullopt});
    ClientOptions copts;
    copts.timeout_ms = 3000;
    CameraClientPool pool({{st.server.endpoint(), ""}}, copts);
    mint::v1::VirtualScene scene;
    auto* robot = scene.add_robots();
    robot->set_robot_id("r0");
    robot->set_x_in(20.0);
    robot->set_y_in(40.0);
    const PoolReply reply =
        pool.track(1, 0.0, {{1, "cam0", world_->model.roi_for_disc({20, 40}, 8.0), {"builtin:0"}}}, &scene);
    CPPUNIT_ASSERT_MESSAGE(reply.results[0].error, reply.results[0].ok);
    CPPUNIT_ASSERT(distance(world_->scene.robot("r0").pose, Pose2{20, 40, 0}) < 1e-9);
  }

  // SIFT over whole frames takes a server far longer than ROIs do: a round
  // asking for a whole frame waits full_scan_timeout_ms, an ROI round only
  // timeout_ms. The server here answers each request 300 ms late.
  void a_full_scan_gets_the_longer_deadline() {
    auto service = world_->service();
    ServerTransportOptions opts;
    opts.endpoint = "tcp://127.0.0.1:*";
    ZmqCameraServer server(service, opts);
    ClientOptions copts;
    copts.timeout_ms = 100;
    copts.full_scan_timeout_ms = 3000;
    const cv::Rect whole(cv::Point(0, 0), world_->model.size());
    for (const cv::Rect& roi : {world_->robot_roi(), whole}) {
      CameraClientPool pool({{server.endpoint(), ""}}, copts);
      auto described = std::async(std::launch::async, [&] { return pool.discover(); });
      CPPUNIT_ASSERT(server.serve_one(2000));
      CPPUNIT_ASSERT(described.get().empty());
      auto tracked = std::async(std::launch::async, [&] {
        return pool.track(1, 0.5, {{1, "cam0", roi, {"builtin:0"}}});
      });
      std::this_thread::sleep_for(std::chrono::milliseconds(300));
      CPPUNIT_ASSERT(server.serve_one(2000));
      const PoolReply reply = tracked.get();
      CPPUNIT_ASSERT_EQUAL(size_t(1), reply.results.size());
      if (roi == whole) {
        CPPUNIT_ASSERT_MESSAGE(reply.results[0].error, reply.results[0].ok);
        CPPUNIT_ASSERT(reply.failed_servers.empty());
      } else {
        CPPUNIT_ASSERT(!reply.results[0].ok);
        CPPUNIT_ASSERT_MESSAGE(reply.results[0].error,
                               reply.results[0].error.find("no reply within 100 ms") != std::string::npos);
      }
    }
  }
};

CPPUNIT_TEST_SUITE_REGISTRATION(CameraServerTest);
