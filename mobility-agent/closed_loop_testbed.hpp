#pragma once
// The closed-loop testbed (named for the loop, not for "virtual": it also
// drives real hardware, see below). Embedded default: virtual Roombas (roomba/)
// speaking SCI/OI byte for byte to the real drivers over socketpairs,
// virtual overhead cameras (tracker/) rendering the arena for the real SIFT
// tracker, and the Controller in between. Only the photons and the motors
// are simulated. Ground truth (the virtual Roombas' poses) reaches the
// cameras' renderer and nothing else: poses reported upward are "sift".
//
// Cameras with a `server:` in the testbed file are not opened here: a camera
// server process owns them, the tracker sends it ROIs and pools the pairs it
// returns, and every request carries the virtual robots' true poses in its
// separate virtual scene part (for the server's renderer only).
//
// Robots with a `noded:` are driven through their mint-noded process
// (roomba::NodedClient): each cycle the noded gets "advance to T" instead
// of the in-process lockstep, and its reply's renderer-only truth is what
// the scene draws.
//
// Virtual time: one injected clock; advance_to(T) runs tracking cycles of
// cycle_s up to T. In each: the robots and drivers exchange bytes in
// lockstep sub-steps, the scene takes the robots' true poses, the tracker
// runs a predictive cycle, the controller updates.
//
// Wall-clock time (real-time mode, run by agent::RealTimeAgent one cycle
// as the wall clock reaches it): the same, and real hardware may join —
// serial robots through their mint-noded (its driver runs on the wall
// clock; each cycle fetches its status) and calibrated real cameras (V4L2,
// video or image files) opened here or served by a camera server. Real
// robots are not drawn by virtual cameras; the cameras see them.
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "mint/clock.hpp"
#include "mobility-agent/agent.hpp"
#include "mobility-agent/controller.hpp"
#include "mobility-agent/controller_faults.hpp"
#include "testbed/testbed_config.hpp"
#include "roomba/lockstep.hpp"
#include "roomba/noded/noded_client.hpp"
#include "tracker/scene.hpp"
#include "tracker/tracker.hpp"
#include "tracker/virtual_camera.hpp"

namespace mint::tracker::server {
class PooledCameraServers;
struct VirtualRobotState;
}  // namespace mint::tracker::server
namespace mint::tracker {
class ModelTracker;
}
namespace mint::tracker::calibrate {
class MarkerWatch;
class PiggybackSource;
struct MarkerLayout;
}  // namespace mint::tracker::calibrate

namespace mint::agent {

class ClosedLoopTestbed final : public MobilityAgent {
 public:
  // Throws TestbedError naming what the testbed file asks for that this
  // testbed cannot provide (in virtual time a real camera or serial robot;
  // a bad tag, a camera server that does not answer or does not serve its
  // camera, ...).
  explicit ClosedLoopTestbed(const TestbedConfig& config, ControllerConfig controller = {},
                             TestbedTime time = TestbedTime::Virtual);
  ~ClosedLoopTestbed() override;

  void submit(const MoveRequest& request) override;
  StepReport advance_to(double t_s) override;
  std::optional<PoseReport> last_pose(const std::string& robot) const override;
  bool busy() const override;
  PoseOrigin pose_source() const override { return model_ ? PoseOrigin::Model : PoseOrigin::Sift; }
  void operator_stop(const std::string& source) override;
  void operator_resume(const std::string& source) override;
  bool operator_stopped() const override;
  void keep_camera_rois(bool keep) override;
  CameraRois camera_rois(const std::string& camera) const override;

  // For tests and benchmarks (never for the controller): the true pose.
  Pose2 true_pose(const std::string& robot) const;
  roomba::VirtualRobotLink& link(const std::string& robot);  // in-process robots only
  tracker::VirtualCamera& camera(const std::string& id);     // a local camera
  tracker::Scene& scene();                                   // not with pose_source: model (std::logic_error)
  const tracker::CycleStats& last_tracking_cycle() const;    // empty with pose_source: model
  // A covered (or torn-off) tag, for fault injection: no camera finds the
  // robot until uncovered. Full vision: its tag is not rendered; model
  // poses: its track is reported lost.
  void cover_tag(const std::string& robot, bool covered);

 private:
  // The constructor's steps: each robot's driver (in process or its noded)
  // and tag, then the cameras the tracker reads.
  struct RobotSetUp {
    tracker::TagLibrary tags;
    std::set<std::string> tag_files;  // resolved: two names for one image are one tag
    std::vector<tracker::TrackedRobot> tracked;
    std::vector<ControlledRobot> controlled;
  };
  roomba::RobotPort* drive_robot(size_t i);
  void add_robot(size_t i, bool model, RobotSetUp& set_up);
  std::vector<tracker::TrackerCamera> open_cameras();
  void cycle(double t_s, StepReport& report);
  // The tracker against the renderer's truth (virtual robots in this
  // process), summed since the start and reported every kTruthReportEveryS
  // as a "tracking" event: how good the twin's tracking was, for benchmarks.
  void score_tracking(double t_s, const std::vector<tracker::Prediction>& predictions,
                      const std::vector<tracker::RobotTrack>& tracks, StepReport& report);
  static constexpr double kTruthReportEveryS = 1.0;
  struct TruthScore {
    long moving = 0, detected = 0;
    double err_sum_in = 0, err_max_in = 0;
    double next_report_s = kTruthReportEveryS;
  };
  TruthScore truth_score_;
  std::vector<tracker::RobotTrack> track_by_model(double t_s, const std::vector<tracker::Prediction>& predictions,
                                                  const std::vector<tracker::server::VirtualRobotState>& truth,
                                                  double latency_s);
  // Floor markers (the testbed file's `markers:`, closed_loop_markers.cc):
  // painted into the virtual floor before any camera captures, then each
  // local camera (virtual or real) checked against them now and then; one
  // found moved is a fault and left out of the fit.
  struct MarkerCamera {
    tracker::CameraModel believed;
    tracker::VirtualCamera* rendered = nullptr;                // a virtual camera: captured directly
    std::shared_ptr<tracker::calibrate::PiggybackSource> real;  // a real one: on the tracker's capture
  };
  void lay_floor_markers();
  // The tracker's cameras that the markers can check; real ones get a
  // PiggybackSource put between them and the tracker.
  std::vector<MarkerCamera> marker_cameras(std::vector<tracker::TrackerCamera>& cameras) const;
  void watch_floor_markers(std::vector<MarkerCamera> cameras);
  void check_floor_markers(double t_s, StepReport& report);
  std::optional<tracker::Frame> marker_frame(size_t camera, double t_s);
  void report_marker_check(size_t camera, double t_s, const tracker::Frame& frame, StepReport& report);
  std::unique_ptr<tracker::calibrate::MarkerLayout> marker_layout_;  // until the watch takes it
  std::unique_ptr<tracker::calibrate::MarkerWatch> marker_watch_;    // null: no markers: in the file
  std::vector<MarkerCamera> marker_cameras_;                          // the watch's cameras, in its order
  std::optional<size_t> marker_waiting_;  // a real camera whose check rides on the tracker's next capture
  size_t index_of(const std::string& robot) const;
  std::optional<Pose2> truth_of(size_t i) const;  // nullopt: a real robot

  TestbedConfig config_;
  TestbedTime time_;
  VirtualClock clock_;
  // Per robot, one of the two: its in-process link, or its noded.
  std::vector<std::unique_ptr<roomba::VirtualRobotLink>> links_;
  std::vector<std::unique_ptr<roomba::NodedClient>> nodeds_;
  std::vector<roomba::VirtualRobotLink*> link_ptrs_;
  std::unique_ptr<tracker::Scene> scene_;
  std::vector<std::shared_ptr<tracker::VirtualCamera>> cameras_;          // the local ones
  std::shared_ptr<tracker::server::PooledCameraServers> camera_servers_;  // null when no camera has a server
  std::unique_ptr<tracker::Tracker> tracker_;                             // pose_source: sift
  std::unique_ptr<tracker::ModelTracker> model_;  // pose_source: model (then no scene, cameras or tracker)
  std::unique_ptr<Controller> controller_;
  std::vector<Pose2> previous_true_;
  std::vector<bool> tag_covered_;  // per robot, see cover_tag
  double now_s_ = 0.0;
  StepReport pending_;
  RepeatedFaults repeated_faults_;  // tracking and camera failures that recur every cycle: said once, then rarely
};

}  // namespace mint::agent
