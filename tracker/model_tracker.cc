#include "tracker/model_tracker.hpp"

#include <algorithm>
#include <cmath>
#include <set>

namespace mint::tracker {

ModelTracker::ModelTracker(ErrorModel model, std::vector<std::string> robot_ids, std::vector<CameraModel> cameras,
                           unsigned seed, ModelTrackerOptions options)
    : model_(std::move(model)), cameras_(std::move(cameras)), options_(options), rng_(0x6d6f64656cULL ^ seed) {
  if (cameras_.empty()) throw ErrorModelError("pose_source model: the testbed needs cameras (none configured)");
  std::set<std::string> ids;
  for (auto& id : robot_ids) {
    if (!ids.insert(id).second) throw ErrorModelError("pose_source model: robot id " + id + " is used twice");
    RobotState s;
    s.id = id;
    s.last.robot_id = id;
    s.last.source = agent::PoseOrigin::Model;
    robots_.push_back(std::move(s));
  }
}

std::vector<std::string> ModelTracker::cameras_seeing(const Point2& p) const {
  std::vector<std::string> ids;
  for (const auto& c : cameras_)
    if (static_cast<int>(ids.size()) < options_.max_cameras_per_robot && c.sees(p)) ids.push_back(c.id());
  return ids;
}

// `cycles` steps of a stationary AR(1) process with the axis' deviation and
// per-cycle correlation (its first value drawn from the stationary law): a
// static robot's rescans a second apart are nearly independent.
double ModelTracker::ar1(double previous, const AxisError& a, double cycles, bool started) {
  const double n = normal_(rng_) * a.sigma;
  if (!started) return n;
  const double rho = std::pow(a.correlation, std::max(1.0, cycles));
  return rho * previous + std::sqrt(1.0 - rho * rho) * n;
}

RobotTrack ModelTracker::measure(RobotState& s, double t_s, const Pose2& truth) {
  RobotTrack tr = s.last;
  tr.measured = true;
  tr.cameras = cameras_seeing({truth.x, truth.y});
  // The chain moves on every measurement, in view or not, so the draws do
  // not depend on where the robots are.
  const double u = uniform_(rng_);
  s.detected = s.detected ? u >= model_.lose_per_cycle : u < model_.regain_per_cycle;
  const double cycles = std::round((t_s - s.error_at_s) / model_.cycle_s);
  s.error.x = ar1(s.error.x, model_.along_in, cycles, s.error_started);
  s.error.y = ar1(s.error.y, model_.across_in, cycles, s.error_started);
  s.error.theta = ar1(s.error.theta, model_.heading_deg, cycles, s.error_started);
  s.error_started = true;
  s.error_at_s = t_s;
  if (tr.cameras.empty() || !s.detected) {
    tr.lost = true;
    tr.reason = tr.cameras.empty() ? "outside every camera's view" : "not detected (error model)";
    tr.cameras.clear();
    tr.features = tr.inliers = 0;
    return tr;
  }
  const double along = model_.along_in.bias + s.error.x, across = model_.across_in.bias + s.error.y;
  const double c = std::cos(truth.theta), sn = std::sin(truth.theta);
  tr.pose = {truth.x + along * c - across * sn, truth.y + along * sn + across * c,
             wrap_angle(truth.theta + (model_.heading_deg.bias + s.error.theta) * kPi / 180.0)};
  tr.lost = false;
  tr.reason.clear();
  tr.measured_at_s = t_s;
  tr.error_in = model_.reported_error_in;
  tr.error_deg = model_.heading_deg.sigma;
  const double var_xy =
      0.5 * (model_.along_in.sigma * model_.along_in.sigma + model_.across_in.sigma * model_.across_in.sigma);
  const double sigma_rad = model_.heading_deg.sigma * kPi / 180.0;
  tr.covariance = cv::Matx33d(var_xy, 0, 0, 0, var_xy, 0, 0, 0, sigma_rad * sigma_rad);
  tr.features = tr.inliers = static_cast<int>(std::lround(model_.inliers));
  s.known = true;
  return tr;
}

std::vector<RobotTrack> ModelTracker::track(double t_s, const std::vector<Prediction>& predictions,
                                            const std::vector<Pose2>& truth,
                                            const std::vector<Point2>& true_velocity_in_s, double latency_s) {
  if (truth.size() != robots_.size() || true_velocity_in_s.size() != robots_.size())
    throw TrackerError("model tracker: " + std::to_string(truth.size()) + " true poses for " +
                       std::to_string(robots_.size()) + " robots");
  std::vector<const Prediction*> pred(robots_.size(), nullptr);
  for (const auto& p : predictions) {
    size_t k = 0;
    while (k < robots_.size() && robots_[k].id != p.robot_id) ++k;
    if (k == robots_.size()) throw TrackerError("model tracker: prediction for unknown robot '" + p.robot_id + "'");
    pred[k] = &p;
  }
  // As the SIFT tracker: unknown/lost robots and moving ones every cycle,
  // static ones when their rescan is due (the most overdue first).
  std::vector<size_t> every_cycle, static_due;
  for (size_t k = 0; k < robots_.size(); ++k) {
    const RobotState& s = robots_[k];
    if (!s.known || s.last.lost || (pred[k] && (pred[k]->moving || pred[k]->rescan)))
      every_cycle.push_back(k);
    else if (t_s - s.last.measured_at_s >= options_.static_rescan_s - 1e-9)
      static_due.push_back(k);
  }
  std::stable_sort(static_due.begin(), static_due.end(),
                   [&](size_t a, size_t b) { return robots_[a].last.measured_at_s < robots_[b].last.measured_at_s; });
  if (options_.static_rescans_per_cycle > 0 &&
      static_due.size() > static_cast<size_t>(options_.static_rescans_per_cycle))
    static_due.resize(static_cast<size_t>(options_.static_rescans_per_cycle));
  every_cycle.insert(every_cycle.end(), static_due.begin(), static_due.end());
  std::sort(every_cycle.begin(), every_cycle.end());  // draws in robot order: deterministic

  std::vector<RobotTrack> result;
  for (size_t k = 0; k < robots_.size(); ++k) {
    RobotState& s = robots_[k];
    if (!std::binary_search(every_cycle.begin(), every_cycle.end(), k)) {
      RobotTrack between = s.last;
      between.measured = false;
      result.push_back(between);
      continue;
    }
    Pose2 at = truth[k];
    at.x -= true_velocity_in_s[k].x * latency_s;
    at.y -= true_velocity_in_s[k].y * latency_s;
    // Found wherever it is, as a full scan would (the model never searches
    // around a prediction): for an unknown, lost or rescanned robot.
    const bool scanned = !s.known || s.last.lost || (pred[k] && pred[k]->rescan);
    s.last = measure(s, t_s - latency_s, at);
    result.push_back(s.last);
    result.back().full_scan = scanned && !s.last.lost;
  }
  return result;
}

}  // namespace mint::tracker
