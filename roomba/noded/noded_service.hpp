#pragma once
// mint-noded's insides, transport-free: the robot it serves (NodedRobot)
// and the request handler (NodedService: bytes of a mint.v1.NodedRequest
// in, bytes of a mint.v1.NodedReply out).
#include <cstddef>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "mint.pb.h"
#include "mint/clock.hpp"
#include "roomba/driver.hpp"
#include "roomba/lockstep.hpp"
#include "roomba/watchdog.hpp"

namespace mint::roomba::noded {

// One robot and its driver: either a virtual Roomba over a pty on the
// noded's own VirtualClock (advanced only by advance_to: lockstep, as in
// roomba/lockstep.hpp), or a serial robot on the wall clock, polled by
// poll_if_due() and guarded by a DriverWatchdog thread.
class NodedRobot {
 public:
  // `medium`: mint-noded uses a pty (the driver sees a serial device);
  // Memory runs the same protocol bytes without the kernel (the fuzz
  // harness: no pty to open per input, delivery deterministic and immediate).
  static std::unique_ptr<NodedRobot> open_virtual(const VirtualRoombaConfig& robot, const DriverConfig& driver,
                                                  VirtualRobotLink::Medium medium = VirtualRobotLink::Medium::Pty);
  // `device`: a serial device or a pty (open_serial picks the transport).
  // Throws TransportError naming the device.
  static std::unique_ptr<NodedRobot> open_serial_robot(const std::string& device, int baud, const DriverConfig& driver);
  ~NodedRobot();

  Driver& driver() { return *driver_; }
  bool virtual_time() const { return link_ != nullptr; }
  double now() const { return clock().now(); }
  Protocol protocol() const { return protocol_; }
  const std::string& device() const { return device_; }

  // Virtual time only: the lockstep exchanges up to t_s.
  void advance_to(double t_s);
  // Virtual time only: the virtual Roomba's true pose (renderer only).
  std::optional<Pose2> true_pose() const;

  // Wall clock only: polls the driver when its poll period is due; returns
  // the seconds until the next poll. A link that failed for good (device
  // unplugged) is reopened at the same path (or udev by-id link) every
  // reopen_period_s; the driver then redoes its handshake and stops the
  // robot (a LinkRestored driver event).
  double poll_if_due();
  static constexpr double reopen_period_s = 1.0;

 private:
  NodedRobot() = default;
  const Clock& clock() const;

  Protocol protocol_ = Protocol::Sci;
  std::string device_;
  double poll_period_s_ = 0.025;
  double next_poll_s_ = 0.0;
  int baud_ = 0;
  double next_reopen_s_ = 0.0;
  std::unique_ptr<VirtualClock> virtual_clock_;
  std::unique_ptr<VirtualRobotLink> link_;
  std::unique_ptr<WallClock> wall_clock_;
  std::unique_ptr<Driver> serial_driver_;
  std::unique_ptr<DriverWatchdog> watchdog_;
  Driver* driver_ = nullptr;
};

struct NodedServiceOptions {
  // Requests are tens of bytes; anything far larger is refused.
  std::size_t max_request_bytes = 4096;
  // Virtual time: one advance runs at most this much simulated time (so a
  // wild t_s cannot keep the noded from answering for hours).
  double max_advance_s = 60.0;
  // Wall clock: the serial driver's command lease (DriverConfig::
  // command_lease_s): no valid request from the agent's control loop for
  // this long while the robot has steps stops it (steps cancelled, a
  // WatchdogStop driver event). Set the driver's lease to the same value.
  double agent_timeout_s = 0.5;
};

class NodedService {
 public:
  using LogFn = std::function<void(const std::string&)>;

  // `robot` must outlive the service. `log` receives one line per rejected
  // request or agent-silence stop (default: std::cerr).
  explicit NodedService(NodedRobot& robot, NodedServiceOptions options = {}, LogFn log = {});

  std::string handle(const void* data, std::size_t size);
  // The reply to a request that could not even be read as one frame.
  std::string reject(mint::v1::Error::Code code, const std::string& message);

  // Wall clock: logs a stop by the driver's command lease (the agent's
  // control loop silent for agent_timeout_s while the robot had steps);
  // true if there was one since the last call. The lease itself is
  // enforced by the driver (its poll and its watchdog thread).
  bool check_agent_silence();

 private:
  void dispatch(const mint::v1::NodedRequest& request, mint::v1::NodedReply& reply);
  void fill_status(mint::v1::NodedReply& reply, bool with_events);

  NodedRobot& robot_;
  NodedServiceOptions options_;
  LogFn log_;
  double last_request_s_;  // last request that renewed the lease
  long lease_stops_seen_ = 0;
};

}  // namespace mint::roomba::noded
