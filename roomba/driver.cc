#include "roomba/driver.hpp"

#include <algorithm>
#include <cmath>
#include <mutex>
#include <sstream>
#include <stdexcept>

#include "roomba/codec.hpp"
#include "roomba/packets.hpp"

namespace mint::roomba {
namespace {

constexpr double kEps = 1e-9;
constexpr double kRefreshCommandS = 0.5;     // resend an unchanged drive command this often
constexpr double kStandstillMm = 0.5;        // wheel motion per sample below which the robot stands
constexpr double kSteerMinRemainingMm = 25;  // no steering in the last inch (it would only wiggle)
constexpr double kMinSteerRadiusMm = 300;    // gentle curves only while translating
constexpr int kMaxSettleRetries = 3;

// OI poll: bumps/drops, the four cliffs, OI mode, both encoders (10 bytes).
const std::vector<std::uint8_t> kOiPoll = {pkt::kBumpsWheelDrops, pkt::kCliffLeft,   pkt::kCliffFrontLeft,
                                           pkt::kCliffFrontRight, pkt::kCliffRight,  pkt::kOiMode,
                                           pkt::kLeftEncoder,     pkt::kRightEncoder};
// SCI poll: packet 0 (all 26 bytes: bumps, cliffs, distance, angle, battery).
const std::vector<std::uint8_t> kSciPoll = {0};

std::string seconds(double s) {
  std::ostringstream o;
  o.precision(3);
  o << s << " s";
  return o.str();
}

double sign_of(double v) { return v < 0 ? -1.0 : 1.0; }

}  // namespace

const char* to_string(DriverState s) {
  switch (s) {
    case DriverState::Starting:
      return "starting";
    case DriverState::Idle:
      return "idle";
    case DriverState::Moving:
      return "moving";
    case DriverState::Paused:
      return "paused";
    case DriverState::Failed:
      return "failed";
  }
  return "unknown";
}

Driver::Driver(const Clock& clock, std::unique_ptr<Transport> link, DriverConfig config)
    : clock_(clock),
      link_(std::move(link)),
      config_(config),
      geometry_(geometry_of(config.protocol)),
      pose_(config.initial_pose),
      ref_(config.initial_pose),
      speed_limit_(config.max_speed_mm_s),
      // SCI reports the angle in whole mm of wheel difference: a tolerance
      // below that resolution could never be met.
      angle_tolerance_(config.protocol == Protocol::Sci
                           ? std::max(config.angle_tolerance_rad, 0.6 * 2.0 / geometry_of(Protocol::Sci).wheelbase_mm)
                           : config.angle_tolerance_rad) {
  if (!link_) throw std::invalid_argument("roomba driver: no link");
  if (!(config_.poll_period_s > 0) || !(config_.reply_timeout_s > 0) || !(config_.controller_timeout_s > 0))
    throw std::invalid_argument("roomba driver: poll period and timeouts must be > 0");
  if (!(config_.accel_mm_s2 > 0) || !(config_.decel_mm_s2 > 0))
    throw std::invalid_argument("roomba driver: acceleration and deceleration must be > 0");
  if (!(config_.max_speed_mm_s > 0) || config_.max_speed_mm_s > kMaxVelocityMmS)
    throw std::invalid_argument("roomba driver: max_speed_mm_s must be in (0, 500]");
  const OdometryCalibration& odo = config_.odometry;
  const auto near_one = [](double scale) { return std::fabs(scale - 1.0) <= 0.1; };
  if (!near_one(odo.left_scale) || !near_one(odo.right_scale))
    throw std::invalid_argument("roomba driver: odometry wheel scales must be within 10 % of 1");
  if (odo.wheelbase_mm != 0.0) {
    if (!(std::fabs(odo.wheelbase_mm / geometry_.wheelbase_mm - 1.0) <= 0.1))
      throw std::invalid_argument("roomba driver: calibrated wheelbase must be within 10 % of the nominal " +
                                  std::to_string(geometry_.wheelbase_mm) + " mm");
    geometry_.wheelbase_mm = odo.wheelbase_mm;  // turn rates, in odometry and in commands
  }
}

Driver::~Driver() {
  if (!link_ || state_ == DriverState::Starting) return;
  try {  // stop, then passive: a passive robot ignores stray drive commands
    out_.clear();
    if (streaming()) send(cmd::stream({}));
    send(config_.protocol == Protocol::Oi ? cmd::drive_direct(0, 0) : cmd::drive_straight(0));
    send(cmd::start());
    link_->write_some(out_.data(), out_.size());
  } catch (const TransportError&) {}
}

StepId Driver::enqueue_rotate(double radians, double speed_mm_s) { return enqueue(true, radians, speed_mm_s); }
StepId Driver::enqueue_translate(double inches, double speed_mm_s) { return enqueue(false, inches, speed_mm_s); }

StepId Driver::enqueue(bool rotate, double amount, double speed_mm_s) {
  const Lock lock(mutex_);
  if (!std::isfinite(amount))
    throw std::invalid_argument(std::string("roomba step: ") + (rotate ? "angle" : "distance") + " is not finite");
  if (!(speed_mm_s > 0) || speed_mm_s > kMaxVelocityMmS)
    throw std::invalid_argument("roomba step: speed " + std::to_string(speed_mm_s) + " mm/s is outside (0, 500]");
  ActiveStep s{next_id_++, rotate, amount, speed_mm_s, false, {}};
  if (state_ == DriverState::Failed) {
    emit(StepEvent::Kind::Failed, s, clock_.now(), 0, 0, "driver failed: " + failure_);
    return s.id;
  }
  steps_.push_back(s);
  return s.id;
}

void Driver::set_speed_limit(double mm_s) {
  const Lock lock(mutex_);
  if (!(mm_s >= 0)) throw std::invalid_argument("roomba speed limit must be >= 0");
  speed_limit_ = std::min(mm_s, config_.max_speed_mm_s);
}

void Driver::reset_pose(const Pose2& p) {
  const Lock lock(mutex_);
  if (!steps_.empty() && steps_.front().started) steps_.front().remaining_turn -= wrap_angle(p.theta - pose_.theta);
  pose_ = p;
  if (steps_.empty() || !steps_.front().started) ref_ = p;
}

std::vector<StepEvent> Driver::drain_events() {
  const Lock lock(mutex_);
  std::vector<StepEvent> out;
  out.swap(events_);
  return out;
}

void Driver::pause() {
  const Lock lock(mutex_);
  if (state_ == DriverState::Moving) {
    stop_requested_ = true;
    cancel_after_stop_ = false;
  } else if (state_ == DriverState::Idle) {
    state_ = DriverState::Paused;
  }
}

void Driver::resume() {
  const Lock lock(mutex_);
  if (state_ == DriverState::Paused) state_ = DriverState::Idle;
  if (stop_requested_ && !cancel_after_stop_) stop_requested_ = false;
}

void Driver::cancel_all() {
  const Lock lock(mutex_);
  const double now = clock_.now();
  if (state_ == DriverState::Moving && phase_ == Phase::Run && !steps_.empty() && steps_.front().started) {
    stop_requested_ = true;
    cancel_after_stop_ = true;
    return;
  }
  cancel_queue(now, "cancelled");
  if (state_ == DriverState::Paused || state_ == DriverState::Moving) state_ = DriverState::Idle;
}

void Driver::stop_now() {
  const Lock lock(mutex_);
  const double now = clock_.now();
  if (state_ != DriverState::Failed && state_ != DriverState::Starting) {
    try {
      command_wheels(now, 0, 0);
      flush(now);
    } catch (const TransportError& e) {
      fail(now, std::string("serial link lost: ") + e.what());
      return;
    }
    state_ = DriverState::Idle;
  }
  cancel_queue(now, "stopped");
}

void Driver::cancel_queue(double now, const std::string& reason) {
  if (!steps_.empty() && steps_.front().started) finish_step(now, StepEvent::Kind::Cancelled, reason);
  for (const ActiveStep& s : steps_) emit(StepEvent::Kind::Cancelled, s, now, 0, 0, reason);
  steps_.clear();
  ref_ = pose_;  // what follows starts from where the robot is
  stop_requested_ = cancel_after_stop_ = false;
  phase_ = Phase::Run;
  cmd_speed_ = 0;
}

bool Driver::restart() {
  const Lock lock(mutex_);
  if (!link_) return false;
  state_ = DriverState::Starting;
  failure_.clear();
  handshake_index_ = 0;
  last_mode_command_s_ = -1e9;
  in_.clear();
  out_.clear();
  out_blocked_since_s_ = -1;
  request_outstanding_ = false;
  have_encoders_ = false;
  corrupt_in_row_ = 0;
  quiet_until_s_ = -1e9;
  phase_ = Phase::Run;
  stop_requested_ = cancel_after_stop_ = false;
  ref_ = pose_;
  return true;
}

void Driver::poll() {
  const Lock lock(mutex_);
  const double now = clock_.now();
  check_controller_silence(now);
  last_poll_s_ = now;
  if (state_ == DriverState::Failed || !link_) return;
  try {
    flush(now);
    read_link(now);
    if (state_ == DriverState::Failed) return;
    if (state_ == DriverState::Starting) {
      handshake_step(now);
    } else if (streaming()) {
      if (now - last_sample_s_ > config_.reply_timeout_s + kEps)
        fail(now, "robot silent: no stream frame for " + seconds(now - last_sample_s_));
    } else if (request_outstanding_) {
      if (now - request_sent_s_ > config_.reply_timeout_s + kEps) {
        if (in_.empty()) {
          fail(now, "robot silent: no answer to the sensor request for " + seconds(now - request_sent_s_));
        } else {  // bytes lost on the line: resynchronise rather than give up
          reject_reply(
              now, "short reply (" + std::to_string(in_.size()) + " of " + std::to_string(expected_reply_) + " bytes)");
        }
      }
    } else if (now - request_sent_s_ >= config_.poll_period_s - kEps && now >= quiet_until_s_ - kEps) {
      send_request(now);
    }
    if (state_ != DriverState::Failed) flush(now);
  } catch (const TransportError& e) {
    link_.reset();
    fail(now, std::string("serial link lost: ") + e.what());
  }
}

bool Driver::check_watchdog() {
  const Lock lock(mutex_);
  return check_controller_silence(clock_.now());
}

bool Driver::check_controller_silence(double now) {
  const bool wheels_turning = cmd_left_ != 0 || cmd_right_ != 0;
  if (last_poll_s_ < 0 || !wheels_turning || now - last_poll_s_ <= config_.controller_timeout_s ||
      state_ == DriverState::Failed)
    return false;
  fail(now, "controller silent: poll() not called for " + seconds(now - last_poll_s_) + " while moving");
  return true;
}

Pose2 Driver::pose() const {
  const Lock lock(mutex_);
  return pose_;
}

Driver::WheelTravel Driver::wheel_travel() const {
  const Lock lock(mutex_);
  return wheel_travel_;
}

double Driver::speed_limit() const {
  const Lock lock(mutex_);
  return speed_limit_;
}

DriverState Driver::state() const {
  const Lock lock(mutex_);
  return state_;
}

std::string Driver::failure_reason() const {
  const Lock lock(mutex_);
  return failure_;
}

std::size_t Driver::pending_steps() const {
  const Lock lock(mutex_);
  return steps_.size();
}

SensorFrame Driver::sensors() const {
  const Lock lock(mutex_);
  return sensors_;
}

Driver::Counters Driver::counters() const {
  const Lock lock(mutex_);
  return counters_;
}

void Driver::handshake_step(double now) {
  std::vector<Bytes> sequence = {cmd::start()};
  if (config_.protocol == Protocol::Sci) {
    sequence.push_back(cmd::control());
    if (config_.full_mode) sequence.push_back(cmd::full());
  } else {
    sequence.push_back(config_.full_mode ? cmd::full() : cmd::safe());
  }
  if (now - last_mode_command_s_ < config_.mode_command_gap_s - kEps) return;
  if (handshake_index_ < static_cast<int>(sequence.size())) {
    if (handshake_index_ == 0) in_.clear();
    send(sequence[static_cast<std::size_t>(handshake_index_++)]);
    last_mode_command_s_ = now;
    return;
  }
  state_ = DriverState::Idle;
  have_encoders_ = false;
  odometry_baseline_ = true;  // the first reply only sets the baseline
  cmd_left_ = cmd_right_ = 0;
  last_sample_s_ = now;
  if (streaming()) {
    stream_parser_ = StreamParser{};
    send(cmd::stream(kOiPoll));
  } else {
    send_request(now);
  }
}

void Driver::send_request(double now) {
  in_.clear();
  send(config_.protocol == Protocol::Sci ? cmd::sensors(Protocol::Sci, 0) : cmd::query_list(kOiPoll));
  expected_reply_ =
      static_cast<std::size_t>(reply_size(config_.protocol, config_.protocol == Protocol::Sci ? kSciPoll : kOiPoll));
  request_outstanding_ = true;
  request_sent_s_ = now;
}

void Driver::read_link(double now) {
  std::uint8_t buf[256];
  if (streaming()) {
    std::vector<StreamParser::Event> frames;
    for (std::size_t got; (got = link_->read_some(buf, sizeof buf)) > 0;) stream_parser_.feed(buf, got, frames);
    double motion = 0;
    bool fresh = false;
    for (const StreamParser::Event& f : frames) {
      if (!f.ok) {
        ++counters_.corrupt_replies;
        if (++corrupt_in_row_ >= config_.max_corrupt_replies) return fail(now, "robot stream is corrupt: " + f.error);
        continue;
      }
      if (!f.frame.has(pkt::kLeftEncoder) || !f.frame.has(pkt::kRightEncoder)) continue;  // not our stream
      corrupt_in_row_ = 0;
      ++counters_.replies;
      last_sample_s_ = now;
      if (!apply_sample(now, f.frame)) return;
      motion += last_motion_mm_;
      fresh = true;
    }
    if (fresh) {
      last_motion_mm_ = motion;
      control(now);
    }
    return;
  }
  for (std::size_t got; (got = link_->read_some(buf, sizeof buf)) > 0;) {
    if (!request_outstanding_) {  // late or unasked-for bytes: wait for the line to go quiet
      counters_.stray_bytes += static_cast<long>(got);
      quiet_until_s_ = now + config_.poll_period_s;
      continue;
    }
    in_.insert(in_.end(), buf, buf + got);
  }
  if (request_outstanding_ && in_.size() >= expected_reply_) {
    request_outstanding_ = false;
    counters_.stray_bytes += static_cast<long>(in_.size() - expected_reply_);
    const Bytes reply(in_.begin(), in_.begin() + static_cast<std::ptrdiff_t>(expected_reply_));
    in_.clear();
    SensorFrame frame;
    const bool sci = config_.protocol == Protocol::Sci;
    const DecodeResult r = decode_reply(config_.protocol, sci ? kSciPoll : kOiPoll, reply.data(), reply.size(), frame);
    if (!r) return reject_reply(now, r.error);
    corrupt_in_row_ = 0;
    ++counters_.replies;
    last_sample_s_ = now;
    if (apply_sample(now, frame)) control(now);
  }
}

void Driver::reject_reply(double now, const std::string& why) {
  // SCI replies have no framing: after a bad one, let the line go quiet for
  // a period before asking again, so a late remainder cannot misalign the next.
  ++counters_.corrupt_replies;
  request_outstanding_ = false;
  in_.clear();
  quiet_until_s_ = now + config_.poll_period_s;
  if (++corrupt_in_row_ >= config_.max_corrupt_replies) fail(now, "robot replies are corrupt: " + why);
}

bool Driver::apply_sample(double now, const SensorFrame& frame) {
  const bool sci = config_.protocol == Protocol::Sci;
  for (int id = kFirstSinglePacket; id <= kLastSinglePacket; ++id)
    if (auto v = frame.find(static_cast<std::uint8_t>(id))) sensors_.set(static_cast<std::uint8_t>(id), *v);

  // Odometry.
  double left_mm = 0, right_mm = 0;
  if (sci) {
    const double distance = frame.get_or(pkt::kDistance, 0);
    const double angle = frame.get_or(pkt::kAngle, 0);  // (R - L) / 2 in mm
    left_mm = distance - angle;
    right_mm = distance + angle;
  } else {
    const std::int32_t l = frame.get_or(pkt::kLeftEncoder, 0), rr = frame.get_or(pkt::kRightEncoder, 0);
    if (have_encoders_) {  // counts wrap at 16 bits
      left_mm = static_cast<std::int16_t>(static_cast<std::uint16_t>(l - last_left_counts_)) * geometry_.mm_per_count;
      right_mm =
          static_cast<std::int16_t>(static_cast<std::uint16_t>(rr - last_right_counts_)) * geometry_.mm_per_count;
    }
    last_left_counts_ = l;
    last_right_counts_ = rr;
    have_encoders_ = true;
  }
  if (odometry_baseline_) {
    odometry_baseline_ = false;
    left_mm = right_mm = 0;
  }
  left_mm *= config_.odometry.left_scale;
  right_mm *= config_.odometry.right_scale;
  last_motion_mm_ = std::abs(left_mm) + std::abs(right_mm);
  wheel_travel_.left_mm += left_mm;
  wheel_travel_.right_mm += right_mm;
  integrate((left_mm + right_mm) / 2.0, (right_mm - left_mm) / geometry_.wheelbase_mm);

  // Hazards. Wheel drops and cliffs: a safe-mode robot has already stopped
  // and gone passive; a full-mode one must not go on either.
  const std::int32_t bumps = frame.get_or(pkt::kBumpsWheelDrops, 0);
  const bool cliff = frame.get_or(pkt::kCliffLeft, 0) || frame.get_or(pkt::kCliffFrontLeft, 0) ||
                     frame.get_or(pkt::kCliffFrontRight, 0) || frame.get_or(pkt::kCliffRight, 0);
  if (bumps & (kWheelDropLeft | kWheelDropRight | kWheelDropCaster)) {
    fail(now, "robot reports a wheel drop");
    return false;
  }
  if (cliff) {
    fail(now, "robot reports a cliff");
    return false;
  }
  if (!sci) {
    const Mode expected = config_.full_mode ? Mode::Full : Mode::Safe;
    const auto mode = static_cast<Mode>(frame.get_or(pkt::kOiMode, static_cast<int>(expected)));
    if (mode != expected) {
      fail(now, std::string("robot left ") + to_string(expected) + " mode (now " + to_string(mode) + ")");
      return false;
    }
  }
  if ((bumps & (kBumpLeft | kBumpRight)) && state_ == DriverState::Moving && !steps_.empty() &&
      steps_.front().started && !steps_.front().rotate && steps_.front().amount > 0) {
    command_wheels(now, 0, 0);
    finish_step(now, StepEvent::Kind::Failed, "bumper pressed");
    cancel_queue(now, "bumper pressed");
    state_ = DriverState::Idle;
    return false;
  }
  return true;
}

void Driver::integrate(double distance_mm, double dtheta_rad) {
  if (!steps_.empty() && steps_.front().started) steps_.front().remaining_turn -= dtheta_rad;
  const double mid = pose_.theta + dtheta_rad / 2.0;
  pose_.x += distance_mm * std::cos(mid) / kMmPerInch;
  pose_.y += distance_mm * std::sin(mid) / kMmPerInch;
  pose_.theta = wrap_angle(pose_.theta + dtheta_rad);
}

double Driver::step_residual(const ActiveStep& s, double* lateral) const {
  if (s.rotate) {
    if (lateral) *lateral = 0;
    return s.remaining_turn;
  }
  const double ux = std::cos(s.goal.theta), uy = std::sin(s.goal.theta);
  const double dx = s.goal.x - pose_.x, dy = s.goal.y - pose_.y;
  if (lateral) *lateral = ux * (-dy) - uy * (-dx);  // cross(u, pose - goal): left positive
  return sign_of(s.amount) * (dx * ux + dy * uy);
}

void Driver::start_step(double now, ActiveStep& s) {
  s.started = true;
  s.goal = ref_;
  if (s.rotate) {
    s.goal.theta = wrap_angle(ref_.theta + s.amount);
    // Turn the full amount (also beyond half a turn), plus what the
    // previous steps left over.
    s.remaining_turn = s.amount + wrap_angle(ref_.theta - pose_.theta);
  } else {
    s.goal.x += s.amount * std::cos(ref_.theta);
    s.goal.y += s.amount * std::sin(ref_.theta);
  }
  phase_ = Phase::Run;
  settle_retries_ = 0;
  emit(StepEvent::Kind::Started, s, now, 0, 0, "");
}

void Driver::finish_step(double now, StepEvent::Kind kind, const std::string& reason) {
  if (steps_.empty()) return;
  const ActiveStep s = steps_.front();
  steps_.pop_front();
  double lateral = 0;
  const double residual = step_residual(s, &lateral);
  if (kind == StepEvent::Kind::Completed) ref_ = s.goal;  // the residual is corrected by the next step
  emit(kind, s, now, residual, lateral, reason);
  phase_ = Phase::Run;
  cmd_speed_ = 0;
}

void Driver::emit(StepEvent::Kind kind, const ActiveStep& s, double now, double residual, double lateral,
                  const std::string& reason) {
  StepEvent e;
  e.id = s.id;
  e.kind = kind;
  e.t_s = now;
  e.residual = residual;
  e.lateral_in = lateral;
  e.pose = pose_;
  e.reason = reason;
  events_.push_back(std::move(e));
}

void Driver::control(double now) {
  const double dt =
      last_control_s_ < 0 ? config_.poll_period_s : std::clamp(now - last_control_s_, 0.0, 4 * config_.poll_period_s);
  last_control_s_ = now;
  if (state_ == DriverState::Starting || state_ == DriverState::Failed) return;
  if (steps_.empty() || (state_ == DriverState::Paused && phase_ == Phase::Run && !stop_requested_)) {
    command_wheels(now, 0, 0);
    if (steps_.empty() && state_ != DriverState::Paused) state_ = DriverState::Idle;
    return;
  }
  state_ = DriverState::Moving;
  ActiveStep& s = steps_.front();
  if (!s.started) start_step(now, s);

  if (phase_ == Phase::Settle) {
    command_wheels(now, 0, 0);
    if (last_motion_mm_ >= kStandstillMm && now - settle_start_s_ < config_.settle_timeout_s) return;
    if (stop_requested_) {
      const bool cancel = cancel_after_stop_;
      stop_requested_ = cancel_after_stop_ = false;
      phase_ = Phase::Run;
      if (cancel) {
        cancel_queue(now, "cancelled");
        state_ = DriverState::Idle;
      } else {
        state_ = DriverState::Paused;
      }
      return;
    }
    const double residual = step_residual(s, nullptr);
    const double tolerance = s.rotate ? angle_tolerance_ : config_.position_tolerance_in;
    if (std::abs(residual) > 2 * tolerance && settle_retries_ < kMaxSettleRetries) {
      ++settle_retries_;  // coasted off the target: creep back
      phase_ = Phase::Run;
    } else {
      finish_step(now, StepEvent::Kind::Completed, "");
      if (steps_.empty()) state_ = DriverState::Idle;
      return;
    }
  }

  const double half_base = geometry_.wheelbase_mm / 2.0;
  const double cap = std::min({s.speed_mm_s, speed_limit_, config_.max_speed_mm_s});
  auto begin_settle = [&] {
    command_wheels(now, 0, 0);
    cmd_speed_ = 0;
    phase_ = Phase::Settle;
    settle_start_s_ = now;
  };
  // Speed along the remaining way: ramp down to stop at the target, ramp up
  // gently from standstill, never below the speed the robot still obeys.
  auto profile = [&](double remaining_mm, double direction) {
    const double lookahead = std::abs(cmd_speed_) * config_.poll_period_s * 0.5;
    double v = std::sqrt(2.0 * config_.decel_mm_s2 * std::max(0.0, remaining_mm - lookahead));
    v = std::min(v, cap);
    const bool same_direction = cmd_speed_ * direction > 0;
    const double current = same_direction ? std::abs(cmd_speed_) : 0.0;
    v = std::min(v, std::max(config_.min_speed_mm_s, current + config_.accel_mm_s2 * dt));
    if (v < config_.min_speed_mm_s) v = std::min(config_.min_speed_mm_s, cap);
    return v;
  };

  if (stop_requested_) {  // ramped stop for pause / cancel, keeping the last steering ratio
    const double v = std::max(0.0, std::abs(cmd_speed_) - config_.decel_mm_s2 * dt);
    if (v < config_.min_speed_mm_s || cap <= 0) return begin_settle();
    const double scale = v / std::abs(cmd_speed_);
    cmd_speed_ = sign_of(cmd_speed_) * v;
    command_wheels(now, cmd_left_ * scale, cmd_right_ * scale);
    return;
  }
  if (cap <= 0) {  // speed limit 0: stand, step kept
    command_wheels(now, 0, 0);
    cmd_speed_ = 0;
    return;
  }

  // Stop at the sample nearest the target: within tolerance, or closer
  // than half of what the next period would cover.
  const double travel_next_mm = std::abs(cmd_speed_) * config_.poll_period_s;
  // Asked to go the other way while moving: slow down first, no slamming
  // into reverse.
  auto reversing = [&](double direction) {
    if (cmd_speed_ * direction >= 0 || std::abs(cmd_speed_) <= config_.min_speed_mm_s) return false;
    const double v = std::abs(cmd_speed_) - config_.decel_mm_s2 * dt;
    if (v < config_.min_speed_mm_s) {
      command_wheels(now, 0, 0);
      cmd_speed_ = 0;
      return true;
    }
    const double scale = v / std::abs(cmd_speed_);
    cmd_speed_ *= scale;
    command_wheels(now, cmd_left_ * scale, cmd_right_ * scale);
    return true;
  };

  if (s.rotate) {
    const double error = s.remaining_turn;
    if (std::abs(error) < std::max(angle_tolerance_, 0.5 * travel_next_mm / half_base)) return begin_settle();
    const double direction = sign_of(error);
    if (reversing(direction)) return;
    const double v = profile(std::abs(error) * half_base, direction);
    cmd_speed_ = direction * v;
    command_wheels(now, -cmd_speed_, cmd_speed_);
    return;
  }

  double lateral = 0;
  const double remaining_in = step_residual(s, &lateral);
  if (std::abs(remaining_in) * kMmPerInch < std::max(config_.position_tolerance_in * kMmPerInch, 0.5 * travel_next_mm))
    return begin_settle();
  const double direction = sign_of(s.amount) * sign_of(remaining_in);  // +1: forward along the heading
  if (reversing(direction)) return;
  const double remaining_mm = std::abs(remaining_in) * kMmPerInch;
  const double v = profile(remaining_mm, direction);
  cmd_speed_ = direction * v;
  double omega = 0;
  if (remaining_mm > kSteerMinRemainingMm && v > config_.min_speed_mm_s) {
    const double heading = s.goal.theta - direction * std::atan(config_.cross_track_gain_per_in * lateral);
    omega = config_.heading_gain_per_s * wrap_angle(heading - pose_.theta);
    const double max_omega = std::min(config_.max_turn_rate_rad_s, v / kMinSteerRadiusMm);
    omega = std::clamp(omega, -max_omega, max_omega);
  }
  command_wheels(now, cmd_speed_ - omega * half_base, cmd_speed_ + omega * half_base);
}

void Driver::command_wheels(double now, double left_mm_s, double right_mm_s) {
  const auto clamp_speed = [](double v) {
    return static_cast<int>(std::lround(std::clamp(v, -double(kMaxVelocityMmS), double(kMaxVelocityMmS))));
  };
  int left = clamp_speed(left_mm_s), right = clamp_speed(right_mm_s);
  if (left == cmd_left_ && right == cmd_right_ && now - last_command_s_ < kRefreshCommandS) return;
  if (config_.protocol == Protocol::Oi) {
    send(cmd::drive_direct(right, left));
  } else if (left == right) {
    send(cmd::drive_straight(left));
  } else if (left == -right) {
    send(cmd::spin(std::abs(right), right > 0));
  } else {
    // DRIVE takes the mean speed and a turn radius (positive = left).
    const double v = (left + right) / 2.0;
    const double radius = geometry_.wheelbase_mm / 2.0 * (right + left) / double(right - left);
    const int v_int = static_cast<int>(std::lround(v));
    // Beyond the largest radius: a gentle curve still corrects better than
    // none when the wanted one is within a factor of two, else straight.
    if (std::abs(radius) > 2 * kMaxRadiusMm) {
      send(cmd::drive_straight(v_int));
      left = right = v_int;
    } else {
      int r = static_cast<int>(std::lround(std::clamp(radius, -double(kMaxRadiusMm), double(kMaxRadiusMm))));
      if (std::abs(r) < 2) r = r < 0 ? -2 : 2;  // +-1 would mean spin in place
      send(cmd::drive(v_int, r));
    }
  }
  cmd_left_ = left;
  cmd_right_ = right;
  last_command_s_ = now;
  ++counters_.commands;
}

void Driver::send(const Bytes& b) { out_.insert(out_.end(), b.begin(), b.end()); }

void Driver::flush(double now) {
  if (out_.empty()) {
    out_blocked_since_s_ = -1;
    return;
  }
  const std::size_t n = link_->write_some(out_.data(), out_.size());
  out_.erase(out_.begin(), out_.begin() + static_cast<std::ptrdiff_t>(n));
  if (out_.empty()) {
    out_blocked_since_s_ = -1;
  } else if (out_blocked_since_s_ < 0) {
    out_blocked_since_s_ = now;
  } else if (now - out_blocked_since_s_ > config_.write_timeout_s) {
    throw TransportError(link_->name() + ": link has not taken bytes for " + seconds(now - out_blocked_since_s_));
  }
}

void Driver::fail(double now, const std::string& reason) {
  if (state_ == DriverState::Failed) return;
  if (link_) {
    try {  // stop as far as the link still allows
      out_.clear();
      send(config_.protocol == Protocol::Oi ? cmd::drive_direct(0, 0) : cmd::drive_straight(0));
      if (streaming()) send(cmd::stream({}));
      link_->write_some(out_.data(), out_.size());
    } catch (const TransportError&) {
      link_.reset();
    }
    out_.clear();
  }
  cmd_left_ = cmd_right_ = 0;
  cmd_speed_ = 0;
  state_ = DriverState::Failed;
  failure_ = reason;
  if (!steps_.empty() && steps_.front().started) finish_step(now, StepEvent::Kind::Failed, reason);
  for (const ActiveStep& s : steps_) emit(StepEvent::Kind::Failed, s, now, 0, 0, "driver failed: " + reason);
  steps_.clear();
  ref_ = pose_;
  request_outstanding_ = false;
  stop_requested_ = cancel_after_stop_ = false;
  phase_ = Phase::Run;
}

}  // namespace mint::roomba
