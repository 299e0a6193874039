#pragma once
// What the controller needs of one robot's driver, and nothing more: the
// in-process Driver (roomba/driver.hpp) and NodedClient (a driver in its
// own mint-noded process, roomba/noded/noded_client.hpp) both provide it.
// The semantics are the Driver's; see there.
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "mint/geometry.hpp"

namespace mint::roomba {

using StepId = long;

enum class DriverState {
  Starting,  // handshake (START, CONTROL/SAFE, FULL) in progress
  Idle,      // no step; the robot stands
  Moving,    // executing a step (or stopping at its end)
  Paused,    // stopped on request, queue kept
  Failed,    // robot or link lost; see failure_reason()
};
const char* to_string(DriverState s);

// The slowest speed (mm/s) a Roomba drives at: both protocols take
// velocities in 1 mm/s steps, but the motors do not turn for |v| <= 10 mm/s,
// and a wheel running slow under load (gain error and droop, up to ~12 %)
// would bring a speed just above that back into it. The driver never
// commands less (DriverConfig::min_speed_mm_s), and a move asking for less
// is refused: it would never end.
inline constexpr double kMinDriveSpeedMmS = 20.0;

// One step's life: Started, then Completed, Failed or Cancelled.
struct StepEvent {
  enum class Kind { Started, Completed, Failed, Cancelled };
  StepId id = 0;
  Kind kind = Kind::Started;
  double t_s = 0;
  // Odometry error left at the end of the step (0 for Started): rotate:
  // radians still to turn; translate: inches still to go along the step
  // (negative = overshot) and the lateral offset (left positive).
  double residual = 0;
  double lateral_in = 0;
  Pose2 pose;          // odometry estimate at the event
  std::string reason;  // Failed / Cancelled: why
};

// What happened to the driver itself rather than to one step, for the
// controller to act on (the steps concerned also get their StepEvents).
struct DriverEvent {
  enum class Kind {
    // The control loop did not renew its drive command in time (its lease,
    // DriverConfig::command_lease_s, ran out): the robot was stopped and its
    // steps cancelled. Not a fault of the robot: new steps are taken.
    WatchdogStop,
    // The driver lost the robot (serial link gone, robot silent, noded not
    // answering): it may still be moving on its last command.
    LinkLost,
    // The link answers again (device reopened, noded back); the robot
    // stands and takes steps, its pose must be re-measured.
    LinkRestored,
  };
  Kind kind = Kind::WatchdogStop;
  double t_s = 0;
  std::string detail;  // why, for the log
};
const char* to_string(DriverEvent::Kind k);  // "watchdog_stop", "link_lost", "link_restored"

// The robot's battery as it reports it (SCI/OI packets 25 and 26).
struct BatteryLevel {
  double charge_mah = 0;
  double capacity_mah = 0;  // > 0
};

class RobotPort {
 public:
  virtual ~RobotPort() = default;

  // Queue a step (radians CCW / inches, negative backwards; wheel speed in
  // mm/s). Throw std::invalid_argument for a non-finite amount or a speed
  // outside (0, 500]; once Failed the step fails at once.
  virtual StepId enqueue_rotate(double radians, double speed_mm_s) = 0;
  virtual StepId enqueue_translate(double inches, double speed_mm_s) = 0;

  virtual void cancel_all() = 0;  // ramped stop; current and queued steps end Cancelled
  virtual void stop_now() = 0;    // wheels stopped at once; steps end Cancelled
  virtual void pause() = 0;       // ramped stop, queue kept
  virtual void resume() = 0;
  // Caps every commanded wheel speed (mm/s, 0 stands), at once, no ramp.
  virtual void set_speed_limit(double mm_s) = 0;
  virtual double speed_limit() const = 0;

  // Odometry estimate (arena inches / radians), re-anchored by reset_pose.
  virtual Pose2 pose() const = 0;
  virtual void reset_pose(const Pose2& p) = 0;

  virtual DriverState state() const = 0;
  virtual std::string failure_reason() const = 0;
  virtual std::size_t pending_steps() const = 0;  // current + queued

  // Events since the last call, oldest first (each call drains them).
  virtual std::vector<StepEvent> drain_events() = 0;
  virtual std::vector<DriverEvent> drain_driver_events() = 0;
  // Last reported charge, or nullopt before the robot has reported one.
  virtual std::optional<BatteryLevel> battery() const = 0;
};

}  // namespace mint::roomba
