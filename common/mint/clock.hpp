#pragma once
// The one clock every timer in the driver, tracker and controller reads.
// In virtual-time runs it is advanced by the simulation (no wall-clock sleeps);
// in real-time runs it is the steady wall clock.
#include <chrono>

namespace mint {

class Clock {
 public:
  virtual ~Clock() = default;
  // Seconds since the clock's epoch (simulation start for virtual time).
  virtual double now() const = 0;
};

// Advanced explicitly by whoever owns simulated time (the lockstep tick).
class VirtualClock final : public Clock {
 public:
  explicit VirtualClock(double start_s = 0.0) : now_(start_s) {}
  double now() const override { return now_; }
  // Time never goes backwards; a request to do so is ignored.
  void advance_to(double t_s) {
    if (t_s > now_) now_ = t_s;
  }

 private:
  double now_;
};

class WallClock final : public Clock {
 public:
  WallClock() : epoch_(std::chrono::steady_clock::now()) {}
  double now() const override {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - epoch_).count();
  }

 private:
  std::chrono::steady_clock::time_point epoch_;
};

}  // namespace mint
