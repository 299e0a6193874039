#include "radio/clock_sync.hpp"

namespace mint::radio {

void ClockOffsetEstimator::add(double t0_local_s, double server_s, double t1_local_s) {
  const double round_trip = t1_local_s - t0_local_s;
  if (!(round_trip >= 0.0)) return;
  samples_.push_back({server_s - 0.5 * (t0_local_s + t1_local_s), round_trip});
  while (samples_.size() > window_) samples_.pop_front();
}

const ClockOffsetEstimator::Sample* ClockOffsetEstimator::best() const {
  const Sample* b = nullptr;
  for (const auto& s : samples_)
    if (!b || s.round_trip_s < b->round_trip_s) b = &s;
  return b;
}

double ClockOffsetEstimator::offset_s() const {
  const Sample* b = best();
  return b ? b->offset_s : 0.0;
}

double ClockOffsetEstimator::uncertainty_s() const {
  const Sample* b = best();
  return b ? 0.5 * b->round_trip_s : 0.0;
}

}  // namespace mint::radio
