#include "mobility-agent/realtime_agent.hpp"

#include <sys/eventfd.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <system_error>

namespace mint::agent {

RealTimeAgent::RealTimeAgent(std::unique_ptr<MobilityAgent> inner, double cycle_s, std::size_t outbox_cycles)
    : inner_(std::move(inner)), cycle_s_(cycle_s), outbox_cycles_(outbox_cycles) {
  if (!inner_) throw std::invalid_argument("real-time agent: no inner agent");
  if (outbox_cycles_ < 2) throw std::invalid_argument("real-time agent: the outbox must hold at least 2 cycles");
  if (!(cycle_s_ > 0)) throw std::invalid_argument("real-time agent: cycle must be > 0 s");
  ready_fd_ = eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  if (ready_fd_ < 0) throw std::system_error(errno, std::generic_category(), "real-time agent: eventfd");
}

RealTimeAgent::~RealTimeAgent() {
  {
    const std::lock_guard<std::mutex> lock(queue_mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
  close(ready_fd_);
}

void RealTimeAgent::queue_locked(StepReport report) {
  if (outbox_.size() >= outbox_cycles_) {
    // Full: the oldest cycle goes, but not what the simulation must hear
    // (how moves ended, faults, operator stops): those ride on the next.
    StepReport oldest = std::move(outbox_.front());
    outbox_.pop_front();
    StepReport& next = outbox_.empty() ? report : outbox_.front();
    next.outcomes.insert(next.outcomes.begin(), oldest.outcomes.begin(), oldest.outcomes.end());
    std::vector<AgentEvent> kept;
    for (AgentEvent& e : oldest.events)
      if (e.kind == EventKind::Fault || e.kind == EventKind::Operator || e.kind == EventKind::Overflow)
        kept.push_back(std::move(e));
    next.events.insert(next.events.begin(), kept.begin(), kept.end());
    ++dropped_;
  }
  outbox_.push_back(std::move(report));
  const std::uint64_t one = 1;
  // Cannot fail short of the counter's 2^64 - 2 limit; advance_to() resets it.
  [[maybe_unused]] const ssize_t written = write(ready_fd_, &one, sizeof one);
}

void RealTimeAgent::submit(const MoveRequest& request) {
  const std::lock_guard<std::mutex> lock(inner_mutex_);
  inner_->submit(request);
  const std::lock_guard<std::mutex> queue_lock(queue_mutex_);
  inner_busy_ = true;
}

void RealTimeAgent::operator_stop(const std::string& source) {
  const std::lock_guard<std::mutex> lock(inner_mutex_);
  inner_->operator_stop(source);
  operator_stopped_ = inner_->operator_stopped();
}

void RealTimeAgent::operator_resume(const std::string& source) {
  const std::lock_guard<std::mutex> lock(inner_mutex_);
  inner_->operator_resume(source);
  operator_stopped_ = inner_->operator_stopped();
}

bool RealTimeAgent::operator_stopped() const { return operator_stopped_; }

std::optional<PoseReport> RealTimeAgent::last_pose(const std::string& robot) const {
  const std::lock_guard<std::mutex> lock(inner_mutex_);
  return inner_->last_pose(robot);
}

bool RealTimeAgent::busy() const {
  // Never waits for a running cycle (the simulation thread asks every tick).
  const std::lock_guard<std::mutex> lock(queue_mutex_);
  return !outbox_.empty() || (inner_busy_ && failure_.empty());
}

PoseOrigin RealTimeAgent::pose_source() const { return inner_->pose_source(); }

long RealTimeAgent::overruns() const {
  const std::lock_guard<std::mutex> lock(queue_mutex_);
  return overruns_;
}

long RealTimeAgent::dropped_cycles() const {
  const std::lock_guard<std::mutex> lock(queue_mutex_);
  return dropped_;
}

void RealTimeAgent::start(double t_s) {
  started_ = true;
  // The testbed catches up to the simulation's start first, so requests are
  // planned from where the robots are at t_s.
  StepReport caught_up = inner_->advance_to(t_s);
  for (PoseReport& p : caught_up.poses) p.captured_wall_s = 0.0;  // before real time began: no lag to measure
  {
    const std::lock_guard<std::mutex> lock(queue_mutex_);
    inner_busy_ = inner_->busy();
    queue_locked(std::move(caught_up));
  }
  t0_s_ = t_s;
  wall0_ = WallClock::now();
  thread_ = std::thread([this] { run(); });
}

void RealTimeAgent::run() {
  const auto wall_of = [this](double t_s) {
    return wall0_ + std::chrono::duration_cast<WallClock::duration>(std::chrono::duration<double>(t_s - t0_s_));
  };
  const auto sim_now = [this] { return t0_s_ + std::chrono::duration<double>(WallClock::now() - wall0_).count(); };
  // Cycles sit on the cycle grid, as in virtual time.
  double next = (std::floor(t0_s_ / cycle_s_ + 1e-9) + 1.0) * cycle_s_;
  for (;;) {
    {
      std::unique_lock<std::mutex> lock(queue_mutex_);
      if (wake_.wait_until(lock, wall_of(next), [this] { return stop_; })) return;
    }
    const double late_s = sim_now() - next;
    StepReport report;
    const double captured = monotonic_now_s();
    bool still_busy = false;
    try {
      const std::lock_guard<std::mutex> lock(inner_mutex_);
      report = inner_->advance_to(next);
      still_busy = inner_->busy();
    } catch (const std::exception& e) {
      const std::lock_guard<std::mutex> lock(queue_mutex_);
      failure_ = e.what();
      StepReport fault;
      fault.events.push_back({next, "", EventKind::Fault, std::string("real-time loop stopped: ") + e.what()});
      queue_locked(std::move(fault));
      return;
    }
    for (PoseReport& p : report.poses)
      if (p.captured_wall_s == 0.0) p.captured_wall_s = captured;
    {
      const std::lock_guard<std::mutex> lock(queue_mutex_);
      // An empty cycle (nothing moving, no static robot due) wakes no one,
      // not even when it started late: it delayed nothing (overruns() still
      // counts it).
      const bool has_news =
          !report.poses.empty() || !report.outcomes.empty() || !report.events.empty() || !report.plans.empty();
      if (late_s > cycle_s_) {
        ++overruns_;
        if (has_news)
          report.events.push_back({next, "", EventKind::Overrun,
                                   "cycle started " + std::to_string(static_cast<long>(late_s * 1000)) + " ms late"});
      }
      if (has_news) queue_locked(std::move(report));
      inner_busy_ = still_busy;  // with its report: busy() never misses the last outcome
    }
    next += cycle_s_;
    // Far behind: the inner agent catches up inside one call (its robots
    // must not jump), from the grid point at the current time.
    const double now = sim_now();
    if (now > next + cycle_s_) next = std::floor(now / cycle_s_ + 1e-9) * cycle_s_;
  }
}

void RealTimeAgent::keep_camera_rois(bool keep) {
  const std::lock_guard<std::mutex> lock(inner_mutex_);
  inner_->keep_camera_rois(keep);
}

CameraRois RealTimeAgent::camera_rois(const std::string& camera) const {
  const std::lock_guard<std::mutex> lock(inner_mutex_);
  return inner_->camera_rois(camera);
}

StepReport RealTimeAgent::advance_to(double t_s) {
  if (!started_) start(t_s);
  StepReport out;
  const std::lock_guard<std::mutex> lock(queue_mutex_);
  // Everything up to t_s (a cycle the wall clock has reached but the
  // simulation not yet stays queued for the next call).
  constexpr double kSlack = 1e-6;
  while (!outbox_.empty()) {
    StepReport& r = outbox_.front();
    bool future = false;
    for (const PoseReport& p : r.poses) future = future || p.t_s > t_s + kSlack;
    for (const MoveOutcome& o : r.outcomes) future = future || o.t_s > t_s + kSlack;
    for (const AgentEvent& e : r.events) future = future || e.t_s > t_s + kSlack;
    for (const PlannedPath& p : r.plans) future = future || p.t_s > t_s + kSlack;
    if (future) break;
    append(out, r);
    outbox_.pop_front();
  }
  if (dropped_ > dropped_reported_) {
    out.events.push_back({t_s, "", EventKind::Overflow,
                          "real-time outbox full (" + std::to_string(outbox_cycles_) +
                              " cycles not taken by the simulation): the poses and events of " +
                              std::to_string(dropped_ - dropped_reported_) + " cycles dropped, every outcome kept"});
    dropped_reported_ = dropped_;
  }
  // A report the simulation has not reached yet keeps the descriptor readable.
  if (outbox_.empty()) {
    std::uint64_t count = 0;
    [[maybe_unused]] const ssize_t read_bytes = read(ready_fd_, &count, sizeof count);  // EAGAIN if already clear
  }
  return out;
}

}  // namespace mint::agent
