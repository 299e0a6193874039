#pragma once
// The SIFT tracker's measured error model (the testbed file's
// `pose_source: model`): what `./mint bench tracking` measured of the real
// tracker on rendered frames, as a small YAML file it writes
// (`--write-error-model FILE`; the checked-in tracker/error_model.yaml is
// built in as the default). Errors are in the robot's own frame (along its
// heading, across it), because motion blur and a tag's shape make them
// differ; consecutive cycles' errors are correlated (the same tag seen
// again), so each axis is an AR(1) process with the measured lag-1
// correlation. Detection is a two-state chain (tracked / lost) per cycle.
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "mint/geometry.hpp"

namespace mint::tracker {

class ErrorModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct AxisError {
  double bias = 0.0;         // mean error
  double sigma = 0.0;        // standard deviation about the mean
  double correlation = 0.0;  // lag-1 (one cycle) autocorrelation, [0, 0.95]
};

struct ErrorModel {
  // Provenance: how, when and on what it was measured.
  std::string measured_by;  // the command line
  std::string measured_at;  // UTC, ISO 8601
  std::string measured_on;  // what the frames were (virtual cameras, degradations, speeds)
  long samples = 0;         // robot-cycles behind the figures
  double cycle_s = 0.05;    // the cycle the correlations and chain are per

  AxisError along_in;     // position error along the robot's heading, inches
  AxisError across_in;    // and across it (left positive)
  AxisError heading_deg;  // heading error, degrees (CCW positive)

  double detect_rate = 1.0;       // samples with a pose
  double lose_per_cycle = 0.0;    // P(no pose next cycle | a pose this cycle)
  double regain_per_cycle = 1.0;  // P(a pose next cycle | none this cycle); 1 when no loss was seen
  long losses_seen = 0;           // tracked -> lost transitions behind lose_per_cycle

  double reported_error_in = 0.0;  // mean of the tracker's own 1-sigma estimate (err_in)
  double inliers = 0.0;            // mean inliers of a pose
  double latency_ms = 0.0;         // capture to pose on the wall clock (0 in lockstep, where a cycle takes no time)
};

// Reads a model file; every problem names the file and line. `source_name`
// is what messages call it (the path, or the built-in default's name).
ErrorModel parse_error_model(const std::string& yaml_text, const std::string& source_name);
ErrorModel load_error_model(const std::string& path);
// The model measured into tracker/error_model.yaml when this build was made.
ErrorModel default_error_model();
std::string format_error_model(const ErrorModel& model);  // the file's text
void write_error_model(const ErrorModel& model, const std::string& path);

// Builds a model from the benchmark's samples: per sequence (one robot in one
// run, cycles in order) whether a pose was reported, and against the truth.
class ErrorModelEstimator {
 public:
  void add(const std::string& sequence, bool found, const Pose2& reported, const Pose2& truth,
           double reported_error_in = 0.0, int inliers = 0);
  long samples() const { return samples_; }
  // Throws ErrorModelError when there is too little to estimate from.
  ErrorModel estimate() const;

 private:
  struct Sample {
    bool found;
    double along, across, heading_deg;
  };
  std::map<std::string, std::vector<Sample>> sequences_;
  double error_in_sum_ = 0, inliers_sum_ = 0;
  long samples_ = 0, found_ = 0;
};

}  // namespace mint::tracker
