#include "mobility-agent/closed_loop_testbed.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cmath>
#include <set>
#include <stdexcept>

#include "tracker/calibrate/calibration_file.hpp"
#include "tracker/calibrate/marker_check.hpp"
#include "tracker/camera_model.hpp"
#include "tracker/model_tracker.hpp"
#include "tracker/server/remote_cameras.hpp"
#include "tracker/tags.hpp"

namespace mint::agent {
namespace {

std::string where(const TestbedConfig& tb, int line) { return tb.file + ":" + std::to_string(line) + ": "; }

tracker::CameraPose camera_pose(const CameraConfig& c) {
  tracker::CameraPose pose;
  pose.center_in = c.center_in;
  pose.px_per_in = c.px_per_in;
  pose.yaw_deg = c.yaw_deg;
  pose.tilt_deg = c.tilt_deg;
  pose.size = {c.width_px, c.height_px};
  return pose;
}

// What the tracker believes about a camera: its calibration file, an inline
// homography, or (virtual cameras without either) the configured pose.
tracker::CameraModel believed_model(const TestbedConfig& tb, const CameraConfig& c, const cv::Matx33d& configured) {
  const cv::Size size{c.width_px, c.height_px};
  if (!c.calibration_file.empty()) {
    try {
      return tracker::calibrate::to_camera_model(tracker::calibrate::load_calibration_file(c.calibration_file));
    } catch (const std::exception& e) {
      throw TestbedError(where(tb, c.line) + "camera " + c.id + " calibration: " + e.what());
    }
  }
  if (c.homography) {
    const auto& h = *c.homography;
    return tracker::CameraModel(c.id, size, cv::Matx33d(h[0], h[1], h[2], h[3], h[4], h[5], h[6], h[7], h[8]));
  }
  return tracker::CameraModel(c.id, size, configured);
}

const char* const kRealTimeHint =
    "real robots and cameras need real time: \"$ns use-scheduler RealTime\" before mint-testbed";

// The lockstep sub-step: the poll period of the drivers made here.
const double kLockstepSubStepS = roomba::DriverConfig{}.poll_period_s;

// A virtual Roomba and its driver in this process, on the testbed's clock.
std::unique_ptr<roomba::VirtualRobotLink> in_process_robot(VirtualClock& clock, const TestbedConfig& tb,
                                                           const RobotConfig& rc, size_t i) {
  if (rc.link == LinkKind::Serial)
    throw TestbedError(where(tb, rc.line) + "robot " + rc.id + " link " + rc.serial_device +
                       ": a serial robot is driven by its own driver process on the wall clock: run \"./mint noded "
                       "--robot " +
                       rc.serial_device + " --protocol " + testbed::protocol_name(rc.protocol) +
                       "\" and give the robot noded: with its endpoint instead of link:");
  roomba::VirtualRoombaConfig robot;
  robot.protocol = rc.protocol;
  robot.start = rc.start;
  robot.seed = tb.seed * 1000 + static_cast<unsigned>(i);
  robot.baud = rc.baud;
  robot.walls_in = {tb.width_in, tb.height_in};  // the real arena has walls: a runaway robot stops there
  robot.body_radius_in = rc.radius_in;
  roomba::DriverConfig driver;
  driver.protocol = robot.protocol;
  driver.initial_pose = rc.start;
  driver.max_speed_mm_s = rc.max_speed_mm_s;
  driver.odometry = rc.odometry;
  return std::make_unique<roomba::VirtualRobotLink>(clock, robot, driver);
}

// A robot driven through its mint-noded: connected and checked against the
// testbed file (virtual time, protocol, a fresh clock, where it stands).
std::unique_ptr<roomba::NodedClient> connect_noded(const TestbedConfig& tb, const RobotConfig& rc, TestbedTime time) {
  const std::string who = where(tb, rc.line) + "robot " + rc.id + " noded " + rc.noded;
  roomba::NodedClientOptions options;
  options.timeout_ms = tb.noded_timeout_ms;
  options.server_public_z85 = rc.noded_public_z85;
  options.curve = tb.client_keys;
  std::unique_ptr<roomba::NodedClient> noded;
  try {
    noded = std::make_unique<roomba::NodedClient>(rc.noded, options);
  } catch (const std::exception& e) {
    throw TestbedError(where(tb, rc.line) + "robot " + rc.id + ": " + e.what());
  }
  if (noded->protocol() != rc.protocol)
    throw TestbedError(who + " speaks " + roomba::to_string(noded->protocol()) + ", the testbed file says protocol " +
                       testbed::protocol_name(rc.protocol));
  if (!noded->virtual_time()) {  // a real robot: only on the wall clock
    if (time != TestbedTime::Wall)
      throw TestbedError(who + " drives a serial robot (" + noded->device() +
                         "), which moves on the wall clock: " + kRealTimeHint);
    return noded;
  }
  if (time == TestbedTime::Wall)
    throw TestbedError(who +
                       " runs its virtual Roomba in virtual time; in real time, give the virtual robot to the "
                       "testbed itself (no noded:) or run the noded on a pty robot (mint-roomba-sim)");
  if (!noded->renderer_truth())
    throw TestbedError(who + " hosts a virtual Roomba but reports no pose for the renderer");
  if (noded->noded_time_s() > 0)
    throw TestbedError(who + " is at t = " + std::to_string(noded->noded_time_s()) +
                       " s already: each run needs a freshly started noded");
  const Pose2 at = *noded->renderer_truth();
  if (rc.start_given && (distance(at, rc.start) > 1e-6 || std::fabs(wrap_angle(at.theta - rc.start.theta)) > 1e-6))
    throw TestbedError(who + " has its virtual Roomba at (" + std::to_string(at.x) + ", " + std::to_string(at.y) +
                       ", " + std::to_string(at.theta * 180 / kPi) + " deg), the testbed file's start differs");
  if (at.x < rc.radius_in || at.y < rc.radius_in || at.x > tb.width_in - rc.radius_in ||
      at.y > tb.height_in - rc.radius_in)
    throw TestbedError(who + " has its virtual Roomba outside the arena (the robot's body must fit inside)");
  return noded;
}

// What decides how hard the twin's tracking is and how often it runs: the
// virtual cameras' degradations, the cycle and the tracker's scan and
// rescan rates (benchmarks print a hash of it: same text, same conditions).
std::string fidelity_text(const TestbedConfig& tb, const tracker::TrackerOptions& t) {
  const tracker::RenderOptions r = tracker::VirtualCameraConfig{}.render;
  char text[480];
  std::snprintf(text, sizeof text,
                "virtual cameras: supersample %d, noise %.2f, blur %.2f px, exposure %.4f s, jpeg %d, vignetting %.2f, "
                "lighting %s; cycle %.0f ms; tracker: roi sift scale %.2f, static rescan %.2f s (%d per cycle), full "
                "scan retry %.2f s, max cameras %d (static %d), one view when whole %s",
                r.supersample, r.noise_sigma, r.blur_sigma, r.exposure_s, r.jpeg_quality, r.vignetting,
                r.lighting ? "on" : "off", tb.cycle_s * 1000.0, t.match.sift.roi_scale, t.static_rescan_s,
                t.static_rescans_per_cycle, t.full_scan_retry_s, t.max_cameras_per_robot,
                t.max_cameras_per_static_robot, t.one_view_when_whole ? "on" : "off");
  return text;
}

// pose_source: model: the tracker's measured error model over the cameras'
// views (their true geometry for virtual cameras, calibration for real ones).
std::unique_ptr<tracker::ModelTracker> model_tracker(const TestbedConfig& tb) {
  tracker::ErrorModel model;
  try {
    model =
        tb.error_model_file.empty() ? tracker::default_error_model() : tracker::load_error_model(tb.error_model_file);
  } catch (const tracker::ErrorModelError& e) {
    throw TestbedError(where(tb, tb.error_model_line) + "error_model: " + e.what());
  }
  std::vector<tracker::CameraModel> views;
  for (const CameraConfig& cc : tb.cameras)
    views.push_back(believed_model(tb, cc, tracker::homography_from_pose(camera_pose(cc))));
  std::vector<std::string> ids;
  for (const RobotConfig& rc : tb.robots) ids.push_back(rc.id);
  return std::make_unique<tracker::ModelTracker>(model, ids, views, tb.seed);
}

// A real camera: calibrated (the file requires it), on the wall clock.
tracker::TrackerCamera real_camera(const TestbedConfig& tb, const CameraConfig& cc, TestbedTime time) {
  if (time != TestbedTime::Wall)
    throw TestbedError(where(tb, cc.line) + "camera " + cc.id + " source " + cc.source + ": " + kRealTimeHint);
  try {
    std::shared_ptr<tracker::FrameSource> source =
        tracker::open_capture_source(cc.id, cc.source, {cc.width_px, cc.height_px});
    return {believed_model(tb, cc, tracker::homography_from_pose(camera_pose(cc))), std::move(source)};
  } catch (const TestbedError&) {
    throw;
  } catch (const std::exception& e) {
    throw TestbedError(where(tb, cc.line) + "camera " + cc.id + ": " + e.what());
  }
}

// The cameras that have a server (it reads this file too); null if none has.
std::shared_ptr<tracker::server::PooledCameraServers> camera_servers(
    const TestbedConfig& tb, const std::vector<tracker::server::ExpectedCamera>& served) {
  if (served.empty()) return nullptr;
  tracker::server::RemoteCameraOptions remote;
  remote.timeout_ms = tb.camera_server_timeout_ms;
  remote.client_keys = tb.client_keys;
  try {
    return std::make_shared<tracker::server::PooledCameraServers>(served, remote);
  } catch (const std::exception& e) {
    throw TestbedError(tb.file + ": " + e.what());
  }
}

}  // namespace

ClosedLoopTestbed::ClosedLoopTestbed(const TestbedConfig& config, ControllerConfig controller_config, TestbedTime time)
    : config_(config), time_(time) {
  if (config.cameras.empty()) throw TestbedError(config.file + ": the virtual testbed needs cameras (none configured)");
  const bool model = config.pose_source == PoseSource::Model;  // no scene, cameras or SIFT: the error model
  try {
    if (!model)
      scene_ = std::make_unique<tracker::Scene>(config.width_in, config.height_in, config.obstacles, config.seed);
    lay_floor_markers();  // before any camera captures (they copy the floor then)
    RobotSetUp robots;
    for (size_t i = 0; i < config_.robots.size(); ++i) add_robot(i, model, robots);
    if (model) {
      model_ = model_tracker(config_);
    } else {
      std::vector<tracker::TrackerCamera> cameras = open_cameras();  // sets camera_servers_ too
      std::vector<MarkerCamera> checked = marker_cameras(cameras);
      tracker_ = std::make_unique<tracker::Tracker>(std::move(cameras), std::move(robots.tags), robots.tracked,
                                                    tracker::TrackerOptions{}, camera_servers_);
      watch_floor_markers(std::move(checked));
    }
    controller_ = std::make_unique<Controller>(config_, robots.controlled, controller_config);
  } catch (const TestbedError&) {
    throw;
  } catch (const std::exception& e) {
    throw TestbedError(config.file + ": cannot set up the virtual testbed: " + e.what());
  }
  pending_.events.push_back({0.0, "", EventKind::Fidelity,
                             model_ ? "pose_source model: the tracker's error model measured " +
                                          model_->model().measured_at + " by " + model_->model().measured_by +
                                          "; cycle " + std::to_string(config_.cycle_s * 1000.0) + " ms"
                                    : fidelity_text(config_, tracker::TrackerOptions{})});
  // The first cycle is a full scan of every camera.
  cycle(0.0, pending_);
}

roomba::RobotPort* ClosedLoopTestbed::drive_robot(size_t i) {
  RobotConfig& rc = config_.robots[i];
  if (!rc.noded.empty()) {
    nodeds_.push_back(connect_noded(config_, rc, time_));
    links_.push_back(nullptr);
    // Where the noded's virtual Roomba stands; a real robot is where the
    // first full scan finds it (the file's start is only a first guess).
    if (const auto truth = nodeds_.back()->renderer_truth()) rc.start = *truth;
    return nodeds_.back().get();
  }
  links_.push_back(in_process_robot(clock_, config_, rc, i));
  link_ptrs_.push_back(links_.back().get());
  nodeds_.push_back(nullptr);
  return &links_.back()->driver();
}

void ClosedLoopTestbed::add_robot(size_t i, bool model, RobotSetUp& set_up) {
  roomba::RobotPort* driven = drive_robot(i);
  const RobotConfig& rc = config_.robots[i];  // its start now where a noded's robot stands
  previous_true_.push_back(rc.start);
  tag_covered_.push_back(false);
  set_up.controlled.push_back({rc, driven});
  if (model) {
    if (!truth_of(i))
      throw TestbedError(where(config_, rc.line) + "robot " + rc.id +
                         " is a real robot: pose_source: model predicts the tracker from a virtual robot's true "
                         "pose; use pose_source: sift");
    return;
  }
  cv::Mat tag;
  try {
    tag = tracker::load_tag_image(rc.tag_image());
  } catch (const std::exception& e) {
    throw TestbedError(where(config_, rc.line) + "robot " + rc.id + " tag: " + e.what());
  }
  if (set_up.tags.contains(rc.tag) || !set_up.tag_files.insert(rc.tag_image()).second)
    throw TestbedError(where(config_, rc.line) + "robot " + rc.id + " carries tag " + rc.tag +
                       " like another robot: every robot needs its own tag");
  if (truth_of(i)) scene_->add_robot(rc.id, tag, rc.tag_in, static_cast<int>(i), rc.start);  // virtual ones only
  set_up.tags.add(tracker::train_tag(rc.tag, tag, rc.tag_in));
  set_up.tracked.push_back({rc.id, rc.tag});
}

std::vector<tracker::TrackerCamera> ClosedLoopTestbed::open_cameras() {
  // The renderer keeps the true geometry; the tracker gets what calibration
  // (or the configuration) says. Cameras with a server are that server's.
  std::vector<tracker::TrackerCamera> tracker_cameras;
  std::vector<tracker::server::ExpectedCamera> served;
  for (size_t c = 0; c < config_.cameras.size(); ++c) {
    const CameraConfig& cc = config_.cameras[c];
    if (!cc.server.empty()) {
      served.push_back({cc.id, cc.server, cc.server_public_z85});
      continue;
    }
    if (cc.source != "virtual") {
      tracker_cameras.push_back(real_camera(config_, cc, time_));
      continue;
    }
    tracker::VirtualCameraConfig vc;
    vc.id = cc.id;
    vc.size = {cc.width_px, cc.height_px};
    vc.image_to_arena = tracker::homography_from_pose(camera_pose(cc));
    cameras_.push_back(std::make_shared<tracker::VirtualCamera>(vc, *scene_, config_.seed * 100 + c));
    tracker_cameras.push_back({believed_model(config_, cc, vc.image_to_arena), cameras_.back()});
  }
  camera_servers_ = camera_servers(config_, served);
  return tracker_cameras;
}

ClosedLoopTestbed::~ClosedLoopTestbed() = default;

size_t ClosedLoopTestbed::index_of(const std::string& robot) const {
  for (size_t i = 0; i < config_.robots.size(); ++i)
    if (config_.robots[i].id == robot) return i;
  throw std::invalid_argument("unknown robot '" + robot + "'");
}

void ClosedLoopTestbed::submit(const MoveRequest& request) { controller_->submit(request, now_s_, pending_); }

void ClosedLoopTestbed::operator_stop(const std::string& source) {
  controller_->operator_stop(now_s_, source, pending_);
}

void ClosedLoopTestbed::operator_resume(const std::string& source) {
  controller_->operator_resume(now_s_, source, pending_);
}

bool ClosedLoopTestbed::operator_stopped() const { return controller_->operator_stopped(); }

void ClosedLoopTestbed::keep_camera_rois(bool keep) {
  if (tracker_) tracker_->keep_rois(keep);
}

CameraRois ClosedLoopTestbed::camera_rois(const std::string& camera) const {
  CameraRois out;
  if (!tracker_) {
    out.unavailable = "no camera frames with pose_source: model (poses come from the tracker's error model)";
    return out;
  }
  const auto cfg = std::find_if(config_.cameras.begin(), config_.cameras.end(),
                                [&](const CameraConfig& c) { return c.id == camera; });
  if (cfg == config_.cameras.end()) {
    out.unavailable = "no camera '" + camera + "' in the testbed";
    return out;
  }
  out.frame_width = cfg->width_px;
  out.frame_height = cfg->height_px;
  for (const auto& k : tracker_->kept_rois()) {
    if (k.camera_id != camera) continue;
    CameraRoi roi{k.camera_id, k.robot_id, k.t_s, k.rect.x, k.rect.y, k.rect.width, k.rect.height, {}, {}};
    if (!k.pixels.empty() && k.pixels.type() == CV_8UC3) {
      const cv::Mat pixels = k.pixels.isContinuous() ? k.pixels : k.pixels.clone();
      roi.bgr.assign(pixels.data, pixels.data + pixels.total() * 3);
    }
    for (const auto& p : k.matched_px) roi.matched_px.push_back({p.x, p.y});
    out.rois.push_back(std::move(roi));
  }
  if (out.rois.empty())
    out.unavailable = "camera " + camera + " has no ROI yet: the tracker searches a camera only where a robot is";
  return out;
}

void ClosedLoopTestbed::cycle(double t_s, StepReport& report) {
  roomba::advance_lockstep(clock_, link_ptrs_, t_s, kLockstepSubStepS);
  for (auto& noded : nodeds_) {
    if (!noded) continue;
    if (noded->virtual_time())
      noded->advance_to(t_s);  // the same lockstep, on the noded's own clock
    else
      noded->refresh();  // a real robot runs on the wall clock: its status (and the noded's heartbeat)
  }
  const double dt = t_s - now_s_;
  std::vector<tracker::server::VirtualRobotState> truth_for_servers;
  for (size_t i = 0; i < links_.size(); ++i) {
    const std::optional<Pose2> seen = truth_of(i);
    if (!seen) continue;  // a real robot: the cameras see it themselves
    const Pose2 truth = *seen;
    Point2 v{};
    double omega = 0.0;
    if (dt > 1e-9) {
      v = {(truth.x - previous_true_[i].x) / dt, (truth.y - previous_true_[i].y) / dt};
      omega = wrap_angle(truth.theta - previous_true_[i].theta) / dt;
    }
    if (scene_) scene_->set_robot_state(config_.robots[i].id, truth, v, omega);
    truth_for_servers.push_back({config_.robots[i].id, truth, v, omega});
    previous_true_[i] = truth;
  }
  if (camera_servers_) camera_servers_->set_virtual_scene(truth_for_servers);
  std::vector<tracker::RobotTrack> tracks;
  const std::vector<tracker::Prediction> predictions = controller_->predictions(t_s);
  // Real time: a modelled pose is as old as the tracker's measured latency.
  const double model_latency_s = model_ && time_ == TestbedTime::Wall ? model_->model().latency_ms / 1000 : 0.0;
  try {
    if (model_)
      tracks = track_by_model(t_s, predictions, truth_for_servers, model_latency_s);
    else
      tracks = tracker_->track(t_s, predictions);
  } catch (const tracker::TrackerError& e) {
    repeated_faults_.recurred(t_s, "tracking", std::string("tracking failed: ") + e.what(), 0.0, report.events);
    // No camera answered: every robot is unseen this cycle (the controller
    // pauses robots it cannot see), not silently left driving.
    for (const auto& p : predictions) {
      tracker::RobotTrack unseen;
      unseen.robot_id = p.robot_id;
      unseen.reason = e.what();
      tracks.push_back(std::move(unseen));
    }
  }
  for (auto& track : tracks) {
    const size_t i = index_of(track.robot_id);
    if (!tag_covered_[i] || !model_) continue;  // full vision: nothing was rendered to find
    track.lost = true;
    track.measured = false;
    track.reason = "tag not found";
  }
  score_tracking(t_s, predictions, tracks, report);
  check_floor_markers(t_s, report);
  // A camera's capture error, keyed by what names the camera ("camera 'cam0'"):
  // an unplugged one fails at each reopen (every reopen_every_s), a camera
  // server that does not answer every cycle.
  const double camera_quiet_s = tracker::CameraHealthOptions{}.reopen_every_s + config_.cycle_s;
  for (const auto& failed : last_tracking_cycle().camera_errors)
    repeated_faults_.recurred(t_s, "camera: " + failed.substr(0, failed.find(": ")), "camera: " + failed,
                              camera_quiet_s, report.events);
  repeated_faults_.end_cycle(t_s, report.events);
  // Frozen, unplugged, moved (a fault, naming the camera) and back again.
  for (const auto& n : last_tracking_cycle().camera_notices)
    report.events.push_back(
        {t_s, "", n.state == tracker::CameraState::Ok ? EventKind::Camera : EventKind::Fault, n.detail});
  now_s_ = t_s;
  const size_t first_pose = report.poses.size();
  controller_->update(t_s, tracks, report);
  // Real time: the poses of this cycle date from its frames.
  if (time_ != TestbedTime::Wall) return;
  const double frames_at_s =
      model_ ? monotonic_now_s() - model_latency_s
             : std::chrono::duration<double>(tracker_->last_cycle().frames_at.time_since_epoch()).count();
  for (size_t k = first_pose; k < report.poses.size(); ++k) report.poses[k].captured_wall_s = frames_at_s;
}

void ClosedLoopTestbed::score_tracking(double t_s, const std::vector<tracker::Prediction>& predictions,
                                       const std::vector<tracker::RobotTrack>& tracks, StepReport& report) {
  // Moving virtual robots only: a static one is re-measured now and then.
  for (const auto& p : predictions) {
    if (!p.moving) continue;
    const size_t i = index_of(p.robot_id);
    const std::optional<Pose2> truth = truth_of(i);
    if (!truth || !links_[i]) continue;
    ++truth_score_.moving;
    if (i >= tracks.size() || !tracks[i].measured || tracks[i].lost) continue;
    ++truth_score_.detected;
    const double err = distance(tracks[i].pose, *truth);
    truth_score_.err_sum_in += err;
    truth_score_.err_max_in = std::max(truth_score_.err_max_in, err);
  }
  if (t_s < truth_score_.next_report_s - 1e-9 || truth_score_.moving == 0) return;
  truth_score_.next_report_s = t_s + kTruthReportEveryS;
  const double mean = truth_score_.detected ? truth_score_.err_sum_in / truth_score_.detected : 0.0;
  char detail[200];
  std::snprintf(detail, sizeof detail,
                "against the virtual truth since the start: %ld of %ld moving-robot cycles detected; tracked vs true "
                "%.4f in mean, %.4f in max",
                truth_score_.detected, truth_score_.moving, mean, truth_score_.err_max_in);
  report.events.push_back({t_s, "", EventKind::Tracking, detail});
}

std::vector<tracker::RobotTrack> ClosedLoopTestbed::track_by_model(
    double t_s, const std::vector<tracker::Prediction>& predictions,
    const std::vector<tracker::server::VirtualRobotState>& truth, double latency_s) {
  std::vector<Pose2> poses;
  std::vector<Point2> velocities;
  for (const auto& robot : truth) poses.push_back(robot.pose), velocities.push_back(robot.velocity_in_s);
  return model_->track(t_s, predictions, poses, velocities, latency_s);
}

const tracker::CycleStats& ClosedLoopTestbed::last_tracking_cycle() const {
  static const tracker::CycleStats none;  // the error model renders and captures nothing
  return tracker_ ? tracker_->last_cycle() : none;
}

tracker::Scene& ClosedLoopTestbed::scene() {
  if (!scene_) throw std::logic_error("pose_source: model has no scene (nothing is rendered)");
  return *scene_;
}

StepReport ClosedLoopTestbed::advance_to(double t_s) {
  StepReport report = std::move(pending_);
  pending_ = StepReport{};
  while (t_s > now_s_ + 1e-9) cycle(std::min(t_s, now_s_ + config_.cycle_s), report);
  return report;
}

std::optional<PoseReport> ClosedLoopTestbed::last_pose(const std::string& robot) const {
  return controller_->last_pose(robot);
}

bool ClosedLoopTestbed::busy() const { return controller_->busy(); }

// A noded's robot is where its last reply put it (a lost one stays there).
std::optional<Pose2> ClosedLoopTestbed::truth_of(size_t i) const {
  if (links_[i]) return links_[i]->robot().true_pose();
  return nodeds_[i]->renderer_truth();
}

Pose2 ClosedLoopTestbed::true_pose(const std::string& robot) const {
  const auto truth = truth_of(index_of(robot));
  if (!truth) throw std::invalid_argument("robot " + robot + " is a real robot: no ground truth");
  return *truth;
}

roomba::VirtualRobotLink& ClosedLoopTestbed::link(const std::string& robot) {
  const size_t i = index_of(robot);
  if (!links_[i])
    throw std::invalid_argument("robot " + robot + " is driven through its noded " + nodeds_[i]->endpoint() +
                                ", not in process");
  return *links_[i];
}

void ClosedLoopTestbed::cover_tag(const std::string& robot, bool covered) {
  const size_t i = index_of(robot);
  if (!truth_of(i)) throw std::invalid_argument("robot " + robot + " is a real robot: cover its tag by hand");
  tag_covered_[i] = covered;
  if (scene_) scene_->set_robot_present(robot, !covered);
}

tracker::VirtualCamera& ClosedLoopTestbed::camera(const std::string& id) {
  for (auto& c : cameras_)
    if (c->id() == id) return *c;
  throw std::invalid_argument("unknown camera '" + id + "'");
}

}  // namespace mint::agent
