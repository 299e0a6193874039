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

constexpr double kRefreshCommandS = 0.5;  // resend an unchanged drive command this often
constexpr double kStandstillMm = 0.5;     // wheel motion per sample below which the robot stands
constexpr int kMaxSettleRetries = 3;

// The checks of the constructor, in order; throws std::invalid_argument.
const DriverConfig& checked(const DriverConfig& config, const Transport* link) {
  if (!link) throw std::invalid_argument("roomba driver: no link");
  if (!(config.poll_period_s > 0) || !(config.reply_timeout_s > 0) || !(config.controller_timeout_s > 0))
    throw std::invalid_argument("roomba driver: poll period and timeouts must be > 0");
  if (!(config.command_lease_s >= 0) || !std::isfinite(config.command_lease_s))
    throw std::invalid_argument("roomba driver: command_lease_s must be >= 0 (0: no lease)");
  if (!(config.accel_mm_s2 > 0) || !(config.decel_mm_s2 > 0))
    throw std::invalid_argument("roomba driver: acceleration and deceleration must be > 0");
  if (!(config.max_speed_mm_s > 0) || config.max_speed_mm_s > kMaxVelocityMmS)
    throw std::invalid_argument("roomba driver: max_speed_mm_s must be in (0, 500]");
  const OdometryCalibration& odo = config.odometry;
  const auto near_one = [](double scale) { return std::fabs(scale - 1.0) <= 0.1; };
  if (!near_one(odo.left_scale) || !near_one(odo.right_scale))
    throw std::invalid_argument("roomba driver: odometry wheel scales must be within 10 % of 1");
  const double nominal = geometry_of(config.protocol).wheelbase_mm;
  if (odo.wheelbase_mm != 0.0 && !(std::fabs(odo.wheelbase_mm / nominal - 1.0) <= 0.1))
    throw std::invalid_argument("roomba driver: calibrated wheelbase must be within 10 % of the nominal " +
                                std::to_string(nominal) + " mm");
  return config;
}

// The calibrated wheelbase (if any) sets the turn rates, in odometry and in commands.
RobotGeometry effective_geometry(const DriverConfig& config) {
  RobotGeometry g = geometry_of(config.protocol);
  if (config.odometry.wheelbase_mm != 0.0) g.wheelbase_mm = config.odometry.wheelbase_mm;
  return g;
}

// SCI reports the angle in whole mm of wheel difference: a tolerance below
// that resolution could never be met.
double effective_angle_tolerance(const DriverConfig& config) {
  if (config.protocol != Protocol::Sci) return config.angle_tolerance_rad;
  return std::max(config.angle_tolerance_rad, 0.6 * 2.0 / geometry_of(Protocol::Sci).wheelbase_mm);
}

std::string seconds(double s) {
  std::ostringstream o;
  o.precision(3);
  o << s << " s";
  return o.str();
}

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

const char* to_string(DriverEvent::Kind k) {
  switch (k) {
    case DriverEvent::Kind::WatchdogStop:
      return "watchdog_stop";
    case DriverEvent::Kind::LinkLost:
      return "link_lost";
    case DriverEvent::Kind::LinkRestored:
      return "link_restored";
  }
  return "unknown";
}

Driver::Driver(const Clock& clock, std::unique_ptr<Transport> link, DriverConfig config)
    : clock_(clock),
      link_(std::move(link)),
      config_(checked(config, link_.get())),
      geometry_(effective_geometry(config_)),
      sensor_link_(SensorLink::make(config_)),
      odometry_(config_.protocol, geometry_.wheelbase_mm, geometry_.mm_per_count, config_.odometry,
                config_.initial_pose),
      controller_(config_, geometry_.wheelbase_mm, effective_angle_tolerance(config_)),
      ref_(config_.initial_pose),
      speed_limit_(config_.max_speed_mm_s) {}

Driver::~Driver() {
  if (!link_ || state_ == DriverState::Starting) return;
  try {  // stop, then passive: a passive robot ignores stray drive commands
    out_.clear();
    send(sensor_link_->stop_sending());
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
  ActiveStep s;
  s.id = next_id_++;
  s.target.rotate = rotate;
  s.target.amount = amount;
  s.target.speed_mm_s = speed_mm_s;
  if (state_ == DriverState::Failed) {
    emit(StepEvent::Kind::Failed, s, clock_.now(), 0, 0, "driver failed: " + failure_);
    return s.id;
  }
  steps_.push_back(s);
  lease_until_s_ = clock_.now() + config_.command_lease_s;
  return s.id;
}

void Driver::renew_lease() {
  const Lock lock(mutex_);
  lease_until_s_ = clock_.now() + config_.command_lease_s;
}

void Driver::set_speed_limit(double mm_s) {
  const Lock lock(mutex_);
  if (!(mm_s >= 0)) throw std::invalid_argument("roomba speed limit must be >= 0");
  speed_limit_ = std::min(mm_s, config_.max_speed_mm_s);
}

void Driver::reset_pose(const Pose2& p) {
  const Lock lock(mutex_);
  if (!steps_.empty() && steps_.front().started)
    steps_.front().target.remaining_turn -= wrap_angle(p.theta - odometry_.pose().theta);
  odometry_.reset(p);
  if (steps_.empty() || !steps_.front().started) ref_ = p;
}

std::vector<StepEvent> Driver::drain_events() {
  const Lock lock(mutex_);
  std::vector<StepEvent> out;
  out.swap(events_);
  return out;
}

std::vector<DriverEvent> Driver::drain_driver_events() {
  const Lock lock(mutex_);
  std::vector<DriverEvent> out;
  out.swap(driver_events_);
  return out;
}

void Driver::pause() {
  const Lock lock(mutex_);
  if (state_ == DriverState::Moving) {
    ramped_stop_ = RampedStop::ThenPause;
  } else if (state_ == DriverState::Idle) {
    state_ = DriverState::Paused;
  }
}

void Driver::resume() {
  const Lock lock(mutex_);
  lease_until_s_ = clock_.now() + config_.command_lease_s;
  if (state_ == DriverState::Paused) state_ = DriverState::Idle;
  if (ramped_stop_ == RampedStop::ThenPause) ramped_stop_ = RampedStop::None;
}

void Driver::cancel_all() {
  const Lock lock(mutex_);
  const double now = clock_.now();
  if (state_ == DriverState::Moving && phase_ == Phase::Run && !steps_.empty() && steps_.front().started) {
    ramped_stop_ = RampedStop::ThenCancel;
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
      fail(now, std::string("serial link lost: ") + e.what(), Failure::LinkLost);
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
  ref_ = odometry_.pose();  // what follows starts from where the robot is
  ramped_stop_ = RampedStop::None;
  phase_ = Phase::Run;
  wheels_.ramp_mm_s = 0;
}

bool Driver::restart() {
  const Lock lock(mutex_);
  if (!link_) return false;
  state_ = DriverState::Starting;
  failure_.clear();
  handshake_index_ = 0;
  last_mode_command_s_ = -1e9;
  out_.clear();
  out_blocked_since_s_ = -1;
  sensor_link_->reset();
  odometry_.forget_encoders();
  phase_ = Phase::Run;
  ramped_stop_ = RampedStop::None;
  ref_ = odometry_.pose();
  return true;
}

bool Driver::link_lost() const {
  const Lock lock(mutex_);
  return state_ == DriverState::Failed && link_was_lost_;
}

void Driver::reconnect(std::unique_ptr<Transport> link) {
  if (!link) throw std::invalid_argument("roomba driver: reconnect without a link");
  {
    const Lock lock(mutex_);
    link_ = std::move(link);
    link_was_lost_ = true;
    last_command_s_ = -1e9;  // the first command after the handshake goes out whatever it is
  }
  restart();
}

void Driver::poll() {
  const Lock lock(mutex_);
  const double now = clock_.now();
  check_controller_silence(now);
  check_lease(now);
  last_poll_s_ = now;
  if (state_ == DriverState::Failed) retry_stop(now);
  if (state_ == DriverState::Failed || !link_) return;
  try {
    flush(now);
    read_link(now);
    if (state_ == DriverState::Failed) return;
    if (state_ == DriverState::Starting) {
      handshake_step(now);
    } else {
      const std::string silent = sensor_link_->tick(now, out_);
      if (!silent.empty()) fail(now, silent, Failure::LinkLost);
    }
    if (state_ != DriverState::Failed) flush(now);
  } catch (const TransportError& e) {
    link_.reset();
    fail(now, std::string("serial link lost: ") + e.what(), Failure::LinkLost);
  }
}

bool Driver::check_watchdog() {
  const Lock lock(mutex_);
  const double now = clock_.now();
  const bool silent = check_controller_silence(now);
  return check_lease(now) || silent;
}

bool Driver::check_lease(double now) {
  if (config_.command_lease_s <= 0 || now <= lease_until_s_) return false;
  if (state_ == DriverState::Failed || state_ == DriverState::Starting) return false;
  const bool wheels_turning = wheels_.left_mm_s != 0 || wheels_.right_mm_s != 0;
  if (steps_.empty() && !wheels_turning) return false;
  const std::string why =
      "command lease expired: not renewed for " + seconds(now - lease_until_s_ + config_.command_lease_s);
  try {
    command_wheels(now, 0, 0);
    flush(now);
  } catch (const TransportError& e) {
    link_.reset();
    fail(now, std::string("serial link lost: ") + e.what(), Failure::LinkLost);
  }
  if (state_ != DriverState::Failed) {
    cancel_queue(now, why);
    state_ = DriverState::Idle;
  }
  ++lease_stops_;
  driver_events_.push_back({DriverEvent::Kind::WatchdogStop, now, why + "; robot stopped, its steps cancelled"});
  return true;
}

bool Driver::check_controller_silence(double now) {
  const bool wheels_turning = wheels_.left_mm_s != 0 || wheels_.right_mm_s != 0;
  if (last_poll_s_ < 0 || !wheels_turning || now - last_poll_s_ <= config_.controller_timeout_s ||
      state_ == DriverState::Failed)
    return false;
  fail(now, "controller silent: poll() not called for " + seconds(now - last_poll_s_) + " while moving");
  return true;
}

Pose2 Driver::pose() const {
  const Lock lock(mutex_);
  return odometry_.pose();
}

Driver::WheelTravel Driver::wheel_travel() const {
  const Lock lock(mutex_);
  return odometry_.wheel_travel();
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

std::optional<BatteryLevel> Driver::battery() const {
  const Lock lock(mutex_);
  const auto charge = sensors_.find(pkt::kCharge), capacity = sensors_.find(pkt::kCapacity);
  if (!charge || !capacity || *capacity <= 0) return std::nullopt;
  return BatteryLevel{static_cast<double>(*charge), static_cast<double>(*capacity)};
}

SensorFrame Driver::sensors() const {
  const Lock lock(mutex_);
  return sensors_;
}

Driver::Counters Driver::counters() const {
  const Lock lock(mutex_);
  const SensorLink::Counters& link = sensor_link_->counters();
  return {link.replies, link.corrupt_replies, link.stray_bytes, commands_, lease_stops_, stop_retries_};
}

void Driver::handshake_step(double now) {
  std::vector<Bytes> sequence = {cmd::start()};
  if (config_.protocol == Protocol::Sci) {
    sequence.push_back(cmd::control());
    if (config_.full_mode) sequence.push_back(cmd::full());
  } else {
    sequence.push_back(config_.full_mode ? cmd::full() : cmd::safe());
  }
  if (now - last_mode_command_s_ < config_.mode_command_gap_s - 1e-9) return;
  if (handshake_index_ < static_cast<int>(sequence.size())) {
    send(sequence[static_cast<std::size_t>(handshake_index_++)]);
    last_mode_command_s_ = now;
    return;
  }
  state_ = DriverState::Idle;
  odometry_.restart_baseline();  // the first reply only sets the baseline
  wheels_.left_mm_s = wheels_.right_mm_s = 0;
  sensor_link_->start(now, out_);
  if (link_was_lost_) {
    link_was_lost_ = false;
    send(config_.protocol == Protocol::Oi ? cmd::drive_direct(0, 0) : cmd::drive_straight(0));  // the stop, again
    driver_events_.push_back({DriverEvent::Kind::LinkRestored, now, link_->name() + " answers again; robot stopped"});
  }
}

void Driver::read_link(double now) {
  double motion = 0;
  const SensorLink::ReadEnd end = sensor_link_->read(now, *link_, [&](const SensorFrame& frame) {
    if (!apply_sample(now, frame)) return false;
    motion += last_motion_mm_;
    return true;
  });
  if (!end.failure.empty()) return fail(now, end.failure, Failure::LinkLost);
  if (!end.fresh) return;
  last_motion_mm_ = motion;  // a stream may deliver several frames per poll
  control(now);
}

bool Driver::apply_sample(double now, const SensorFrame& frame) {
  for (int id = kFirstSinglePacket; id <= kLastSinglePacket; ++id)
    if (auto v = frame.find(static_cast<std::uint8_t>(id))) sensors_.set(static_cast<std::uint8_t>(id), *v);
  const Odometry::Motion m = odometry_.apply(frame);
  if (!steps_.empty() && steps_.front().started) steps_.front().target.remaining_turn -= m.dtheta_rad;
  last_motion_mm_ = m.wheel_mm;
  return !stop_for_hazard(now, frame);
}

bool Driver::stop_for_hazard(double now, const SensorFrame& frame) {
  // Wheel drops and cliffs: a safe-mode robot has already stopped and gone
  // passive; a full-mode one must not go on either.
  const std::int32_t bumps = frame.get_or(pkt::kBumpsWheelDrops, 0);
  const bool cliff = frame.get_or(pkt::kCliffLeft, 0) || frame.get_or(pkt::kCliffFrontLeft, 0) ||
                     frame.get_or(pkt::kCliffFrontRight, 0) || frame.get_or(pkt::kCliffRight, 0);
  if (bumps & (kWheelDropLeft | kWheelDropRight | kWheelDropCaster)) {
    fail(now, "robot reports a wheel drop");
    return true;
  }
  if (cliff) {
    fail(now, "robot reports a cliff");
    return true;
  }
  if (config_.protocol == Protocol::Oi) {
    const Mode expected = config_.full_mode ? Mode::Full : Mode::Safe;
    const auto mode = static_cast<Mode>(frame.get_or(pkt::kOiMode, static_cast<int>(expected)));
    if (mode != expected) {
      fail(now, std::string("robot left ") + to_string(expected) + " mode (now " + to_string(mode) + ")");
      return true;
    }
  }
  const bool driving_forward = state_ == DriverState::Moving && !steps_.empty() && steps_.front().started &&
                               !steps_.front().target.rotate && steps_.front().target.amount > 0;
  if ((bumps & (kBumpLeft | kBumpRight)) && driving_forward) {
    command_wheels(now, 0, 0);
    finish_step(now, StepEvent::Kind::Failed, "bumper pressed");
    cancel_queue(now, "bumper pressed");
    state_ = DriverState::Idle;
    return true;
  }
  return false;
}

void Driver::start_step(double now, ActiveStep& s) {
  StepGoal& t = s.target;
  s.started = true;
  t.goal = ref_;
  if (t.rotate) {
    t.goal.theta = wrap_angle(ref_.theta + t.amount);
    // Turn the full amount (also beyond half a turn), plus what the
    // previous steps left over.
    t.remaining_turn = t.amount + wrap_angle(ref_.theta - odometry_.pose().theta);
  } else {
    t.goal.x += t.amount * std::cos(ref_.theta);
    t.goal.y += t.amount * std::sin(ref_.theta);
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
  const double residual = controller_.residual(s.target, odometry_.pose(), &lateral);
  if (kind == StepEvent::Kind::Completed) ref_ = s.target.goal;  // the residual is corrected by the next step
  emit(kind, s, now, residual, lateral, reason);
  phase_ = Phase::Run;
  wheels_.ramp_mm_s = 0;
}

void Driver::emit(StepEvent::Kind kind, const ActiveStep& s, double now, double residual, double lateral,
                  const std::string& reason) {
  StepEvent e;
  e.id = s.id;
  e.kind = kind;
  e.t_s = now;
  e.residual = residual;
  e.lateral_in = lateral;
  e.pose = odometry_.pose();
  e.reason = reason;
  events_.push_back(std::move(e));
}

// One controller update: stand when there is nothing to do, start the
// next step, let a finished one settle, else drive toward its goal.
void Driver::control(double now) {
  const double dt = control_interval(now);
  if (state_ == DriverState::Starting || state_ == DriverState::Failed) return;
  if (stand_if_nothing_to_do(now)) return;
  state_ = DriverState::Moving;
  ActiveStep& s = steps_.front();
  if (!s.started) start_step(now, s);
  if (phase_ == Phase::Settle && !settle(now, s)) return;
  drive(now, s, dt);
}

double Driver::control_interval(double now) {
  const double dt =
      last_control_s_ < 0 ? config_.poll_period_s : std::clamp(now - last_control_s_, 0.0, 4 * config_.poll_period_s);
  last_control_s_ = now;
  return dt;
}

// No step, or paused at standstill: wheels 0. True when so.
bool Driver::stand_if_nothing_to_do(double now) {
  if (!steps_.empty() && !(state_ == DriverState::Paused && phase_ == Phase::Run && ramped_stop_ == RampedStop::None))
    return false;
  command_wheels(now, 0, 0);
  if (steps_.empty() && state_ != DriverState::Paused) state_ = DriverState::Idle;
  return true;
}

// The wheels are stopped: wait for them to stand (at most settle_timeout_s),
// then end the ramped stop (paused / cancelled) or the step, or creep back
// when it coasted off its target. True: drive on (creeping back).
bool Driver::settle(double now, ActiveStep& s) {
  command_wheels(now, 0, 0);
  if (last_motion_mm_ >= kStandstillMm && now - settle_start_s_ < config_.settle_timeout_s) return false;
  if (ramped_stop_ != RampedStop::None) {
    const bool cancel = ramped_stop_ == RampedStop::ThenCancel;
    ramped_stop_ = RampedStop::None;
    phase_ = Phase::Run;
    if (cancel) {
      cancel_queue(now, "cancelled");
      state_ = DriverState::Idle;
    } else {
      state_ = DriverState::Paused;
    }
    return false;
  }
  const double residual = controller_.residual(s.target, odometry_.pose(), nullptr);
  if (std::abs(residual) > 2 * controller_.tolerance(s.target) && settle_retries_ < kMaxSettleRetries) {
    ++settle_retries_;  // coasted off the target: creep back
    phase_ = Phase::Run;
    return true;
  }
  finish_step(now, StepEvent::Kind::Completed, "");
  if (steps_.empty()) state_ = DriverState::Idle;
  return false;
}

// Toward the step's goal under the speed cap; a ramped stop when asked to
// (pause / cancel); standing, step kept, under a speed limit of 0.
void Driver::drive(double now, const ActiveStep& s, double dt) {
  const double cap = std::min({s.target.speed_mm_s, speed_limit_, config_.max_speed_mm_s});
  if (ramped_stop_ != RampedStop::None) return apply(now, controller_.ramped_stop(wheels_, cap, dt));
  if (cap <= 0) return apply(now, WheelCommand{});
  apply(now, controller_.toward_goal(s.target, odometry_.pose(), wheels_, cap, dt));
}

void Driver::apply(double now, const WheelCommand& c) {
  command_wheels(now, c.left_mm_s, c.right_mm_s);
  wheels_.ramp_mm_s = c.ramp_mm_s;
  if (c.settle) {
    phase_ = Phase::Settle;
    settle_start_s_ = now;
  }
}

void Driver::command_wheels(double now, double left_mm_s, double right_mm_s) {
  const auto clamp_speed = [](double v) {
    return static_cast<int>(std::lround(std::clamp(v, -double(kMaxVelocityMmS), double(kMaxVelocityMmS))));
  };
  int left = clamp_speed(left_mm_s), right = clamp_speed(right_mm_s);
  if (left == wheels_.left_mm_s && right == wheels_.right_mm_s && now - last_command_s_ < kRefreshCommandS) return;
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
  wheels_.left_mm_s = left;
  wheels_.right_mm_s = right;
  last_command_s_ = now;
  ++commands_;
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

void Driver::send_stop() {
  if (!link_) return;
  try {  // stop as far as the link still allows
    out_.clear();
    send(config_.protocol == Protocol::Oi ? cmd::drive_direct(0, 0) : cmd::drive_straight(0));
    send(sensor_link_->stop_sending());
    link_->write_some(out_.data(), out_.size());
  } catch (const TransportError&) {
    link_.reset();
  }
  out_.clear();
}

// Only after a lost link: a robot stopped on purpose (bump, cliff,
// controller silent) got its stop over a working link.
void Driver::retry_stop(double now) {
  if (!link_was_lost_ || !link_ || now < next_stop_retry_s_) return;
  next_stop_retry_s_ = now + config_.stop_retry_period_s;
  ++stop_retries_;
  send_stop();
}

void Driver::fail(double now, const std::string& reason, Failure kind) {
  if (state_ == DriverState::Failed) return;
  send_stop();
  next_stop_retry_s_ = now + config_.stop_retry_period_s;
  wheels_ = WheelState{};
  state_ = DriverState::Failed;
  failure_ = reason;
  if (kind == Failure::LinkLost) {
    link_was_lost_ = true;
    driver_events_.push_back({DriverEvent::Kind::LinkLost, now, reason});
  }
  if (!steps_.empty() && steps_.front().started) finish_step(now, StepEvent::Kind::Failed, reason);
  for (const ActiveStep& s : steps_) emit(StepEvent::Kind::Failed, s, now, 0, 0, "driver failed: " + reason);
  steps_.clear();
  ref_ = odometry_.pose();
  sensor_link_->reset();
  ramped_stop_ = RampedStop::None;
  phase_ = Phase::Run;
}

}  // namespace mint::roomba
