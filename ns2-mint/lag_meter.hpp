#pragma once
// Real-time mode: the lag between a pose's capture (its tracking cycle
// grabbing the frames) and its arrival in the simulation (the tick that
// writes it into the MobileNode), collected as a histogram. ns-2's RealTime
// scheduler tolerates 10 ms of slop; the summary says how many poses came
// later than that.
#include <array>
#include <cstddef>
#include <vector>

#include <nlohmann/json.hpp>

namespace mint::ns2 {

class LagMeter {
 public:
  // Upper bin edges in ms; the last bin holds everything above the last edge.
  static constexpr std::array<double, 8> kBinEdgesMs = {1, 2, 5, 10, 20, 50, 100, 200};
  static constexpr double kSlopMs = 10.0;

  void record(double lag_ms);
  std::size_t count() const { return samples_.size(); }
  // {"n","mean_ms","p50_ms","p95_ms","max_ms","over_slop","slop_ms","histogram_ms":[{"le",count}...,{"gt",count}]}
  nlohmann::json summary() const;

 private:
  std::vector<double> samples_;
};

}  // namespace mint::ns2
