#pragma once
// The kinematic agent (a MobilityAgent, no testbed behind it): ideal
// differential-drive robots that turn in place, then drive straight to the
// target at the requested speed. Poses are
// the model's own state and are labelled "ground-truth" — no tracker is
// involved. Useful as a reference and for scripts that only need motion.
#include <map>
#include <optional>
#include <string>

#include "mobility-agent/agent.hpp"
#include "testbed/testbed_config.hpp"

namespace mint::agent {

class KinematicAgent final : public MobilityAgent {
 public:
  explicit KinematicAgent(const TestbedConfig& config);

  void submit(const MoveRequest& request) override;
  StepReport advance_to(double t_s) override;
  std::optional<PoseReport> last_pose(const std::string& robot) const override;
  bool busy() const override;
  PoseOrigin pose_source() const override { return PoseOrigin::GroundTruth; }
  void operator_stop(const std::string& source) override;
  void operator_resume(const std::string& source) override;
  bool operator_stopped() const override { return operator_stopped_; }

  // Half the Roomba's wheel base: turning in place at wheel speed v
  // gives an angular rate of v / kHalfWheelBaseMm rad/s.
  static constexpr double kHalfWheelBaseMm = testbed::nominal_wheelbase_mm(testbed::Protocol::Sci) / 2.0;
  static constexpr double kIntegrationStepS = 0.005;

 private:
  struct Move {
    MoveRequest request;
    bool turning = true;
    double path_in = 0.0;
  };
  struct Robot {
    RobotConfig config;
    Pose2 pose;
    std::optional<Move> move;
    bool report_pending = true;  // report once after stopping, and at start
  };

  // The outcome of the robot's move ending now, not arrived.
  MoveOutcome ended(const Robot& robot, MoveEnd how) const;
  // Advances one robot by dt; returns an outcome when its move finishes.
  std::optional<MoveOutcome> integrate(Robot& robot, double dt, double t_end);

  std::map<std::string, Robot> robots_;
  double now_s_ = 0.0;
  StepReport pending_;  // what submit() produced (e.g. superseded outcomes)
  bool operator_stopped_ = false;
};

}  // namespace mint::agent
