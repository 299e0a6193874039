#pragma once
// The offset of a radio daemon's clock to ours, measured as NTP does: a probe
// leaves at t0 (our clock), the daemon stamps ts (its clock), the answer
// arrives at t1 (ours); offset = ts - (t0 + t1) / 2, good to half the round
// trip. The estimate is the sample of the shortest round trip among the
// last few, the one least disturbed by queueing.
#include <cstddef>
#include <deque>

namespace mint::radio {

class ClockOffsetEstimator {
 public:
  explicit ClockOffsetEstimator(size_t window = 16) : window_(window) {}
  // Ignores samples whose round trip is negative (a clock step).
  void add(double t0_local_s, double server_s, double t1_local_s);
  bool known() const { return !samples_.empty(); }
  // Daemon clock minus ours (0 until a sample is in).
  double offset_s() const;
  // Half the round trip of the sample used: the estimate's error bound.
  double uncertainty_s() const;
  // A daemon time in our clock.
  double to_local(double server_s) const { return server_s - offset_s(); }

 private:
  struct Sample {
    double offset_s, round_trip_s;
  };
  const Sample* best() const;
  size_t window_;
  std::deque<Sample> samples_;
};

}  // namespace mint::radio
