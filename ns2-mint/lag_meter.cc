#include "ns2-mint/lag_meter.hpp"

#include <algorithm>
#include <cmath>

namespace mint::ns2 {
namespace {

double percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const size_t i = static_cast<size_t>(std::ceil(q * static_cast<double>(v.size()))) - 1;
  return v[std::min(i, v.size() - 1)];
}

double r3(double v) { return std::round(v * 1000.0) / 1000.0; }

}  // namespace

void LagMeter::record(double lag_ms) { samples_.push_back(lag_ms); }

nlohmann::json LagMeter::summary() const {
  nlohmann::json s = {{"n", samples_.size()}, {"slop_ms", kSlopMs}};
  if (samples_.empty()) return s;
  double sum = 0;
  for (double v : samples_) sum += v;
  std::array<long, kBinEdgesMs.size() + 1> bins{};
  long over_slop = 0;
  for (double v : samples_) {
    const auto edge = std::lower_bound(kBinEdgesMs.begin(), kBinEdgesMs.end(), v);
    ++bins[static_cast<size_t>(edge - kBinEdgesMs.begin())];
    over_slop += v > kSlopMs;
  }
  nlohmann::json histogram = nlohmann::json::array();
  for (size_t i = 0; i < kBinEdgesMs.size(); ++i) histogram.push_back({{"le", kBinEdgesMs[i]}, {"count", bins[i]}});
  histogram.push_back({{"gt", kBinEdgesMs.back()}, {"count", bins.back()}});
  s["mean_ms"] = r3(sum / static_cast<double>(samples_.size()));
  s["p50_ms"] = r3(percentile(samples_, 0.50));
  s["p95_ms"] = r3(percentile(samples_, 0.95));
  s["max_ms"] = r3(*std::max_element(samples_.begin(), samples_.end()));
  s["over_slop"] = over_slop;
  s["histogram_ms"] = histogram;
  return s;
}

}  // namespace mint::ns2
