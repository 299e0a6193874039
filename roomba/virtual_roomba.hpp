#pragma once
// A protocol-accurate virtual Roomba: reads SCI or OI commands from its end
// of a byte link (pty master, socket), runs the mode state machine, drives a
// differential-drive body with a seeded noise model, and answers sensor
// requests and OI streams byte for byte.
//
// Time: service() advances the robot to clock.now() in fixed physics steps,
// then executes the bytes waiting on the link and sends every reply or
// stream frame that is due by then. It never blocks or sleeps, so with a
// mint::VirtualClock a run is a pure function of the seed and of the
// sequence of (clock time, bytes) it is given. All state is in the object:
// any number of robots can share a process.
//
// Design choices where the specifications are silent (reference §5):
// commands not accepted in the current mode have their data bytes consumed
// and are ignored; a mode change arriving within 20 ms of the previous one
// waits (with everything behind it) until the 20 ms have passed (the spec
// asks clients to wait; real clients send START and SAFE back to back);
// radius 0 and radii beyond +-2000 drive straight; velocities are clamped to +-500;
// distance and angle keep their fractions between reads and saturate.
#include <cstdint>
#include <deque>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "mint/clock.hpp"
#include "mint/geometry.hpp"
#include "roomba/codec.hpp"
#include "roomba/transport.hpp"
#include "roomba/types.hpp"

namespace mint::roomba {

// How the virtual robot differs from an ideal one. Defaults are calibrated
// so that open-loop straight moves with hard starts reproduce the shape of
// the thesis' Table 4 (mint-bench-roomba prints the comparison).
struct NoiseParams {
  // Motor speed controller: wheels run slow under load (mean gain error),
  // per-wheel systematic gain error (1 sigma, fraction; drawn once per robot) and a slowly wandering error (1 sigma,
  // fraction, correlation time). The encoders see both.
  double wheel_gain_mean = -0.02;
  double wheel_gain_sigma = 0.01;
  double wheel_jitter_sigma = 0.01;
  double wheel_jitter_time_s = 0.5;
  // Sustained-load droop (battery sag, warm motors): after t seconds of
  // continuous driving the wheels run slower by droop_max * (1 - exp(-t /
  // droop_time_s)); at rest the load decays with droop_rest_s. Seen by the
  // encoders. It gives Table 4's losses that grow with the duration.
  double droop_max = 0.10;
  double droop_time_s = 5.0;
  double droop_rest_s = 5.0;
  // Tyre wear: the effective wheel diameter and wheelbase differ from the
  // nominal ones the firmware's odometry assumes (1 sigma, fraction). The
  // encoders do not see this.
  double wheel_diameter_sigma = 0.002;
  double wheelbase_sigma = 0.005;
  // Wheels track their commanded speed at most this fast.
  double motor_accel_mm_s2 = 1000.0;
  // Traction: a wheel speeding up (acceleration smoothed over
  // traction_time_s) faster than grip(v) = grip_accel /
  // (1 + (v / grip_speed)^2) breaks loose; its slip ratio grows by
  // slip_gain * (excess / 1000 mm/s^2) * (v / 100 mm/s) per second and
  // recovers with time constant slip_recovery_s * (1 + (v /
  // slip_recovery_speed)^2), so slip grows with speed and lasts longer at
  // speed. The body loses the slipped distance; the encoders do not see it.
  double traction_time_s = 0.05;
  double grip_accel_mm_s2 = 400.0;
  double grip_speed_mm_s = 200.0;
  double slip_gain = 2.5;
  double slip_recovery_s = 8.0;
  double slip_recovery_speed_mm_s = 100.0;
  double slip_max = 0.6;
  double slip_spread = 0.1;  // per-wheel variation of slip_gain (fraction, 1 sigma)
  // Commanded wheel speeds at or below this do not turn the wheel.
  double deadband_mm_s = 10.0;

  // A robot that does exactly what it is told (for protocol tests).
  static NoiseParams ideal();
};

struct VirtualRoombaConfig {
  Protocol protocol = Protocol::Sci;
  Pose2 start;  // arena inches / radians
  unsigned seed = 1;
  NoiseParams noise;
  double physics_step_s = 0.005;
  // Replies leave after processing time plus their transmission time at
  // this baud rate (0 = the protocol's default).
  int baud = 0;
  double processing_delay_s = 0.001;
  double sensor_update_period_s = 0.015;  // replies and stream frames at most this often
  // Walls around the floor (arena inches, x in [0, walls_in.x], y in
  // [0, walls_in.y]); none when either is 0. A body that would cross one
  // stops against it (the wheels keep turning and slip, as a Roomba pushing
  // a wall does) and its bumper on that side is pressed while it pushes.
  Point2 walls_in{0, 0};
  double body_radius_in = 6.7;  // the Roomba's bumper ring
};

class VirtualRoomba {
 public:
  // `clock` must outlive the robot; `link` is the robot's end of the byte link.
  VirtualRoomba(const Clock& clock, std::unique_ptr<Transport> link, VirtualRoombaConfig config);

  // Advances to clock.now(), executes waiting commands, sends due replies.
  void service();

  // Ground truth for the virtual testbed (cameras); never for the driver.
  Pose2 true_pose() const { return pose_; }
  Mode mode() const { return mode_; }
  Protocol protocol() const { return config_.protocol; }
  // Commanded wheel speeds after mode rules and clamping (mm/s).
  double commanded_left_mm_s() const { return wheel_[0].commanded; }
  double commanded_right_mm_s() const { return wheel_[1].commanded; }
  bool moving() const;
  int baud() const { return baud_; }

  // Environment the testbed (or a test) imposes on the robot.
  void set_bumpers(bool left, bool right);
  // Against a wall (config.walls_in) this physics step; bumpers say which side.
  bool at_wall() const { return wall_bumps_ != 0; }
  void set_wheel_drop(bool dropped);  // e.g. lifted off the floor
  void set_cliff(bool cliff);
  // Held in place (stuck wheels on a cable, an obstacle no camera sees): the
  // wheels turn and the encoders count, the body does not move.
  void set_held(bool held) { held_ = held; }
  // Battery charge (mAh, clamped to [0, capacity]); it drains from there.
  void set_battery_charge(double mah);
  // Buttons held down, as the protocol's packet 18 encodes them (SCI: b0
  // max, b1 clean, b2 spot, b3 power; 500/600: b0 clean, b1 spot, b2 dock, ...).
  void set_buttons(std::uint8_t bits) { buttons_ = bits; }

  // Cuts the link (a pulled cable): the robot keeps moving as last told.
  void sever_link() { link_.reset(); }
  bool link_lost() const { return !link_; }
  const std::string& link_error() const { return link_error_; }

  struct Stats {
    long commands = 0;               // complete commands executed or ignored
    long ignored_in_mode = 0;        // rejected by the mode rules
    long deferred_mode_changes = 0;  // waits for the 20 ms after a mode change
    long overrun_commands = 0;       // dropped: too many waiting
    long unknown_bytes = 0;
    long invalid_commands = 0;
    long replies = 0;
    long stream_frames = 0;
  };
  const Stats& stats() const { return stats_; }

 private:
  struct Wheel {
    double commanded = 0;  // mm/s from DRIVE / DRIVE_DIRECT
    double gain = 1;       // systematic motor error
    double jitter = 0;     // wandering motor error
    double diameter = 1;   // effective / nominal
    double slip_gain = 2.5;
    double speed = 0;           // actual wheel surface speed, mm/s
    double slip = 0;            // slip ratio, 0 = full traction
    double felt_accel = 0;      // speed-up the tyre feels (smoothed), mm/s^2
    double encoder_counts = 0;  // OI: cumulative, fractional
  };
  struct PendingReply {
    double due_s;
    std::vector<std::uint8_t> ids;
  };

  void step_physics(double dt);
  // Moves the body by (dx, dy) unless that takes it through a wall; sets wall_bumps_.
  void move_within_walls(double dx, double dy);
  double distance_to_walls() const;  // centre to the nearest wall
  void execute(const ParsedCommand& c);
  bool accepted_in_mode(std::uint8_t opcode) const;
  void change_mode(Mode m);
  void stop_wheels();
  void set_drive(int velocity, int radius);
  void set_drive_direct(int right, int left);
  void send(const Bytes& bytes);
  void query_list(const ParsedCommand& c);
  void start_stream(const ParsedCommand& c, double now);
  void queue_reply(std::vector<std::uint8_t> ids, std::size_t reply_bytes);
  SensorFrame snapshot(const std::vector<std::uint8_t>& ids);  // reads (and clears) distance/angle
  void send_due_output();

  const Clock& clock_;
  std::unique_ptr<Transport> link_;
  VirtualRoombaConfig config_;
  RobotGeometry geometry_;
  double wheelbase_mm_;  // effective
  std::mt19937_64 rng_;
  CommandParser parser_;
  std::string link_error_;

  double physics_time_s_;
  double last_mode_change_s_ = -1.0;
  Mode mode_ = Mode::Off;
  Pose2 pose_;
  Wheel wheel_[2];  // left, right
  int baud_;

  // Sensor state.
  double distance_acc_mm_ = 0, angle_acc_ = 0;  // since last read (angle in the protocol's unit)
  std::uint8_t bumps_drops_ = 0;
  std::uint8_t wall_bumps_ = 0;  // pressed by a wall, on top of set_bumpers
  bool cliff_ = false;
  std::uint8_t buttons_ = 0;
  int requested_velocity_ = 0, requested_radius_ = 0;
  double charge_mah_ = 2500.0;
  bool held_ = false;
  double load_s_ = 0;  // continuous driving time (decays at rest)
  std::uint8_t song_number_ = 0;

  std::deque<ParsedCommand> deferred_;  // parsed, not yet executed
  std::deque<PendingReply> replies_;
  double last_output_s_ = -1.0;
  std::vector<std::uint8_t> stream_ids_;
  bool stream_paused_ = false;
  double next_stream_s_ = 0;
  Stats stats_;
};

}  // namespace mint::roomba
