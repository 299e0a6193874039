#include "roomba/virtual_roomba.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "roomba/packets.hpp"

namespace mint::roomba {
namespace {

constexpr double kModeChangeGapS = 0.020;  // [SCI p.3]
constexpr double kBatteryCapacityMah = 2700.0;
constexpr std::size_t kMaxPendingCommands = 1024;
constexpr double kWallReleaseIn = 0.05;  // the bumper springs back this far from the wall  // parsed, waiting behind a mode change

bool is_mode_change(Protocol p, std::uint8_t opcode) {
  switch (opcode) {
    case op::kStart:
    case op::kBaud:
    case op::kControl:
    case op::kSafe:
    case op::kFull:
    case op::kPower:
    case op::kSpot:
    case op::kClean:
    case op::kMax:
      return true;
    case op::kReset:
    case op::kStop:
    case op::kForceSeekingDock:
      return p == Protocol::Oi;
    default:
      return false;
  }
}

std::int16_t s16(const Bytes& d, std::size_t i) {
  return static_cast<std::int16_t>(static_cast<std::uint16_t>((d[i] << 8) | d[i + 1]));
}

// Reads an accumulator as the robot reports it: rounded, saturated, the
// unreported fraction kept for the next read (lost when saturated).
std::int32_t read_and_clear(double& acc, std::uint8_t id) {
  const double rounded = std::round(acc);
  const std::int32_t v = saturate(id, rounded);
  if (v != rounded) {
    acc = 0;
  } else {
    acc -= v;
  }
  return v;
}

}  // namespace

NoiseParams NoiseParams::ideal() {
  NoiseParams n;
  n.wheel_gain_mean = 0;
  n.wheel_gain_sigma = 0;
  n.wheel_jitter_sigma = 0;
  n.droop_max = 0;
  n.wheel_diameter_sigma = 0;
  n.wheelbase_sigma = 0;
  n.motor_accel_mm_s2 = 1e9;
  n.slip_gain = 0;
  n.slip_spread = 0;
  n.deadband_mm_s = 0;
  return n;
}

VirtualRoomba::VirtualRoomba(const Clock& clock, std::unique_ptr<Transport> link, VirtualRoombaConfig config)
    : clock_(clock),
      link_(std::move(link)),
      config_(config),
      geometry_(geometry_of(config.protocol)),
      wheelbase_mm_(geometry_.wheelbase_mm),
      rng_(config.seed),
      parser_(config.protocol),
      physics_time_s_(clock.now()),
      pose_(config.start),
      baud_(config.baud > 0 ? config.baud : geometry_.default_baud) {
  if (!(config_.physics_step_s > 0)) throw std::invalid_argument("virtual Roomba: physics_step_s must be > 0");
  const NoiseParams& n = config_.noise;
  std::normal_distribution<double> unit(0.0, 1.0);
  for (Wheel& w : wheel_) {
    w.gain = 1.0 + n.wheel_gain_mean + n.wheel_gain_sigma * unit(rng_);
    w.diameter = 1.0 + n.wheel_diameter_sigma * unit(rng_);
    w.slip_gain = std::max(0.0, n.slip_gain * (1.0 + n.slip_spread * unit(rng_)));
  }
  wheelbase_mm_ *= 1.0 + n.wheelbase_sigma * unit(rng_);
}

bool VirtualRoomba::moving() const {
  return wheel_[0].speed != 0 || wheel_[1].speed != 0 || wheel_[0].commanded != 0 || wheel_[1].commanded != 0;
}

void VirtualRoomba::set_bumpers(bool left, bool right) {
  bumps_drops_ = static_cast<std::uint8_t>((bumps_drops_ & ~(kBumpLeft | kBumpRight)) | (left ? kBumpLeft : 0) |
                                           (right ? kBumpRight : 0));
}

void VirtualRoomba::set_wheel_drop(bool dropped) {
  const std::uint8_t bits =
      kWheelDropLeft | kWheelDropRight | (config_.protocol == Protocol::Sci ? kWheelDropCaster : 0);
  bumps_drops_ = static_cast<std::uint8_t>(dropped ? (bumps_drops_ | bits) : (bumps_drops_ & ~bits));
}

void VirtualRoomba::set_cliff(bool cliff) { cliff_ = cliff; }

void VirtualRoomba::set_battery_charge(double mah) {
  if (!std::isfinite(mah)) throw std::invalid_argument("battery charge must be a number of mAh");
  charge_mah_ = std::clamp(mah, 0.0, kBatteryCapacityMah);
}

void VirtualRoomba::service() {
  const double now = clock_.now();
  const double h = config_.physics_step_s;
  while (physics_time_s_ + h <= now + 1e-12) {
    step_physics(h);
    physics_time_s_ += h;
  }
  if (link_) {
    try {
      std::vector<ParsedCommand> parsed;
      std::uint8_t buf[512];
      for (std::size_t got; (got = link_->read_some(buf, sizeof buf)) > 0;) parser_.feed(buf, got, parsed);
      for (ParsedCommand& c : parsed) {
        if (deferred_.size() >= kMaxPendingCommands) {
          ++stats_.overrun_commands;  // like a UART FIFO overrun: dropped
          continue;
        }
        deferred_.push_back(std::move(c));
      }
    } catch (const TransportError& e) {
      link_error_ = e.what();
      link_.reset();
    }
  }
  // A mode change keeps the robot busy for 20 ms; what follows waits.
  while (!deferred_.empty()) {
    const ParsedCommand& c = deferred_.front();
    if (c.kind == ParsedCommand::Kind::Complete && is_mode_change(config_.protocol, c.opcode) &&
        last_mode_change_s_ >= 0 && now < last_mode_change_s_ + kModeChangeGapS) {
      ++stats_.deferred_mode_changes;
      break;
    }
    execute(c);
    deferred_.pop_front();
  }
  send_due_output();
}

void VirtualRoomba::step_physics(double dt) {
  const NoiseParams& n = config_.noise;
  std::normal_distribution<double> unit(0.0, 1.0);
  double encoder_mm[2], body_mm[2];
  const bool driving = wheel_[0].commanded != 0 || wheel_[1].commanded != 0;
  load_s_ = driving ? load_s_ + dt : load_s_ * std::exp(-dt / n.droop_rest_s);
  const double droop = n.droop_max * (1.0 - std::exp(-load_s_ / n.droop_time_s));
  for (int i = 0; i < 2; ++i) {
    Wheel& w = wheel_[i];
    // Slowly wandering speed error (Ornstein-Uhlenbeck): the motor controller
    // drifts, it does not rattle.
    if (n.wheel_jitter_sigma > 0)
      w.jitter += -w.jitter * dt / n.wheel_jitter_time_s +
                  n.wheel_jitter_sigma * std::sqrt(2.0 * dt / n.wheel_jitter_time_s) * unit(rng_);
    const double target =
        std::abs(w.commanded) <= n.deadband_mm_s ? 0.0 : w.commanded * w.gain * (1.0 + w.jitter) * (1.0 - droop);
    const double prev = w.speed;
    const double max_delta = n.motor_accel_mm_s2 * dt;
    w.speed = prev + std::clamp(target - prev, -max_delta, max_delta);
    const double v = std::abs(w.speed);
    // The tyre feels the acceleration smoothed over the body's compliance,
    // so a staircase of small speed steps counts as its mean slope.
    const double speed_up = w.speed * prev >= 0 ? (v - std::abs(prev)) / dt : 0.0;
    w.felt_accel += (speed_up - w.felt_accel) * std::min(1.0, dt / n.traction_time_s);
    const double grip = n.grip_accel_mm_s2 / (1.0 + std::pow(v / n.grip_speed_mm_s, 2));
    if (w.felt_accel > grip) {  // slip sets in gradually past the grip limit
      const double excess = (w.felt_accel - grip) / 1000.0;
      w.slip += w.slip_gain * excess * excess * (v / 100.0) * dt;
    }
    const double tau = n.slip_recovery_s * (1.0 + std::pow(v / n.slip_recovery_speed_mm_s, 2));
    w.slip = v < 1.0 ? 0.0 : std::clamp(w.slip - w.slip * dt / tau, 0.0, n.slip_max);
    encoder_mm[i] = w.speed * dt;
    body_mm[i] = held_ ? 0.0 : encoder_mm[i] * w.diameter * (1.0 - w.slip);
    if (geometry_.mm_per_count > 0)  // counts follow the commanded direction [OI600 p.30]
      w.encoder_counts += std::abs(encoder_mm[i]) / geometry_.mm_per_count * (w.commanded < 0 ? -1.0 : 1.0);
  }
  // Ground truth from what the tyres did on the floor.
  const double d_center = (body_mm[0] + body_mm[1]) / 2.0;
  const double d_theta = (body_mm[1] - body_mm[0]) / wheelbase_mm_;
  const double mid = pose_.theta + d_theta / 2.0;
  move_within_walls(d_center * std::cos(mid) / kMmPerInch, d_center * std::sin(mid) / kMmPerInch);
  pose_.theta = wrap_angle(pose_.theta + d_theta);
  // Odometry from what the wheels did, with the firmware's nominal geometry.
  distance_acc_mm_ += (encoder_mm[0] + encoder_mm[1]) / 2.0;
  if (config_.protocol == Protocol::Sci)
    angle_acc_ += (encoder_mm[1] - encoder_mm[0]) / 2.0;
  else
    angle_acc_ += (encoder_mm[1] - encoder_mm[0]) / geometry_.wheelbase_mm * 180.0 / kPi;
  const double current_ma = 150.0 + 0.8 * (std::abs(wheel_[0].speed) + std::abs(wheel_[1].speed));
  charge_mah_ = std::max(0.0, charge_mah_ - current_ma * dt / 3600.0);
  // Safe mode: a wheel drop, or a cliff while driving, stops the robot and
  // reverts to passive [SCI p.3].
  const bool drop = (bumps_drops_ & (kWheelDropLeft | kWheelDropRight | kWheelDropCaster)) != 0;
  if (mode_ == Mode::Safe && (drop || (cliff_ && driving))) change_mode(Mode::Passive);
}

void VirtualRoomba::move_within_walls(double dx, double dy) {
  const Point2 walls = config_.walls_in;
  if (walls.x <= 0 || walls.y <= 0) {
    pose_.x += dx;
    pose_.y += dy;
    return;
  }
  const double r = config_.body_radius_in;
  // The walls pushed against, as an outward normal (a corner: both).
  Point2 normal{0, 0};
  const double nx = pose_.x + dx, ny = pose_.y + dy;
  if (nx > walls.x - r && dx >= 0) normal.x = 1;
  if (nx < r && dx <= 0) normal.x = -1;
  if (ny > walls.y - r && dy >= 0) normal.y = 1;
  if (ny < r && dy <= 0) normal.y = -1;
  if (normal.x == 0 && normal.y == 0) {
    pose_.x = nx;
    pose_.y = ny;
    if (wall_bumps_ && distance_to_walls() > r + kWallReleaseIn) wall_bumps_ = 0;
    return;
  }
  // Blocked: a Roomba pressing a wall does not slide along it (the bumper's
  // friction holds it); it only turns.
  const double wall_dir = std::atan2(normal.y, normal.x);
  const double rel = wrap_angle(wall_dir - pose_.theta);  // > 0: the wall is on its left
  const bool ahead = std::cos(rel) > 0;
  // The bumper covers the front half: a wall behind (backing into it) presses nothing.
  std::uint8_t bits = 0;
  if (ahead) bits = std::abs(rel) < kPi / 8 ? (kBumpLeft | kBumpRight) : (rel > 0 ? kBumpLeft : kBumpRight);
  wall_bumps_ = bits;
}

double VirtualRoomba::distance_to_walls() const {
  const Point2 walls = config_.walls_in;
  return std::min({pose_.x, pose_.y, walls.x - pose_.x, walls.y - pose_.y});
}

bool VirtualRoomba::accepted_in_mode(std::uint8_t opcode) const {
  if (mode_ == Mode::Off) return opcode == op::kStart;
  const bool active = mode_ == Mode::Safe || mode_ == Mode::Full;
  if (config_.protocol == Protocol::Sci) {
    switch (opcode) {
      case op::kStart:
      case op::kBaud:
      case op::kSong:
      case op::kSensors:
      case op::kForceSeekingDock:
        return true;
      case op::kControl:
        return mode_ == Mode::Passive;
      case op::kSafe:
        return mode_ == Mode::Full;
      case op::kFull:
        return mode_ == Mode::Safe;
      default:
        return active;  // POWER, SPOT, CLEAN, MAX, DRIVE, MOTORS, LEDS, PLAY
    }
  }
  switch (opcode) {  // OI [OI600 pp.8-22]
    case op::kDrive:
    case op::kMotors:
    case op::kLeds:
    case op::kPlay:
    case op::kPwmMotors:
    case op::kDriveDirect:
    case op::kDrivePwm:
    case 162:
    case 163:
    case 164:
    case 165:
      return active;
    default:
      return true;
  }
}

void VirtualRoomba::change_mode(Mode m) {
  if (m == Mode::Passive || m == Mode::Off) stop_wheels();
  if (m == Mode::Off) {
    stream_ids_.clear();
    replies_.clear();
  }
  mode_ = m;
}

void VirtualRoomba::stop_wheels() {
  wheel_[0].commanded = wheel_[1].commanded = 0;
  requested_velocity_ = requested_radius_ = 0;
}

void VirtualRoomba::set_drive(int velocity, int radius) {
  const double v = std::clamp(velocity, -kMaxVelocityMmS, kMaxVelocityMmS);
  requested_velocity_ = static_cast<int>(v);
  requested_radius_ = radius;
  const double half = geometry_.wheelbase_mm / 2.0;  // the firmware's nominal geometry
  double left = v, right = v;
  if (radius == kRadiusSpinCcw) {
    left = -v;
  } else if (radius == kRadiusSpinCw) {
    right = -v;
  } else if (radius != 0 && std::abs(radius) <= kMaxRadiusMm) {
    left = v * (radius - half) / radius;
    right = v * (radius + half) / radius;
  }  // else: 0x8000, 0x7FFF, 0 and out-of-range radii drive straight
  const double limit = kMaxVelocityMmS;
  wheel_[0].commanded = std::clamp(left, -limit, limit);
  wheel_[1].commanded = std::clamp(right, -limit, limit);
}

void VirtualRoomba::set_drive_direct(int right, int left) {
  wheel_[1].commanded = std::clamp(right, -kMaxVelocityMmS, kMaxVelocityMmS);
  wheel_[0].commanded = std::clamp(left, -kMaxVelocityMmS, kMaxVelocityMmS);
  requested_velocity_ = static_cast<int>((wheel_[0].commanded + wheel_[1].commanded) / 2);
  requested_radius_ = 0;
}

void VirtualRoomba::execute(const ParsedCommand& c) {
  if (c.kind == ParsedCommand::Kind::Unknown) {
    ++stats_.unknown_bytes;
    return;
  }
  if (c.kind == ParsedCommand::Kind::Invalid) {
    ++stats_.invalid_commands;
    return;
  }
  ++stats_.commands;
  if (!accepted_in_mode(c.opcode)) {
    ++stats_.ignored_in_mode;
    return;
  }
  const Protocol p = config_.protocol;
  const double now = clock_.now();
  const Mode before = mode_;
  const int baud_before = baud_;
  switch (c.opcode) {
    case op::kStart:
      change_mode(Mode::Passive);
      break;
    case op::kReset:
    case op::kStop:
      change_mode(Mode::Off);
      break;
    case op::kBaud: {
      const int rate = baud_of_code(c.data[0]);
      if (rate > 0) baud_ = rate;
      if (p == Protocol::Sci) change_mode(Mode::Passive);
      break;
    }
    case op::kControl:
    case op::kSafe:
      change_mode(Mode::Safe);
      break;
    case op::kFull:
      change_mode(Mode::Full);
      break;
    case op::kPower:
    case op::kSpot:
    case op::kClean:
    case op::kMax:
      change_mode(Mode::Passive);
      break;
    case op::kForceSeekingDock:
      if (p == Protocol::Oi) change_mode(Mode::Passive);
      break;
    case op::kDrive:
      set_drive(s16(c.data, 0), s16(c.data, 2));
      break;
    case op::kDriveDirect:
      set_drive_direct(s16(c.data, 0), s16(c.data, 2));
      break;
    case op::kDrivePwm:  // PWM -255..255 taken as a fraction of full speed
      set_drive_direct(std::clamp(s16(c.data, 0), std::int16_t{-255}, std::int16_t{255}) * kMaxVelocityMmS / 255,
                       std::clamp(s16(c.data, 2), std::int16_t{-255}, std::int16_t{255}) * kMaxVelocityMmS / 255);
      break;
    case op::kSong:
      song_number_ = c.data[0];
      break;
    case op::kSensors:
      if (is_valid_packet(p, c.data[0])) queue_reply({c.data[0]}, static_cast<std::size_t>(packet_size(p, c.data[0])));
      break;
    case op::kQueryList:
      query_list(c);
      break;
    case op::kStream:
      start_stream(c, now);
      break;
    case op::kPauseResumeStream:
      stream_paused_ = c.data[0] == 0;
      if (!stream_paused_) next_stream_s_ = now + config_.sensor_update_period_s;
      break;
    default:
      break;  // accepted, no effect on what the simulation models (LEDs, motors, schedule...)
  }
  // Only a real change keeps the robot busy (a START in passive does not).
  if (is_mode_change(p, c.opcode) && (mode_ != before || baud_ != baud_before)) last_mode_change_s_ = now;
}

// QUERY LIST: one reply with every valid packet asked for (invalid ids skipped).
void VirtualRoomba::query_list(const ParsedCommand& c) {
  const Protocol p = config_.protocol;
  std::vector<std::uint8_t> ids;
  for (std::size_t i = 1; i < c.data.size(); ++i)
    if (is_valid_packet(p, c.data[i])) ids.push_back(c.data[i]);
  const int size = reply_size(p, ids);
  if (!ids.empty()) queue_reply(std::move(ids), static_cast<std::size_t>(size));
}

// STREAM: the packets sent every sensor period from now on.
void VirtualRoomba::start_stream(const ParsedCommand& c, double now) {
  const Protocol p = config_.protocol;
  std::vector<std::uint8_t> ids;
  std::size_t payload = 0;
  for (std::size_t i = 1; i < c.data.size(); ++i)
    if (is_valid_packet(p, c.data[i])) {
      ids.push_back(c.data[i]);
      payload += 1 + static_cast<std::size_t>(packet_size(p, c.data[i]));
    }
  // What fits in one 15 ms period at the current baud [OI600 p.22]:
  // 86 bytes at 57600, 172 at 115200. A longer request is refused.
  if (payload > static_cast<std::size_t>(baud_ / 10 * config_.sensor_update_period_s)) {
    ++stats_.invalid_commands;
    return;
  }
  stream_ids_ = std::move(ids);
  stream_paused_ = false;
  next_stream_s_ = now + config_.sensor_update_period_s;
}

void VirtualRoomba::queue_reply(std::vector<std::uint8_t> ids, std::size_t reply_bytes) {
  const double now = clock_.now();
  const double transmit = static_cast<double>(reply_bytes) * 10.0 / baud_;
  double due = now + config_.processing_delay_s + transmit;
  if (!replies_.empty())
    due = std::max(due, replies_.back().due_s + config_.sensor_update_period_s);
  else if (last_output_s_ >= 0)
    due = std::max(due, last_output_s_ + config_.sensor_update_period_s);
  replies_.push_back({due, std::move(ids)});
}

SensorFrame VirtualRoomba::snapshot(const std::vector<std::uint8_t>& ids) {
  const Protocol p = config_.protocol;
  SensorFrame f;
  for (std::uint8_t id : ids) {
    for (std::uint8_t m : packet_members(p, id)) {
      std::int32_t v = 0;
      switch (m) {
        case pkt::kBumpsWheelDrops:
          v = static_cast<std::uint8_t>(bumps_drops_ | wall_bumps_);
          if (p != Protocol::Sci) v &= 0x0F;
          break;
        case pkt::kCliffLeft:
        case pkt::kCliffFrontLeft:
        case pkt::kCliffFrontRight:
        case pkt::kCliffRight:
          v = cliff_ ? 1 : 0;
          break;
        case pkt::kIrOpcode:
          v = p == Protocol::Sci ? 255 : 0;
          break;  // "no remote"
        case pkt::kButtons:
          v = p == Protocol::Sci ? (buttons_ & 0x0F) : buttons_;
          break;
        case pkt::kDistance:
          v = read_and_clear(distance_acc_mm_, m);
          break;
        case pkt::kAngle:
          v = read_and_clear(angle_acc_, m);
          break;
        case pkt::kVoltage:
          v = static_cast<std::int32_t>(14400 + 2000 * charge_mah_ / kBatteryCapacityMah);
          break;
        case pkt::kCurrent:
          v = -static_cast<std::int32_t>(150 + 0.8 * (std::abs(wheel_[0].speed) + std::abs(wheel_[1].speed)));
          break;
        case pkt::kTemperature:
          v = 25;
          break;
        case pkt::kCharge:
          v = static_cast<std::int32_t>(charge_mah_);
          break;
        case pkt::kCapacity:
          v = static_cast<std::int32_t>(kBatteryCapacityMah);
          break;
        case pkt::kOiMode:
          v = static_cast<std::int32_t>(mode_);
          break;
        case 36:
          v = song_number_;
          break;
        case pkt::kStreamPackets:
          v = static_cast<std::int32_t>(std::min<std::size_t>(stream_ids_.size(), 108));
          break;
        case pkt::kRequestedVelocity:
          v = requested_velocity_;
          break;
        case pkt::kRequestedRadius:
          v = std::clamp(requested_radius_, -32768, 32767);
          break;
        case pkt::kRequestedRightVelocity:
          v = static_cast<std::int32_t>(wheel_[1].commanded);
          break;
        case pkt::kRequestedLeftVelocity:
          v = static_cast<std::int32_t>(wheel_[0].commanded);
          break;
        case pkt::kLeftEncoder:
        case pkt::kRightEncoder: {
          const double counts = std::floor(wheel_[m == pkt::kLeftEncoder ? 0 : 1].encoder_counts);
          v = static_cast<std::int32_t>(std::fmod(std::fmod(counts, 65536.0) + 65536.0, 65536.0));
          break;
        }
        default:
          break;  // walls, signals, light bumpers, currents: nothing there
      }
      f.set(m, v);
    }
  }
  return f;
}

void VirtualRoomba::send(const Bytes& bytes) {
  if (!link_) return;
  try {
    // A real robot transmits whether or not anyone listens: what the link
    // does not take now is lost on the wire.
    link_->write_some(bytes.data(), bytes.size());
  } catch (const TransportError& e) {
    link_error_ = e.what();
    link_.reset();
  }
}

void VirtualRoomba::send_due_output() {
  const double now = clock_.now();
  while (!replies_.empty() && replies_.front().due_s <= now + 1e-12) {
    const PendingReply r = std::move(replies_.front());
    replies_.pop_front();
    send(encode_reply(config_.protocol, r.ids, snapshot(r.ids)));
    last_output_s_ = r.due_s;
    ++stats_.replies;
  }
  if (config_.protocol != Protocol::Oi || stream_ids_.empty() || stream_paused_) return;
  if (next_stream_s_ < now - 0.1) next_stream_s_ = now;  // no burst after a long gap
  while (next_stream_s_ <= now + 1e-12) {
    send(encode_stream_frame(stream_ids_, snapshot(stream_ids_)));
    ++stats_.stream_frames;
    next_stream_s_ += config_.sensor_update_period_s;
  }
}

}  // namespace mint::roomba
