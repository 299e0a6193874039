#pragma once
// Real-time mode (ns-2's RealTime scheduler): the testbed runs on its own
// thread, paced by the wall clock, and the simulation drains what it
// reported. The inner agent (the virtual testbed, whose virtual robots are
// then paced by the wall clock, or a remote mint-agent) is advanced one
// tracking cycle at a time on the cycle grid, each cycle when the wall clock
// reaches it; every pose carries the wall-clock time its frames were in
// hand (the testbed stamps it; else the start of its cycle), so the
// simulation can measure the lag from capture to arrival.
//
// Time: simulation time t corresponds to wall time wall0 + (t - t0), where
// (t0, wall0) is the first call (ns-2's RealTime scheduler keeps its clock
// on the wall clock the same way). advance_to(T) never waits: it returns
// every report whose time is <= T.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "mobility-agent/agent.hpp"

namespace mint::agent {

class RealTimeAgent final : public MobilityAgent {
 public:
  // The outbox holds at most this many cycles' reports (a simulation that
  // stops draining must not grow the process without bound): when full,
  // the oldest cycle's poses and events are dropped (its outcomes, faults
  // and operator events are kept, carried into the next cycle), counted,
  // and said by an "overflow" event when the simulation drains again.
  static constexpr std::size_t kDefaultOutboxCycles = 1200;  // a minute at 50 ms

  // `cycle_s`: the tracking/control cycle of the inner agent.
  RealTimeAgent(std::unique_ptr<MobilityAgent> inner, double cycle_s,
                std::size_t outbox_cycles = kDefaultOutboxCycles);
  ~RealTimeAgent() override;  // stops the thread

  // Forwarded to the inner agent at once (waits for a running cycle to end).
  void submit(const MoveRequest& request) override;
  // Starts the thread on the first call; then drains reports up to t_s.
  StepReport advance_to(double t_s) override;
  std::optional<PoseReport> last_pose(const std::string& robot) const override;
  bool busy() const override;
  PoseOrigin pose_source() const override;
  // Forwarded to the inner agent at once (after a running cycle); the stop
  // reaches the robots before the next cycle starts.
  void operator_stop(const std::string& source) override;
  void operator_resume(const std::string& source) override;
  bool operator_stopped() const override;  // never waits for a running cycle
  void keep_camera_rois(bool keep) override;  // between cycles
  CameraRois camera_rois(const std::string& camera) const override;
  // Readable from when a cycle's report is queued until advance_to() has
  // taken every queued report (an eventfd).
  int reports_ready_fd() const override { return ready_fd_; }

  // Cycles that started more than one cycle late (the testbed could not keep
  // up with the wall clock); also reported as "overrun" events.
  long overruns() const;
  // Cycles whose poses and events the full outbox dropped.
  long dropped_cycles() const;

 private:
  using WallClock = std::chrono::steady_clock;
  void start(double t_s);
  void run();
  // With queue_mutex_ held: queues a report and makes ready_fd_ readable.
  void queue_locked(StepReport report);

  std::unique_ptr<MobilityAgent> inner_;
  const double cycle_s_;
  mutable std::mutex inner_mutex_;  // the inner agent: one caller at a time
  mutable std::mutex queue_mutex_;  // outbox_, inner_busy_, stop_, overruns_, failure_
  std::condition_variable wake_;
  std::deque<StepReport> outbox_;  // one entry per cycle, oldest first, at most outbox_cycles_
  const std::size_t outbox_cycles_;
  long dropped_ = 0, dropped_reported_ = 0;  // under queue_mutex_
  int ready_fd_ = -1;              // readable exactly while outbox_ holds a report (set and cleared under queue_mutex_)
  bool inner_busy_ = false;        // as of the last report queued (or a submit since)
  bool stop_ = false;
  long overruns_ = 0;
  std::string failure_;                        // the inner agent threw on the thread: reported, then the loop ends
  std::atomic<bool> operator_stopped_{false};  // mirrors the inner agent's latch
  bool started_ = false;
  double t0_s_ = 0;
  WallClock::time_point wall0_;
  std::thread thread_;
};

}  // namespace mint::agent
