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
#include <string>
#include <vector>

#include "mint/clock.hpp"
#include "mint/geometry.hpp"
#include "roomba/codec.hpp"
#include "roomba/robot_port.hpp"
#include "roomba/sensors.hpp"
#include "roomba/transport.hpp"
#include "roomba/odometry_calibration.hpp"
#include "roomba/types.hpp"

namespace mint::roomba {

struct DriverConfig {
  Protocol protocol = Protocol::Sci;
  bool full_mode = false;  // safe mode (the robot stops itself on cliffs and wheel drops) unless set
  // OI only: odometry from a sensor stream (a frame every 15 ms) instead of
  // one QUERY_LIST per poll period.
  bool oi_stream = false;
  Pose2 initial_pose;            // odometry starts here (arena inches / radians)
  OdometryCalibration odometry;  // tyre wear measured against the camera (nominal: none)

  double poll_period_s = 0.025;       // one sensor request and control update per period
  double reply_timeout_s = 0.1;       // robot silent this long: failure
  double write_timeout_s = 0.1;       // bytes the link would not take for this long: failure
  double controller_timeout_s = 0.5;  // poll() gap while moving: stop and failure
  double mode_command_gap_s = 0.05;   // between START / CONTROL / SAFE / FULL (spec: >= 20 ms)
  int max_corrupt_replies = 3;        // bad or short replies in a row before the link counts as broken

  double accel_mm_s2 = 150.0;    // ramp up: below the wheels' grip, so no start slip
  double decel_mm_s2 = 250.0;    // ramp down near the target
  double min_speed_mm_s = 20.0;  // slowest commanded speed (the robot ignores |v| <= 10)
  double max_speed_mm_s = 500.0;
  double position_tolerance_in = 0.04;
  double angle_tolerance_rad = 0.003;    // SCI: at least 0.6 of its angle resolution (0.0047 rad)
  double max_turn_rate_rad_s = 0.35;     // steering authority while translating
  double heading_gain_per_s = 2.0;       // heading error -> turn rate
  double cross_track_gain_per_in = 0.3;  // lateral offset -> heading correction (rad per inch, atan-limited)
  double settle_timeout_s = 0.3;         // after a stop: wait this long at most for the wheels to stand still
};

// DriverState, StepId and to_string(DriverState): roomba/robot_port.hpp.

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
  struct WheelTravel {
    double left_mm = 0;
    double right_mm = 0;
  };
  WheelTravel wheel_travel() const;
  const DriverConfig& config() const { return config_; }
  // Re-anchors odometry to an outside (camera) pose. While steps run their
  // goals stay where they are in the arena, so the next control update
  // corrects toward them; when idle, the next steps start from `p`.
  void reset_pose(const Pose2& p) override;

  // Step events since the last call, oldest first.
  std::vector<StepEvent> drain_events();

  DriverState state() const override;
  std::string failure_reason() const override;
  std::size_t pending_steps() const override;  // current + queued
  // After a failure: forget it and redo the handshake (false when the link is gone).
  bool restart();

  // Last sensor values (battery, bumps, mode, ...), for telemetry.
  SensorFrame sensors() const;
  struct Counters {
    long replies = 0;
    long corrupt_replies = 0;
    long stray_bytes = 0;
    long commands = 0;
  };
  Counters counters() const;

  // Real time: called from another thread (see DriverWatchdog) to stop the
  // robot and fail when poll() has not been called for controller_timeout_s
  // while the wheels turn; true if it did. poll() makes the same check.
  bool check_watchdog();

 private:
  struct ActiveStep {
    StepId id;
    bool rotate;
    double amount;
    double speed_mm_s;
    bool started = false;
    Pose2 goal;                 // where the step should leave the robot (absolute)
    double remaining_turn = 0;  // rotate: radians still to turn (odometry)
  };
  enum class Phase { Run, Settle };

  StepId enqueue(bool rotate, double amount, double speed_mm_s);
  void handshake_step(double now);
  void read_link(double now);
  bool check_controller_silence(double now);
  void reject_reply(double now, const std::string& why);
  // Odometry and hazards of one sensor sample; false when it stopped the step.
  bool apply_sample(double now, const SensorFrame& frame);
  bool streaming() const { return config_.protocol == Protocol::Oi && config_.oi_stream; }
  void integrate(double distance_mm, double dtheta_rad);
  void control(double now);
  void start_step(double now, ActiveStep& s);
  void finish_step(double now, StepEvent::Kind kind, const std::string& reason);
  void cancel_queue(double now, const std::string& reason);
  void command_wheels(double now, double left_mm_s, double right_mm_s);
  void send(const Bytes& b);
  void flush(double now);
  void send_request(double now);
  void fail(double now, const std::string& reason);
  void emit(StepEvent::Kind kind, const ActiveStep& s, double now, double residual, double lateral,
            const std::string& reason);
  double step_residual(const ActiveStep& s, double* lateral) const;

  using Lock = std::lock_guard<std::mutex>;
  mutable std::mutex mutex_;  // every public call; uncontended unless a watchdog thread runs
  const Clock& clock_;
  std::unique_ptr<Transport> link_;
  DriverConfig config_;
  RobotGeometry geometry_;

  DriverState state_ = DriverState::Starting;
  std::string failure_;
  int handshake_index_ = 0;
  double last_mode_command_s_ = -1e9;

  Pose2 pose_;  // odometry estimate
  Pose2 ref_;   // where the finished steps should have left the robot
  std::deque<ActiveStep> steps_;
  StepId next_id_ = 1;
  std::vector<StepEvent> events_;
  Phase phase_ = Phase::Run;
  double settle_start_s_ = 0;
  bool stop_requested_ = false;  // ramped stop in progress (pause / cancel)
  bool cancel_after_stop_ = false;
  double speed_limit_;
  double angle_tolerance_;  // effective (protocol resolution)

  double cmd_left_ = 0, cmd_right_ = 0;  // last commanded wheel speeds
  double cmd_speed_ = 0;                 // signed travel / wheel speed magnitude of the ramp
  double last_command_s_ = -1e9;
  double last_control_s_ = -1;
  double last_motion_mm_ = 0;  // wheel motion in the last odometry sample
  WheelTravel wheel_travel_;

  Bytes out_;
  double out_blocked_since_s_ = -1;
  Bytes in_;
  bool request_outstanding_ = false;
  std::size_t expected_reply_ = 0;
  double request_sent_s_ = -1e9;
  double last_sample_s_ = -1e9;  // last good reply or stream frame
  double quiet_until_s_ = -1e9;  // no request before this (resynchronising)
  StreamParser stream_parser_;
  double last_poll_s_ = -1;
  int corrupt_in_row_ = 0;
  bool have_encoders_ = false;
  bool odometry_baseline_ = true;
  int settle_retries_ = 0;
  std::int32_t last_left_counts_ = 0, last_right_counts_ = 0;
  SensorFrame sensors_;
  Counters counters_;
};

}  // namespace mint::roomba
