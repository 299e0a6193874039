#include "tracker/bench/measured_error_model.hpp"

#include <ctime>

namespace mint::bench {

tracker::ErrorModel write_measured_error_model(const tracker::ErrorModelEstimator& samples,
                                               const std::string& command_line, double cycle_s, double latency_ms,
                                               const std::string& path) {
  tracker::ErrorModel model = samples.estimate();
  model.measured_by = command_line;
  char when[32] = {0};
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);
  std::strftime(when, sizeof when, "%Y-%m-%dT%H:%M:%SZ", &utc);
  model.measured_at = when;
  model.measured_on =
      "virtual cameras (tracker/virtual_camera.hpp), calibrated from their own marker frames: the benchmark's six "
      "cases (one camera, seams, a 4-camera corner, rotated and tilted cameras, changing light, blur and noise), "
      "every degradation at once, 6 robots shuttling or circling at up to 500 mm/s";
  model.cycle_s = cycle_s;
  model.latency_ms = latency_ms;
  tracker::write_error_model(model, path);
  return model;
}

}  // namespace mint::bench
