#pragma once
// The per-robot driver: the thesis' noded movement module (ch. 5.3, 6.1,
// "New Roomba API"), redone so that it never leaves a Roomba running
// unattended.
//
// A queue of steps (rotate by an angle, translate by a distance, at a
// speed), each executed with DRIVE (SCI) or DRIVE_DIRECT (OI) under closed
// loop on the robot's odometry (SCI: distance/angle packets, radians =
// 2*angle/258; OI: wheel encoders 43/44, by QUERY_LIST or a stream). Every step aims at where the
// previous steps *should* have left the robot, so the residual error of one
// step is corrected in the next. Speed ramps up gently (the thesis measured
// wheel slip on hard starts, Table 4) and down near the target so the robot
// does not overshoot; a translation steers back onto its line.
//
// Parts (libcreate's split): a SensorLink (sensor_link.hpp: polling or
// streaming, framing and resync), Odometry (odometry.hpp), the pure
// StepController (step_controller.hpp); the Driver is the façade that
// holds the step queue, the hazards and the watchdogs.
//
// Time and threads: every period, timeout and watchdog is measured on the
// injected mint::Clock; nothing blocks or sleeps. All work happens in
// poll(), which the owner calls: in real time from its loop (at least every
// poll_period_s), in virtual time after each advance of the VirtualClock
// (see roomba/lockstep.hpp for the exact sequence). Every public call
// locks, so other threads may call in too (e.g. a DriverWatchdog).
//
// Watchdog: if poll() is not called for controller_timeout_s while the
// robot moves, the next poll() stops it and fails; in real time a
// DriverWatchdog (roomba/watchdog.hpp) does it without waiting for poll().
// If the robot does not answer a sensor request within reply_timeout_s, or
// the link reports an error (device unplugged), the driver stops the robot
// (as far as the link still allows) and fails at that poll.
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "mint/clock.hpp"
#include "mint/geometry.hpp"
#include "roomba/codec.hpp"
#include "roomba/driver_config.hpp"
#include "roomba/odometry.hpp"
#include "roomba/robot_port.hpp"
#include "roomba/sensor_link.hpp"
#include "roomba/sensors.hpp"
#include "roomba/step_controller.hpp"
#include "roomba/transport.hpp"
#include "roomba/types.hpp"

namespace mint::roomba {

// DriverConfig: roomba/driver_config.hpp.

// DriverState, StepId, StepEvent, DriverEvent, BatteryLevel and
// to_string(DriverState): roomba/robot_port.hpp.

class Driver : public RobotPort {
 public:
  // `clock` must outlive the driver; `link` is the controller's end.
  Driver(const Clock& clock, std::unique_ptr<Transport> link, DriverConfig config);
  ~Driver() override;  // best effort: tells the robot to stop
  Driver(const Driver&) = delete;
  Driver& operator=(const Driver&) = delete;

  // Does all the work: reads replies, integrates odometry, runs the step
  // controller, sends commands and the next sensor request, checks the
  // watchdogs. Never blocks.
  void poll();

  // Queues a step; throws std::invalid_argument for a non-finite amount or a
  // speed outside (0, 500] mm/s. In the Failed state the step fails at once
  // (a Failed event). Positive angles turn counter-clockwise (the whole
  // amount, also beyond half a turn); negative distances drive backwards.
  // For a rotation the speed is the wheel speed.
  StepId enqueue_rotate(double radians, double speed_mm_s) override;
  StepId enqueue_translate(double inches, double speed_mm_s) override;

  void cancel_all() override;  // ramped stop; current and queued steps end Cancelled
  void stop_now() override;    // DRIVE 0 now; current and queued steps end Cancelled
  void pause() override;       // ramped stop, queue and current step kept
  void resume() override;
  // Caps every commanded wheel speed from now on (mm/s, 0 stops); applied
  // at once, no ramp (it is the agent's last-line safety filter).
  void set_speed_limit(double mm_s) override;
  double speed_limit() const override;

  // Odometry pose estimate (arena inches / radians).
  Pose2 pose() const override;
  // Each wheel's travel since the driver started, as odometry measured it
  // (after the calibration scales): the raw data of an odometry calibration.
  using WheelTravel = roomba::WheelTravel;
  WheelTravel wheel_travel() const;
  const DriverConfig& config() const { return config_; }
  // Re-anchors odometry to an outside (camera) pose. While steps run their
  // goals stay where they are in the arena, so the next control update
  // corrects toward them; when idle, the next steps start from `p`.
  void reset_pose(const Pose2& p) override;

  std::vector<StepEvent> drain_events() override;
  std::vector<DriverEvent> drain_driver_events() override;

  // The command lease (config.command_lease_s > 0): every step, resume()
  // and renew_lease() grants the drive command another lease; when it runs
  // out while the robot has steps, poll() (or check_watchdog(), from a
  // watchdog thread) stops the robot, cancels its steps ("command lease
  // expired") and reports a DriverEvent::WatchdogStop. Only the control
  // loop may renew it: a thread that renews on its own defeats it.
  void renew_lease();
  // From the last sensor sample with packets 25 and 26.
  std::optional<BatteryLevel> battery() const override;

  DriverState state() const override;
  std::string failure_reason() const override;
  std::size_t pending_steps() const override;  // current + queued
  // After a failure: forget it and redo the handshake (false when the link is gone).
  bool restart();
  // Failed because the link or the robot's answers were lost (device
  // unplugged, peer closed, robot silent): reopening the device may help.
  bool link_lost() const;
  // A re-plugged device: takes the new link and redoes the handshake, which
  // ends with the wheels commanded to 0 (the stop, retried); a
  // DriverEvent::LinkRestored when it completes. Odometry keeps its pose.
  void reconnect(std::unique_ptr<Transport> link);

  // Last sensor values (battery, bumps, mode, ...), for telemetry.
  SensorFrame sensors() const;
  struct Counters {
    long replies = 0;
    long corrupt_replies = 0;
    long stray_bytes = 0;
    long commands = 0;
    long lease_stops = 0;  // WatchdogStop events so far
    long stop_retries = 0;  // stops sent again to a lost robot
  };
  Counters counters() const;

  // Real time: called from another thread (see DriverWatchdog) to stop the
  // robot and fail when poll() has not been called for controller_timeout_s
  // while the wheels turn, and to stop it when its command lease ran out;
  // true if it did. poll() makes the same checks.
  bool check_watchdog();

 private:
  struct ActiveStep {
    StepId id;
    bool started = false;
    StepGoal target;  // goal and remaining_turn set when it starts
  };
  enum class Phase { Run, Settle };

  StepId enqueue(bool rotate, double amount, double speed_mm_s);
  void handshake_step(double now);
  void read_link(double now);
  bool check_controller_silence(double now);
  bool check_lease(double now);
  // Sensors, odometry and hazards of one sample; false when it stopped the step.
  bool apply_sample(double now, const SensorFrame& frame);
  bool stop_for_hazard(double now, const SensorFrame& frame);
  // control(): the named steps of one controller update.
  void control(double now);
  double control_interval(double now);
  bool stand_if_nothing_to_do(double now);
  bool settle(double now, ActiveStep& s);
  void drive(double now, const ActiveStep& s, double dt);
  void apply(double now, const WheelCommand& c);
  void start_step(double now, ActiveStep& s);
  void finish_step(double now, StepEvent::Kind kind, const std::string& reason);
  void cancel_queue(double now, const std::string& reason);
  void command_wheels(double now, double left_mm_s, double right_mm_s);
  void send(const Bytes& b);
  void flush(double now);
  // LinkLost: the link or the robot's answers are gone (a DriverEvent, the
  // robot may still be moving); Robot: the robot or the watchdog said stop.
  enum class Failure { Robot, LinkLost };
  void fail(double now, const std::string& reason, Failure kind = Failure::Robot);
  void send_stop();  // wheels 0 and the sensor stream off, straight onto the link
  void retry_stop(double now);
  void emit(StepEvent::Kind kind, const ActiveStep& s, double now, double residual, double lateral,
            const std::string& reason);

  using Lock = std::lock_guard<std::mutex>;
  mutable std::mutex mutex_;  // every public call; uncontended unless a watchdog thread runs
  const Clock& clock_;
  std::unique_ptr<Transport> link_;
  DriverConfig config_;
  RobotGeometry geometry_;
  std::unique_ptr<SensorLink> sensor_link_;
  Odometry odometry_;
  StepController controller_;

  DriverState state_ = DriverState::Starting;
  std::string failure_;
  int handshake_index_ = 0;
  double last_mode_command_s_ = -1e9;

  Pose2 ref_;  // where the finished steps should have left the robot
  std::deque<ActiveStep> steps_;
  StepId next_id_ = 1;
  std::vector<StepEvent> events_;
  Phase phase_ = Phase::Run;
  double settle_start_s_ = 0;
  int settle_retries_ = 0;
  // A ramped stop in progress, and what follows once the robot stands.
  enum class RampedStop { None, ThenPause, ThenCancel };
  RampedStop ramped_stop_ = RampedStop::None;
  double speed_limit_;

  WheelState wheels_;  // last command (ramp speed, wheel speeds as sent)
  double last_command_s_ = -1e9;
  double last_control_s_ = -1;
  double last_motion_mm_ = 0;  // wheel motion in the last odometry sample(s)

  Bytes out_;
  double out_blocked_since_s_ = -1;
  double last_poll_s_ = -1;
  SensorFrame sensors_;
  long commands_ = 0;
  double lease_until_s_ = 0;  // command_lease_s > 0: drive commands expire then
  long lease_stops_ = 0;
  std::vector<DriverEvent> driver_events_;
  bool link_was_lost_ = false;  // a LinkRestored is due when the handshake completes
  double next_stop_retry_s_ = 0;
  long stop_retries_ = 0;
};

}  // namespace mint::roomba
