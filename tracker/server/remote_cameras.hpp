#pragma once
// The tracker's remote cameras (tracker::RemoteCameras) served by camera
// server processes through one CameraClientPool: every cycle's ROIs go to
// all servers at once with one deadline; a server that does not answer in
// time leaves its cameras missing for that cycle and is left out of the next
// cycles, for longer each time it fails again (up to max_backoff_cycles),
// so a dead server costs the deadline only on its probes. A probe asks it to
// describe its cameras again: a restarted server rejoins by itself, a camera
// it now describes differently is used with the new model (logged), and a
// camera it no longer serves is an error for that camera.
//
// For virtual cameras the agent also hands over where the virtual robots
// truly are (set_virtual_scene); it travels in the requests' separate
// virtual_scene part, which only the servers' renderers read. The tracker
// never sees it.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "mint/geometry.hpp"
#include "tracker/server/zmq_transport.hpp"
#include "tracker/tracker.hpp"

namespace mint::tracker::server {

// A camera the testbed expects from a server.
struct ExpectedCamera {
  std::string camera_id;
  std::string endpoint;           // the server that must serve it
  std::string server_public_z85;  // empty: no CURVE
};

struct VirtualRobotState {
  std::string robot_id;
  Pose2 pose;            // true pose at the cycle's time
  Point2 velocity_in_s;  // true velocity (motion blur)
  double omega_rad_s = 0.0;
};

struct RemoteCameraOptions {
  int timeout_ms = 250;             // per tracking cycle (wall clock)
  int full_scan_timeout_ms = 1500;  // a cycle asking for whole frames (full scan: start-up, a robot lost)
  int startup_timeout_ms = 15000;   // how long the constructor waits for every server to describe itself
  int max_backoff_cycles = 20;      // longest a failed server is left out (1 s of 50 ms cycles)
  // The agent's CURVE identity toward servers with an allow-list (testbed
  // file: client_keys); generated per run when not given.
  std::optional<zmqlink::CurveKeyPair> client_keys;
  // Where re-descriptions are reported (default: stderr, "camera servers: ...").
  std::function<void(const std::string&)> log;
};

class PooledCameraServers final : public tracker::RemoteCameras {
 public:
  // Connects and asks every server for its cameras, retrying until each has
  // answered or startup_timeout_ms passed. Throws std::runtime_error naming
  // the servers that never answered and the expected cameras their server
  // does not serve. Cameras a server has beyond the expected ones are not used.
  PooledCameraServers(const std::vector<ExpectedCamera>& expected, RemoteCameraOptions options = {});

  std::vector<tracker::CameraModel> models() const override { return models_; }
  std::vector<Result> match(uint64_t cycle, double t_s, const std::vector<Roi>& rois) override;
  std::vector<tracker::CameraModel> take_changed_models() override;

  // Where the virtual robots are for the next match() (replaces the previous state).
  void set_virtual_scene(const std::vector<VirtualRobotState>& robots);
  // Servers that failed in the last match() ("endpoint: reason").
  const std::vector<std::string>& failed_servers() const { return failed_servers_; }

 private:
  std::unique_ptr<CameraClientPool> pool_;
  std::vector<tracker::CameraModel> models_;          // the expected cameras'
  std::vector<tracker::CameraModel> changed_models_;  // since the last take_changed_models()
  std::function<void(const std::string&)> log_;
  mint::v1::VirtualScene scene_;
  bool has_scene_ = false;
  std::vector<std::string> failed_servers_;
};

}  // namespace mint::tracker::server
