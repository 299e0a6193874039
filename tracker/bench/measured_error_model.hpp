#pragma once
// `mint-bench-tracking --write-error-model FILE`: the SIFT tracker's error
// model (tracker/error_model.hpp) from the benchmark's own samples, with
// where, when and how it was measured.
#include <string>

#include "tracker/error_model.hpp"

namespace mint::bench {

// Writes FILE; throws tracker::ErrorModelError when the samples do not
// make a model or the file cannot be written. `latency_ms`: the tracker's
// processing of one predictive cycle (what a pose waits on the wall clock;
// its CPU time on all threads, which another load on the machine does not
// inflate, and which the wall time on an idle machine does not exceed).
tracker::ErrorModel write_measured_error_model(const tracker::ErrorModelEstimator& samples,
                                               const std::string& command_line, double cycle_s, double latency_ms,
                                               const std::string& path);

}  // namespace mint::bench
