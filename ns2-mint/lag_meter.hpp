#pragma once
// Real-time mode: the lag between a pose's capture (its tracking cycle
// grabbing the frames) and its arrival in the simulation (the tick that
// writes it into the MobileNode), collected as a histogram. ns-2's RealTime
// scheduler tolerates 10 ms of slop; the summary says how many poses came
// later than that.
//
// Memory is bounded whatever the run's length: counts in fixed bins, not
// samples. n, mean, max, over_slop and the coarse histogram are exact; the
// percentiles come from fine logarithmic bins and are within 1 % of the
// exact (nearest-rank) value.
#include <array>
#include <cstddef>
#include <cstdint>

#include <nlohmann/json.hpp>

namespace mint::ns2 {

class LagMeter {
 public:
  // Upper bin edges in ms; the last bin holds everything above the last edge.
  static constexpr std::array<double, 8> kBinEdgesMs = {1, 2, 5, 10, 20, 50, 100, 200};
  static constexpr double kSlopMs = 10.0;
  // The fine bins: each 1 % wider than the one before, from kFineLowMs
  // (below it: the first bin) to 10^kFineDecades times that (above: the last).
  static constexpr double kFineLowMs = 0.01;
  static constexpr double kFineGrowth = 1.01;
  static constexpr std::size_t kFineBins = 1900;  // 0.01 ms .. ~1.6e6 ms

  void record(double lag_ms);
  std::size_t count() const { return n_; }
  // {"n","mean_ms","p50_ms","p95_ms","max_ms","over_slop","slop_ms","histogram_ms":[{"le",count}...,{"gt",count}]}
  nlohmann::json summary() const;

 private:
  double percentile(double q) const;

  std::size_t n_ = 0;
  double sum_ms_ = 0, min_ms_ = 0, max_ms_ = 0;
  long over_slop_ = 0;
  std::array<long, kBinEdgesMs.size() + 1> coarse_{};
  std::array<std::uint32_t, kFineBins> fine_{};
};

}  // namespace mint::ns2
