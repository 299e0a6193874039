#pragma once
// The SIFT tag tracker: full scan of every camera at start-up and after a
// loss, then predictive robot-based tracking (thesis 5.1.4, 5.2, 6.3):
// each moving robot's predicted pose -> its ROI in every camera that sees it
// (up to four, across seams) -> SIFT on those ROIs only -> features mapped to
// arena inches and pooled -> robust similarity fit -> pose, covariance,
// inliers, cameras used; too few inliers -> lost (never a wrong pose).
// Static robots are re-measured at a lower rate; cameras with no ROI in a
// cycle are not captured at all. Robots are processed in parallel (one
// OpenCV worker each; a lone robot gets OpenCV's internal threads), and the
// results do not depend on thread timing.
//
// How the agent drives it in virtual time (one 50 ms tick):
//
//   // set-up (once)
//   Scene scene(144, 120, obstacles, seed);                  // owned by the virtual testbed
//   scene.add_robot("r0", load_tag_image("builtin:0"), 8.0, 0, start_pose);
//   auto cam = std::make_shared<VirtualCamera>(VirtualCameraConfig{"cam0", {640, 480},
//                   homography_from_pose(pose0)}, scene, seed);   // the TRUE geometry
//   TagLibrary tags({"builtin:0", ...}, 8.0);                 // trained at the cameras' px/in
//   Tracker tracker({{CameraModel("cam0", {640, 480}, H0_calibrated), cam}, ...},
//                   tags, {{"r0", "builtin:0"}, ...});
//   // every tick at virtual time t
//   scene.set_robot_state("r0", true_pose, true_velocity, true_omega);  // ground truth -> renderer only
//   std::vector<RobotTrack> tracks = tracker.track(t, {{"r0", planned_pose, planned_velocity, moving}, ...});
//   // tracks[i]: lost? pose, covariance, error_in, inliers, cameras
//
// The camera models given to the Tracker are what calibration found (or,
// first, the configured homography); the VirtualCamera keeps the truth.
//
// Cameras are local (a FrameSource whose pixels this process matches) or
// remote (RemoteCameras: a camera server process matches the ROIs it is
// sent and returns feature pairs). Both kinds of pairs are converted with
// the camera's model and pooled in the same fit; a remote camera that does
// not answer within the cycle's deadline is missing for that cycle only.
// Not thread-safe: one track() at a time, and the Scene must not change
// during it.
#include <chrono>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "mint/reports.hpp"  // PoseOrigin
#include "tracker/camera_health.hpp"
#include "tracker/camera_model.hpp"
#include "tracker/frame_source.hpp"
#include "tracker/pose_fit.hpp"
#include "tracker/sift_features.hpp"
#include "tracker/tags.hpp"

namespace mint::tracker {

class TrackerError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct TrackerCamera {
  CameraModel model;                    // geometry the tracker believes (calibrated)
  std::shared_ptr<FrameSource> source;  // where its pixels come from
};

// Cameras whose pixels are matched elsewhere (camera servers, see
// tracker/server/remote_cameras.hpp): ROIs and the tags expected in them
// out, matched feature pairs (image px, tag in) back.
class RemoteCameras {
 public:
  struct Roi {
    std::string camera_id;
    cv::Rect rect;
    std::vector<std::string> tag_ids;
    int max_features = 0;  // SIFT features kept; 0 = the server's default (one tag's worth)
  };
  struct Result {
    bool ok = false;
    std::string error;                // why not ok (no reply in time, camera failure, ...)
    std::vector<TagMatches> matches;  // per requested tag
  };
  virtual ~RemoteCameras() = default;
  // The cameras, with the calibration their servers describe.
  virtual std::vector<CameraModel> models() const = 0;
  // One round for tracking cycle `cycle` at time t_s, one deadline: a result
  // per ROI, in order. Failures come back as !ok results, not exceptions.
  virtual std::vector<Result> match(uint64_t cycle, double t_s, const std::vector<Roi>& rois) = 0;
  // Cameras whose server described them anew with a different model since
  // the last call (a restarted, re-calibrated server): used from now on.
  virtual std::vector<CameraModel> take_changed_models() { return {}; }
};

struct TrackedRobot {
  std::string id;
  std::string tag_id;  // a tag of the TagLibrary
};

// The agent's expectation for one robot this cycle (planned / odometry pose
// at the cycle's time, and its velocity). Robots without a prediction are
// treated as static at their last tracked pose.
struct Prediction {
  std::string robot_id;
  Pose2 pose;
  Point2 velocity_in_s;  // widens the ROI along the motion (velocity_margin_s)
  bool moving = true;
  // The pose is not to be trusted (a robot whose link just came back may
  // have been carried, its odometry restarted): found by full scans only,
  // never by an ROI around this prediction or its last pose.
  bool rescan = false;
};

struct RobotTrack {
  std::string robot_id;
  bool lost = true;                               // no trustworthy pose (pose then holds the last good one, if any)
  bool measured = false;                          // measured this cycle (static robots between rescans: false)
  double measured_at_s = -1;                      // time of the measurement `pose` comes from
  Pose2 pose;                                     // arena inches, radians
  cv::Matx33d covariance = cv::Matx33d::zeros();  // (x, y, theta)
  double error_in = 0.0;                          // 1-sigma position error estimate
  double error_deg = 0.0;                         // 1-sigma heading error estimate
  int features = 0;                               // matched features pooled from all cameras
  int inliers = 0;
  std::vector<std::string> cameras;                    // cameras that contributed inliers
  std::string reason;                                  // why lost
  bool fallback = false;                               // the fast SIFT scale failed; the fallback scale was tried
  agent::PoseOrigin source = agent::PoseOrigin::Sift;  // what measured it: Sift, or Model (tracker/model_tracker.hpp)
  bool full_scan = false;                              // found this cycle by a full scan (not around a prediction)
};

struct TrackerOptions {
  double roi_margin_in = 1.5;          // position error allowed around the predicted tag square
  double heading_margin_deg = 12;      // heading error allowed for it
  double velocity_margin_s = 0.03;     // ROIs also reach this far along the predicted velocity (timing error)
  double lost_search_margin_in = 6.0;  // around the prediction of a lost robot
  int lost_searches_before_scan = 0;   // cheap searches around the prediction before a full scan (0: scan at once)
  double static_rescan_s = 1.0;        // how often a static robot is re-measured
  // Static robots re-measured in one cycle at most (the most overdue first;
  // 0: all that are due). Spreading them keeps every cycle as short as one
  // with the moving robots and a static one, which is what bounds the
  // capture-to-simulation lag in real time.
  int static_rescans_per_cycle = 1;
  double full_scan_retry_s = 0.5;  // while a robot is lost, full scans at most this often
  int max_cameras_per_robot = 4;
  int max_cameras_per_static_robot = 2;  // a static robot's rescan: the cameras seeing most of it
  // A moving robot whose ROI lies wholly inside one camera's image is
  // measured from that camera only (false: from every camera that sees it).
  bool one_view_when_whole = true;
  int min_roi_px = 16;                  // narrower ROIs (a sliver at an image edge) are skipped
  MatchOptions match;                   // ROI SIFT and matching
  double fallback_roi_scale = 1.0;      // a failed robot is retried from the same pixels at this SIFT scale (0: never)
  SiftOptions full_scan_sift{1500, 0.04, 0.5};  // whole-frame SIFT of a full scan (coarse, then refined)
  PoseFitOptions fit;
  CameraHealthOptions health;  // frozen, unplugged and moved cameras (tracker/camera_health.hpp)
  bool parallel = true;        // robots (and cameras) on OpenCV's worker threads
};

struct CycleStats {
  bool full_scan = false;
  int cameras_captured = 0;
  int rois = 0;
  int robots_measured = 0;
  int fallbacks = 0;      // robots retried at the fallback SIFT scale
  double capture_ms = 0;  // getting pixels (rendering, for virtual cameras) and the camera servers' replies
  double process_ms =
      0;  // the tracker's own cost (wall): the whole cycle (ROI planning, SIFT, matching, fusion) minus capture_ms
  double process_cpu_ms = 0;               // the same in CPU time of all threads (robust to a loaded machine)
  std::vector<std::string> camera_errors;  // cameras whose capture failed this cycle
  // Cameras that changed state this cycle (frozen, unplugged, moved, back):
  // a frozen or moved camera's pixels are left out of every fit, an
  // unplugged one is asked again every CameraHealthOptions::reopen_every_s.
  std::vector<CameraNotice> camera_notices;
  // When this cycle's frames were in hand (steady clock): after the local
  // cameras' capture (a virtual camera's rendering is its exposure), or
  // when the frames were asked for if camera servers took part (their
  // matching runs inside the capture). Real time measures lags from here.
  std::chrono::steady_clock::time_point frames_at;
};

// One ROI a cycle searched, kept on request (Tracker::keep_rois): a copy of
// its pixels and the features matched to the robot's tag in it.
struct KeptRoi {
  std::string camera_id;
  std::string robot_id;
  double t_s = 0.0;                     // the cycle's time
  cv::Rect rect;                        // frame pixels
  cv::Mat pixels;                       // BGR copy of rect; empty for a camera server's ROI
  std::vector<cv::Point2f> matched_px;  // matched features, frame pixels
};

class Tracker {
 public:
  // `tags` are retrained here for the cameras' ground resolution and both
  // SIFT scales (ROI, full scan) when they were trained for another.
  // Throws TrackerError naming the camera/robot/tag for: no cameras, a
  // camera without a source, a source whose frame size differs from its
  // model, duplicate ids, a robot whose tag is not in the library, two
  // robots carrying the same tag. `remote` adds the cameras it serves
  // (their ids must differ from the local ones); `cameras` may then be empty.
  Tracker(std::vector<TrackerCamera> cameras, TagLibrary tags, std::vector<TrackedRobot> robots,
          TrackerOptions options = {}, std::shared_ptr<RemoteCameras> remote = nullptr);

  // One tracking cycle at time t (injected clock). Returns one track per
  // robot, in construction order. A camera that fails is listed in
  // last_cycle().camera_errors and its robots are tracked from the others;
  // throws TrackerError (with every camera's message) only if every camera
  // asked for a frame failed. Unknown robot ids in predictions: TrackerError.
  std::vector<RobotTrack> track(double t_s, const std::vector<Prediction>& predictions);

  const CycleStats& last_cycle() const { return stats_; }

  // The ROIs a predictive cycle would search for `robot_id` predicted at
  // `predicted` (camera id + rectangle, largest first). Throws TrackerError
  // for an unknown robot.
  struct PlannedRoi {
    std::string camera_id;
    cv::Rect rect;
  };
  std::vector<PlannedRoi> plan_rois(const std::string& robot_id, const Pose2& predicted) const;
  // Forget every pose: the next cycle is a full scan.
  void reset();
  // A camera found moved outside the tracker (its floor markers): left out
  // of the fit from the next cycle. Returns the notice to report (none when
  // it was already out as moved). Throws TrackerError for an unknown camera id.
  std::vector<CameraNotice> camera_moved(const std::string& camera_id, double t_s, const std::string& detail);

  // While on, each cycle copies the ROIs it measured robots from (the latest
  // per camera and robot are kept); off: nothing is copied and the kept ones
  // are dropped.
  void keep_rois(bool on);
  const std::vector<KeptRoi>& kept_rois() const { return kept_; }

 private:
  struct RobotState {
    TrackedRobot robot;
    RobotTrack last;
    bool known = false;
    int failed_searches = 0;  // consecutive failed searches around a prediction while lost
  };
  struct RoiJob {
    size_t camera;
    cv::Rect rect;
  };
  struct CameraCapture {
    bool wanted = false;
    bool ok = false;
    bool skipped = false;          // not asked (unplugged until its reopen, or moved)
    std::vector<cv::Rect> moving;  // the rects of robots commanded to move (their pixels must change)
    std::string error;
    Frame frame;                  // local cameras
    std::vector<cv::Rect> rects;  // empty: the whole frame (local cameras)
    // Remote cameras, per rect: the tags asked for and the pairs served.
    std::vector<std::vector<std::string>> tags;
    std::vector<std::vector<TagMatches>> served;
    // Local cameras in a predictive cycle, per frame ROI: its robot's tag
    // matched right after the ROI was rendered (empty optional: not done).
    std::vector<std::optional<std::vector<FeaturePair>>> matched;
  };
  // When the local cameras' pixels were in hand, and the CPU their rendering took.
  struct CaptureTiming {
    std::chrono::steady_clock::time_point frames_at;
    double cpu_ms = 0;
  };

  // One cycle's decisions: who is measured from which ROIs, who waits for a full scan.
  struct CyclePlan {
    std::vector<const Prediction*> pred;  // per robot (null: none given)
    std::vector<size_t> scan_robots;      // lost, for a full scan
    std::vector<size_t> roi_robots;       // measured from ROIs this cycle
    std::vector<size_t> static_due;       // static robots rescanned this cycle
    bool full_scan = false;
    std::map<size_t, std::vector<RoiJob>> jobs;  // per measured robot
    std::vector<std::string> scan_failure;       // per robot: why a full scan did not find it
    std::map<size_t, std::vector<RoiJob>> spare;  // views one_view_when_whole left out (retried on a failure)
  };
  // The steps of track(), in order.
  std::vector<const Prediction*> index_predictions(const std::vector<Prediction>& predictions) const;
  void choose_robots(double t_s, CyclePlan& plan) const;
  std::vector<CameraCapture> captures_for(const CyclePlan& plan) const;
  void refine_full_scan(double t_s, std::vector<CameraCapture>& captures, CyclePlan& plan);
  std::vector<size_t> measure_planned(double t_s, const CyclePlan& plan, const std::vector<CameraCapture>& captures,
                                      std::vector<RobotTrack>& result, std::vector<KeptRoi>* keep,
                                      std::vector<std::vector<CameraView>>& views) const;
  // Parked robots seen by several cameras: does every camera still agree?
  void compare_views(double t_s, const CyclePlan& plan, const std::vector<std::vector<CameraView>>& views);
  // capture_all's bookkeeping: which cameras to ask, and what their frames say about them.
  void skip_unhealthy(double t_s, std::vector<CameraCapture>& captures, const std::vector<size_t>& wanted);
  void judge_frames(double t_s, std::vector<CameraCapture>& captures, const std::vector<size_t>& wanted);
  void update_states(const std::vector<size_t>& measured, const CyclePlan& plan, std::vector<RobotTrack>& result);
  double edge_of(size_t robot) const;
  // TrackerOptions::one_view_when_whole: returns the views left out.
  std::vector<RoiJob> keep_one_whole_view(std::vector<RoiJob>& jobs) const;
  // A robot lost from its one view: measured again this cycle from the views left out.
  void retry_spare_views(double t_s, const CyclePlan& plan, const std::vector<CameraCapture>& captures,
                         std::vector<RobotTrack>& result);

  // heading_known: the ROI follows the tag square at the predicted heading
  // (+- heading_margin); otherwise its circumcircle.
  std::vector<RoiJob> rois_for(const Pose2& predicted, double edge_in, double margin_in, bool heading_known,
                               Point2 velocity_in_s = {}) const;
  CaptureTiming capture_all(double t_s, std::vector<CameraCapture>& captures, bool match_rois);
  // capture_all's local part: every camera's frame begun, then all their
  // ROIs rendered (and matched, with match_rois) as one list of tasks.
  CaptureTiming capture_local(double t_s, std::vector<CameraCapture>& captures, const std::vector<size_t>& local,
                              bool match_rois);
  // The remote part of capture_all: one round to the camera servers.
  void ask_remote(double t_s, std::vector<CameraCapture>& captures);
  bool is_remote(size_t camera) const { return !cameras_[camera].source; }
  void full_scan(std::vector<CameraCapture>& captures, const std::vector<size_t>& robots, std::vector<Pose2>& found,
                 std::vector<bool>& ok, std::vector<std::optional<Pose2>>& candidates);
  RobotTrack measure(size_t robot, const std::vector<RoiJob>& jobs, const std::vector<CameraCapture>& captures,
                     double t_s, std::vector<KeptRoi>* keep = nullptr, std::vector<CameraView>* views = nullptr) const;
  // Each camera's own fit of a robot from its features alone (two or more cameras).
  std::vector<CameraView> views_per_camera(const std::vector<cv::Point2f>& tag_pts,
                                           const std::vector<cv::Point2d>& arena_pts,
                                           const std::vector<size_t>& camera_of) const;
  // The steps of measure(): each ROI's pixels (or served pairs), the pooled
  // fit at one SIFT scale, and the track made of the fit.
  struct RoiInputs {
    std::vector<cv::Mat> pixels;                   // per ROI: local pixels (empty: none / remote)
    std::vector<std::vector<FeaturePair>> served;  // per ROI: a camera server's pairs
    std::vector<const std::vector<FeaturePair>*> matched;  // per ROI: matched at capture (null: not)
    std::string failures;                          // cameras that failed this cycle
    bool any_pixels = false;
  };
  struct PooledPairs {
    std::vector<cv::Point2f> tag_pts;
    std::vector<cv::Point2d> arena_pts;
    std::vector<size_t> camera_of;                  // per pair
    std::vector<std::vector<cv::Point2f>> matched;  // per ROI: image px of its pairs
  };
  RoiInputs roi_inputs(size_t robot, const std::vector<RoiJob>& jobs, const std::vector<CameraCapture>& captures) const;
  PoseFit fit_rois(size_t robot, const std::vector<RoiJob>& jobs, const RoiInputs& in, const TagLibrary& lib,
                   const MatchOptions& mo, PooledPairs& pooled) const;
  RobotTrack track_from_fit(size_t robot, const PoseFit& fit, const PooledPairs& pooled, const std::string& failures,
                            double t_s) const;
  template <class F>
  void for_each_index(size_t n, F&& f) const;

  std::vector<TrackerCamera> cameras_;  // local ones first; remote ones have no source
  struct ArenaBox {
    double x0, x1, y0, y1;
  };
  std::vector<ArenaBox> camera_reach_;  // per camera: the arena box its image covers
  std::vector<bool> camera_failing_;    // per camera: its last capture failed (a camera server has no health state)
  static ArenaBox reach_of(const CameraModel& model);
  std::shared_ptr<RemoteCameras> remote_;
  uint64_t cycle_ = 0;
  TagLibrary tags_;           // trained for ROI SIFT (options_.match.sift.roi_scale)
  TagLibrary scan_tags_;      // trained for full-frame SIFT (options_.full_scan_sift.roi_scale)
  TagLibrary fallback_tags_;  // trained for options_.fallback_roi_scale (empty: no retry)
  std::vector<RobotState> robots_;
  TrackerOptions options_;
  double last_full_scan_s_ = -1e300;
  CycleStats stats_;
  CameraHealth health_;
  bool keep_rois_ = false;
  std::vector<KeptRoi> kept_;
};

}  // namespace mint::tracker
