#include "ns2-mint/lag_meter.hpp"

#include <algorithm>
#include <cmath>

namespace mint::ns2 {
namespace {

double r3(double v) { return std::round(v * 1000.0) / 1000.0; }

const double kLogGrowth = std::log(LagMeter::kFineGrowth);

// Fine bin i holds (low * growth^(i-1), low * growth^i]; bin 0 everything up to low.
std::size_t fine_bin(double ms) {
  if (!(ms > LagMeter::kFineLowMs)) return 0;
  const double i = std::ceil(std::log(ms / LagMeter::kFineLowMs) / kLogGrowth - 1e-9);
  return static_cast<std::size_t>(std::min(i, static_cast<double>(LagMeter::kFineBins - 1)));
}

double fine_upper_edge(std::size_t i) { return LagMeter::kFineLowMs * std::pow(LagMeter::kFineGrowth, double(i)); }

}  // namespace

void LagMeter::record(double lag_ms) {
  if (!std::isfinite(lag_ms)) return;  // a clock fault, not a lag
  min_ms_ = n_ == 0 ? lag_ms : std::min(min_ms_, lag_ms);
  max_ms_ = n_ == 0 ? lag_ms : std::max(max_ms_, lag_ms);
  ++n_;
  sum_ms_ += lag_ms;
  over_slop_ += lag_ms > kSlopMs;
  const auto edge = std::lower_bound(kBinEdgesMs.begin(), kBinEdgesMs.end(), lag_ms);
  ++coarse_[static_cast<std::size_t>(edge - kBinEdgesMs.begin())];
  auto& bin = fine_[fine_bin(lag_ms)];
  if (bin < UINT32_MAX) ++bin;
}

// Nearest rank: the ceil(q n)-th smallest sample, as the upper edge of the
// fine bin holding it (within the observed range).
double LagMeter::percentile(double q) const {
  const std::size_t rank = std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(q * static_cast<double>(n_))));
  std::size_t seen = 0;
  for (std::size_t i = 0; i < fine_.size(); ++i) {
    seen += fine_[i];
    if (seen >= rank) return std::clamp(fine_upper_edge(i), min_ms_, max_ms_);
  }
  return max_ms_;
}

nlohmann::json LagMeter::summary() const {
  nlohmann::json s = {{"n", n_}, {"slop_ms", kSlopMs}};
  if (n_ == 0) return s;
  nlohmann::json histogram = nlohmann::json::array();
  for (std::size_t i = 0; i < kBinEdgesMs.size(); ++i)
    histogram.push_back({{"le", kBinEdgesMs[i]}, {"count", coarse_[i]}});
  histogram.push_back({{"gt", kBinEdgesMs.back()}, {"count", coarse_.back()}});
  s["mean_ms"] = r3(sum_ms_ / static_cast<double>(n_));
  s["p50_ms"] = r3(percentile(0.50));
  s["p95_ms"] = r3(percentile(0.95));
  s["max_ms"] = r3(max_ms_);
  s["over_slop"] = over_slop_;
  s["histogram_ms"] = histogram;
  return s;
}

}  // namespace mint::ns2
