#pragma once
// The controls of a run as the view's server sees them (RunControl), and
// LiveLink, the live run's side: the server's threads post operator
// commands; the run's own thread (ns-2's scheduler) takes them at its next
// tracking cycle through serve(), which also paces a virtual-time run.
// Nothing here knows ns-2 or the agent: the run supplies handlers.
#include <condition_variable>
#include <functional>
#include <mutex>
#include <optional>
#include <string>

namespace mint::view {

enum class Pace {
  RealTime,  // one simulated second per wall second
  Fast,      // as fast as the run goes
  Paused,
};
const char* to_string(Pace pace);
std::optional<Pace> parse_pace(const std::string& text);  // "realtime", "fast", "pause"

struct RunState {
  bool live = false;      // false: a finished run, replayed from its files
  bool can_pace = false;  // a virtual-time run (real time follows the wall clock)
  Pace pace = Pace::Fast;
  bool stopped = false;  // operator stop latched
  bool ended = false;    // the live run is over
  double sim_time_s = 0.0;
};

class RunControl {
 public:
  virtual ~RunControl() = default;
  virtual RunState state() const = 0;
  // Called from a server thread. Each returns an empty string once the run
  // has taken the command, or says why it could not.
  virtual std::string stop() = 0;
  virtual std::string resume() = 0;
  virtual std::string set_pace(Pace pace) = 0;
  // What a camera sees (the camera panel): JPEG bytes into `jpeg`, or why not.
  virtual std::string camera_jpeg(const std::string& camera, std::string& jpeg) {
    (void)camera, (void)jpeg;
    return "a finished run keeps no camera frames: the camera panel is for live runs";
  }
};

class LiveLink : public RunControl {
 public:
  struct Handlers {
    std::function<void()> stop;    // operator stop: halt every robot, refuse moves until resume
    std::function<void()> resume;  // lift the latch
    // The run did not take a stop in time: stop the robots without it
    // (the nodeds directly). Returns what it did, for the operator.
    std::function<std::string()> stop_without_run;
    // The camera panel, on the run's thread: keep the tracker's ROIs each
    // cycle (true) or not; and the latest of one camera as a JPEG (returns
    // why not, or "" with `jpeg` filled).
    std::function<void(bool)> keep_camera;
    std::function<std::string(const std::string& camera, std::string& jpeg)> camera_jpeg;
  };
  // A page that has not asked for a camera for this long costs the run nothing again.
  static constexpr double kCameraInterestS = 3.0;
  // virtual_time: the run can be paced. answer_timeout_s: how long a
  // command waits for the run's thread before stop falls back.
  LiveLink(bool virtual_time, Pace initial, double answer_timeout_s, Handlers handlers);

  RunState state() const override;
  std::string stop() override;
  std::string resume() override;
  std::string set_pace(Pace pace) override;
  std::string camera_jpeg(const std::string& camera, std::string& jpeg) override;

  // The run's thread, once per tracking cycle with the simulation time:
  // applies pending commands, then waits as the pace says (commands posted
  // while it waits are applied at once).
  void serve(double sim_now_s);
  // The run is over: waiting commands are answered, new ones refused.
  void end();

 private:
  void apply_pending(std::unique_lock<std::mutex>& lock);
  bool pending() const { return want_stopped_ != state_.stopped || (camera_.asked && !camera_.answered); }
  std::string post(const std::function<void()>& change, const std::function<bool()>& taken);

  mutable std::mutex mutex_;
  std::condition_variable changed_;
  const double answer_timeout_s_;
  Handlers handlers_;
  RunState state_;
  bool want_stopped_ = false;
  bool running_handler_ = false;
  // The camera panel's request in flight (one at a time), and since when a
  // page has been asking (the tracker keeps ROIs only meanwhile).
  struct CameraRequest {
    bool asked = false, answered = false;
    std::string camera, jpeg, error;
  } camera_;
  std::mutex camera_mutex_;  // one camera request at a time
  bool keeping_camera_ = false;
  double camera_asked_wall_s_ = -1e300;
  // Real-time pacing anchor: this simulation time was at this wall time.
  double anchor_sim_s_ = 0.0, anchor_wall_s_ = -1.0;
};

}  // namespace mint::view
