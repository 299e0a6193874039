// The agent's tracker with mint-camera-server processes in the loop (ipc://
// endpoints in a fresh temporary directory, so parallel runs cannot clash):
// tracking through a server matches the in-process tracker; a server killed
// mid-move and restarted leaves the robot tracked by the other server's
// camera, rejoins by itself, and the move completes; a server that is not
// there, or does not serve the camera the testbed names, is a clear error;
// a dead server costs the deadline only on its probes (backing off between
// them) and, restarted, is described anew: a changed camera model is taken
// over and logged, a camera it no longer serves is an error for that camera.
#include <cppunit/extensions/HelperMacros.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "testbed/testbed_config.hpp"
#include "mobility-agent/closed_loop_testbed.hpp"
#include "tests/support/child_process.hpp"
#include "tracker/server/remote_cameras.hpp"

using namespace mint;
using namespace mint::agent;
namespace fs = std::filesystem;

namespace {

using testsupport::Child;
using testsupport::TempDir;

// One mint-camera-server process serving some cameras of a testbed file
// (it binds where the file's `server:` says). Killed when it goes away.
class ServerProcess {
 public:
  ServerProcess(const std::string& testbed, const std::string& cameras, const std::string& log_file)
      : child_(std::in_place,
               std::vector<std::string>{MINT_CAMERA_SERVER_BIN, "--testbed", testbed, "--cameras", cameras,
                                        "--server-id", "server-" + cameras},
               log_file, /*append=*/true) {}
  void kill_now() { child_.reset(); }

 private:
  std::optional<Child> child_;
};

std::string ipc(const TempDir& dir, const std::string& name) { return "ipc://" + (dir.path / name).string(); }

// A 100 x 54 in arena under two cameras that overlap in x = 28..72: cam0
// (left) and cam1 (right), each with the given `server:` line (empty: local).
std::string write_testbed(const TempDir& dir, const std::string& name, const std::string& cam0_server,
                          const std::string& cam1_server, const std::string& robots) {
  const fs::path file = dir.path / name;
  std::ofstream out(file);
  out << "arena: {width_in: 100, height_in: 54}\n"
         // Generous: a whole-frame full scan under a sanitizer on a loaded
         // machine must not miss it (an outage then costs this per cycle).
         "camera_server_timeout_ms: 2500\n"
         "cameras:\n";
  out << "  - {id: cam0, center_in: [36, 27]" << (cam0_server.empty() ? "" : ", server: \"" + cam0_server + "\"")
      << "}\n";
  out << "  - {id: cam1, center_in: [64, 27]" << (cam1_server.empty() ? "" : ", server: \"" + cam1_server + "\"")
      << "}\n";
  out << "robots:\n" << robots;
  return file.string();
}

double distance_to(const Pose2& p, const Point2& q) { return std::hypot(p.x - q.x, p.y - q.y); }

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

std::string log_of(const fs::path& file) {
  std::ifstream in(file);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

}  // namespace

class CameraServersInLoopTest : public CppUnit::TestFixture {
  CPPUNIT_TEST_SUITE(CameraServersInLoopTest);
  CPPUNIT_TEST(tracking_through_a_server_matches_in_process);
  CPPUNIT_TEST(server_killed_mid_move_rejoins_and_the_move_completes);
  CPPUNIT_TEST(missing_server_or_camera_is_a_clear_error);
  CPPUNIT_TEST(dead_server_backs_off_and_is_described_anew_on_return);
  CPPUNIT_TEST_SUITE_END();

 public:
  void tracking_through_a_server_matches_in_process() {
    TempDir dir;
    const std::string robots =
        "  - {id: r0, tag: \"builtin:0\", start: [20, 20, 30]}\n"
        "  - {id: r1, tag: \"builtin:1\", start: [50, 34, -60]}\n"
        "  - {id: r2, tag: \"builtin:2\", start: [82, 30, 120]}\n";
    // cam0 through a server, cam1 local, pooled in one fit (r1 stands where both see it).
    const std::string remote = write_testbed(dir, "remote.yaml", ipc(dir, "cam0.sock"), "", robots);
    const std::string local = write_testbed(dir, "local.yaml", "", "", robots);
    ServerProcess server(remote, "cam0", (dir.path / "cam0.log").string());
    ClosedLoopTestbed through_server(load_testbed(remote));
    ClosedLoopTestbed in_process(load_testbed(local));
    // A full scan at t = 0, then static rescans.
    StepReport a = through_server.advance_to(1.0), b = in_process.advance_to(1.0);
    for (const std::string robot : {"r0", "r1", "r2"}) {
      const auto pa = through_server.last_pose(robot), pb = in_process.last_pose(robot);
      CPPUNIT_ASSERT(pa && pb);
      CPPUNIT_ASSERT_EQUAL(std::string("sift"), std::string(pose_origin_name(pa->source)));
      const Pose2 truth = through_server.true_pose(robot);
      CPPUNIT_ASSERT_MESSAGE(robot, distance(pa->pose, truth) < 0.1);
      CPPUNIT_ASSERT_MESSAGE(robot, distance(pa->pose, pb->pose) < 0.05);
      CPPUNIT_ASSERT_MESSAGE(robot, std::abs(wrap_angle(pa->pose.theta - pb->pose.theta)) < 0.3 * kPi / 180);
      CPPUNIT_ASSERT_EQUAL(pb->cameras, pa->cameras);
    }
    CPPUNIT_ASSERT_EQUAL(2, through_server.last_pose("r1")->cameras);
    CPPUNIT_ASSERT(through_server.last_tracking_cycle().camera_errors.empty());
    // The server's renderer follows the virtual robot: a move tracked through cam0 only.
    through_server.submit({1, "r0", {20, 40}, 200.0, 1.0});
    MoveOutcome outcome;
    for (int k = 1; k <= 200 && through_server.busy(); ++k)
      for (const auto& o : through_server.advance_to(1.0 + 0.05 * k).outcomes) outcome = o;
    CPPUNIT_ASSERT_MESSAGE(reason_text(outcome.reason), outcome.arrived);
    CPPUNIT_ASSERT(distance_to(through_server.true_pose("r0"), {20, 40}) < 0.3);
  }

  void server_killed_mid_move_rejoins_and_the_move_completes() {
    TempDir dir;
    const std::string a = ipc(dir, "a.sock"), b = ipc(dir, "b.sock");
    const std::string file =
        write_testbed(dir, "testbed.yaml", a, b, "  - {id: r0, tag: \"builtin:0\", start: [18, 27, 0]}\n");
    const std::string log_a = (dir.path / "a.log").string();
    auto server_a = std::make_unique<ServerProcess>(file, "cam0", log_a);
    ServerProcess server_b(file, "cam1", (dir.path / "b.log").string());
    ClosedLoopTestbed tb(load_testbed(file));

    // From cam0's side (x = 18) to cam1's (x = 82): server A is killed while
    // the robot crosses the overlap and restarted some cycles later; until
    // it answers again the robot is tracked on cam1 alone.
    const Point2 goal{82, 27};
    tb.submit({1, "r0", goal, 200.0, 0.0});
    enum Phase { kBefore, kDown, kRestarted, kRejoined } phase = kBefore;
    int down_cycles = 0, poses_on_cam1_alone = 0;
    bool faulted_cam0 = false, lost = false;
    MoveOutcome outcome;
    double t = 0.0;
    const auto t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < 800 && (k == 0 || tb.busy()); ++k) {
      if (phase == kBefore && tb.true_pose("r0").x > 38) {
        server_a->kill_now();
        phase = kDown;
      } else if (phase == kDown && ++down_cycles == 3) {
        fs::remove(dir.path / "a.sock");  // the killed process left its socket file
        server_a = std::make_unique<ServerProcess>(file, "cam0", log_a);
        phase = kRestarted;
      }
      t += 0.05;
      const StepReport rep = tb.advance_to(t);
      for (const auto& e : rep.events) {
        if (e.kind == EventKind::Fault && e.detail.find("cam0") != std::string::npos) faulted_cam0 = true;
        if (e.robot == "r0" && e.kind == EventKind::Lost) lost = true;
      }
      for (const auto& p : rep.poses) {
        if ((phase == kDown || phase == kRestarted) && p.cameras == 1) ++poses_on_cam1_alone;
        if (phase == kRestarted && p.cameras == 2) phase = kRejoined;  // the restarted server is back in the fit
      }
      for (const auto& o : rep.outcomes) outcome = o;
    }
    const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const std::string why =
        "t=" + std::to_string(t) + " wall=" + std::to_string(wall_s) + " s; server A log: " + log_of(log_a);
    CPPUNIT_ASSERT_MESSAGE(why, phase == kRejoined);        // killed, restarted, and back in the fit
    CPPUNIT_ASSERT_MESSAGE(why, faulted_cam0);              // the dead server was reported
    CPPUNIT_ASSERT_MESSAGE(why, poses_on_cam1_alone >= 3);  // tracking went on through cam1
    CPPUNIT_ASSERT_MESSAGE(why, !lost);
    CPPUNIT_ASSERT_MESSAGE(why + " " + reason_text(outcome.reason), outcome.arrived);
    CPPUNIT_ASSERT_MESSAGE(why, distance_to(tb.true_pose("r0"), goal) < 0.3);
  }

  void missing_server_or_camera_is_a_clear_error() {
    TempDir dir;
    const std::string robots = "  - {id: r0, tag: \"builtin:0\", start: [18, 27, 0]}\n";
    // Nobody serves cam1's endpoint: said so after the start-up wait.
    try {
      tracker::server::RemoteCameraOptions quick;
      quick.timeout_ms = 100;
      quick.startup_timeout_ms = 300;
      tracker::server::PooledCameraServers servers({{"cam1", ipc(dir, "none.sock"), ""}}, quick);
      CPPUNIT_FAIL("expected an error");
    } catch (const std::runtime_error& e) {
      const std::string what = e.what();
      CPPUNIT_ASSERT_MESSAGE(what,
                             what.find("none.sock") != std::string::npos && what.find("no reply") != std::string::npos);
    }
    // A server that serves cam0 where the testbed expects cam1.
    const std::string wrong = write_testbed(dir, "wrong.yaml", ipc(dir, "w.sock"), ipc(dir, "w.sock"), robots);
    ServerProcess server(wrong, "cam0", (dir.path / "w.log").string());
    try {
      tracker::server::PooledCameraServers servers({{"cam1", ipc(dir, "w.sock"), ""}});
      CPPUNIT_FAIL("expected an error");
    } catch (const std::runtime_error& e) {
      const std::string what = e.what();
      CPPUNIT_ASSERT_MESSAGE(what, what.find("camera cam1 is not served by " + ipc(dir, "w.sock") +
                                             " (it serves cam0)") != std::string::npos);
    }
  }

  void dead_server_backs_off_and_is_described_anew_on_return() {
    TempDir dir;
    const std::string a = ipc(dir, "a.sock"), b = ipc(dir, "b.sock");
    const std::string robots = "  - {id: r0, tag: \"builtin:0\", start: [18, 27, 0]}\n";
    const std::string file = write_testbed(dir, "testbed.yaml", a, b, robots);
    const std::string log_a = (dir.path / "a.log").string();
    auto server_a = std::make_unique<ServerProcess>(file, "cam0", log_a);
    ServerProcess server_b(file, "cam1", (dir.path / "b.log").string());
    tracker::server::RemoteCameraOptions options;
    options.timeout_ms = 600;  // what a dead server costs per round it is asked
    options.max_backoff_cycles = 8;
    std::vector<std::string> log;
    options.log = [&](const std::string& line) { log.push_back(line); };
    tracker::server::PooledCameraServers servers({{"cam0", a, ""}, {"cam1", b, ""}}, options);
    const cv::Matx33d cam0_before = servers.models().at(0).image_to_arena_homography();

    // A small ROI in each camera per cycle (cheap for a live server).
    const std::vector<tracker::RemoteCameras::Roi> rois{{"cam0", cv::Rect(200, 140, 160, 160), {"builtin:0"}, 0},
                                                        {"cam1", cv::Rect(200, 140, 160, 160), {"builtin:0"}, 0}};
    uint64_t cycle = 0;
    const auto round = [&](double* wall_ms = nullptr) {
      const auto t0 = std::chrono::steady_clock::now();
      ++cycle;
      auto results = servers.match(cycle, 0.05 * static_cast<double>(cycle), rois);
      if (wall_ms) *wall_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      CPPUNIT_ASSERT_EQUAL(size_t(2), results.size());
      CPPUNIT_ASSERT_MESSAGE("cam1's server is alive: " + results[1].error, results[1].ok);
      return results;
    };
    // (Bounded by time: a first request may be slow on a loaded machine, and
    // cycles are quick while a failed server is left out.)
    const auto for_up_to_30_s = [&](const std::function<bool()>& done) {
      const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(30);
      while (std::chrono::steady_clock::now() < give_up)
        if (done()) return true;
      return false;
    };
    CPPUNIT_ASSERT(for_up_to_30_s([&] { return round()[0].ok; }));

    // Server A dies: of 24 cycles, only those that probe A (1, 3, 6, 11, 20)
    // wait for the deadline, not all 24; A's camera meanwhile says why.
    server_a->kill_now();
    fs::remove(dir.path / "a.sock");
    int at_deadline = 0, backing_off = 0;
    std::string errors;
    for (int k = 0; k < 24; ++k) {
      double wall_ms = 0;
      const auto results = round(&wall_ms);
      CPPUNIT_ASSERT(!results[0].ok);
      if (wall_ms >= 0.9 * options.timeout_ms) ++at_deadline;
      if (contains(results[0].error, "backing off")) ++backing_off;
      errors += results[0].error + "\n";
    }
    CPPUNIT_ASSERT_MESSAGE(std::to_string(at_deadline) + " cycles at the deadline:\n" + errors, at_deadline <= 8);
    CPPUNIT_ASSERT_MESSAGE(errors, backing_off == 19);

    // Restarted with cam0 re-calibrated (moved 1 in): found by a probe,
    // described anew, its new model taken over and logged.
    const fs::path moved = dir.path / "moved.yaml";
    {
      std::string text = log_of(file);
      const std::string from = "center_in: [36, 27]";
      text.replace(text.find(from), from.size(), "center_in: [37, 27]");
      std::ofstream(moved) << text;
    }
    server_a = std::make_unique<ServerProcess>(moved.string(), "cam0", log_a);
    CPPUNIT_ASSERT_MESSAGE(log_of(log_a), for_up_to_30_s([&] { return round()[0].ok; }));
    std::string all_log;
    for (const auto& l : log) all_log += l + "\n";
    CPPUNIT_ASSERT_MESSAGE(all_log, contains(all_log, a + ": camera cam0 came back with a different model"));
    const cv::Matx33d cam0_after = servers.models().at(0).image_to_arena_homography();
    CPPUNIT_ASSERT(cv::norm(cam0_after - cam0_before) > 1e-3);
    const auto changed = servers.take_changed_models();
    CPPUNIT_ASSERT_EQUAL(size_t(1), changed.size());
    CPPUNIT_ASSERT_EQUAL(std::string("cam0"), changed[0].id());
    CPPUNIT_ASSERT(servers.take_changed_models().empty());

    // Restarted serving another camera at that endpoint: cam0 is an error of its own.
    server_a->kill_now();
    fs::remove(dir.path / "a.sock");
    const fs::path renamed = dir.path / "renamed.yaml";
    {
      std::string text = log_of(file);
      text.replace(text.find("id: cam0"), 8, "id: camX");
      std::ofstream(renamed) << text;
    }
    server_a = std::make_unique<ServerProcess>(renamed.string(), "camX", log_a);
    std::string cam0_error;
    for_up_to_30_s([&] { return contains(cam0_error = round()[0].error, "no longer serves camera cam0"); });
    CPPUNIT_ASSERT_MESSAGE(cam0_error, contains(cam0_error, a + " no longer serves camera cam0"));
    all_log.clear();
    for (const auto& l : log) all_log += l + "\n";
    CPPUNIT_ASSERT_MESSAGE(all_log, contains(all_log, a + ": no longer serves camera cam0"));
  }
};

CPPUNIT_TEST_SUITE_REGISTRATION(CameraServersInLoopTest);
