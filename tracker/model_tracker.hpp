#pragma once
// pose_source: model — the tracker replaced by its measured error model
// (error_model.hpp): no rendering, no SIFT. Each cycle it turns the virtual
// robots' true poses into what the SIFT tracker would have reported: the
// same RobotTrack fields, poses off by the model's correlated along/across
// and heading errors, lost and found by the model's detection chain, lost
// outside every camera's view, static robots re-measured at the tracker's
// rescan rate (one per cycle, most overdue first), moving ones every cycle.
// Deterministic for a seed. Tracks say source "model".
#include <random>
#include <string>
#include <vector>

#include "tracker/camera_model.hpp"
#include "tracker/error_model.hpp"
#include "tracker/tracker.hpp"

namespace mint::tracker {

struct ModelTrackerOptions {
  double static_rescan_s = TrackerOptions{}.static_rescan_s;
  int static_rescans_per_cycle = TrackerOptions{}.static_rescans_per_cycle;
  int max_cameras_per_robot = TrackerOptions{}.max_cameras_per_robot;
};

class ModelTracker {
 public:
  // `cameras`: where each camera looks (a robot is visible when its centre
  // is in a camera's image). Throws ErrorModelError for no cameras or
  // duplicate robot ids.
  ModelTracker(ErrorModel model, std::vector<std::string> robot_ids, std::vector<CameraModel> cameras, unsigned seed,
               ModelTrackerOptions options = {});

  // One cycle at time t: `truth` is every robot's true pose (construction
  // order), `predictions` as for Tracker::track (moving or static). With
  // `latency_s` > 0 (real time) a pose is the one of latency_s ago,
  // extrapolated back along `true_velocity_in_s`, and measured_at_s says so.
  std::vector<RobotTrack> track(double t_s, const std::vector<Prediction>& predictions, const std::vector<Pose2>& truth,
                                const std::vector<Point2>& true_velocity_in_s, double latency_s = 0.0);

  const ErrorModel& model() const { return model_; }

 private:
  struct RobotState {
    std::string id;
    RobotTrack last;
    bool known = false;    // measured at least once
    bool detected = true;  // the detection chain's state
    Pose2 error;           // the AR(1) errors: along, across (in), heading (rad)
    bool error_started = false;
    double error_at_s = 0;  // when the errors were last drawn
  };
  RobotTrack measure(RobotState& s, double t_s, const Pose2& truth);
  std::vector<std::string> cameras_seeing(const Point2& p) const;
  double ar1(double previous, const AxisError& a, double cycles, bool started);

  ErrorModel model_;
  std::vector<RobotState> robots_;
  std::vector<CameraModel> cameras_;
  ModelTrackerOptions options_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
};

}  // namespace mint::tracker
