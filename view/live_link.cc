#include "view/live_link.hpp"

#include <chrono>

namespace mint::view {
namespace {

double wall_now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::chrono::steady_clock::time_point wall_point(double s) {
  return std::chrono::steady_clock::time_point(
      std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(s)));
}

}  // namespace

const char* to_string(Pace pace) {
  switch (pace) {
    case Pace::RealTime:
      return "realtime";
    case Pace::Fast:
      return "fast";
    case Pace::Paused:
      return "pause";
  }
  return "?";
}

std::optional<Pace> parse_pace(const std::string& text) {
  for (Pace p : {Pace::RealTime, Pace::Fast, Pace::Paused})
    if (text == to_string(p)) return p;
  return std::nullopt;
}

LiveLink::LiveLink(bool virtual_time, Pace initial, double answer_timeout_s, Handlers handlers)
    : answer_timeout_s_(answer_timeout_s), handlers_(std::move(handlers)) {
  state_.live = true;
  state_.can_pace = virtual_time;
  state_.pace = virtual_time ? initial : Pace::RealTime;
}

RunState LiveLink::state() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return state_;
}

std::string LiveLink::post(const std::function<void()>& change, const std::function<bool()>& taken) {
  std::unique_lock<std::mutex> lock(mutex_);
  if (state_.ended) return "the run is over";
  change();
  changed_.notify_all();
  const bool ok =
      changed_.wait_until(lock, wall_point(wall_now_s() + answer_timeout_s_), [&] { return taken() || state_.ended; });
  if (state_.ended && !taken()) return "the run ended first";
  return ok ? "" : "the run did not answer within " + std::to_string(answer_timeout_s_) + " s";
}

std::string LiveLink::stop() {
  if (!handlers_.stop) return "this run has no operator stop";
  std::string error = post([this] { want_stopped_ = true; }, [this] { return state_.stopped; });
  if (error.empty() || error == "the run is over" || !handlers_.stop_without_run) return error;
  // The latch stays wanted: the run applies it when it comes back.
  return error + "; " + handlers_.stop_without_run();
}

std::string LiveLink::resume() {
  return post([this] { want_stopped_ = false; }, [this] { return !state_.stopped; });
}

std::string LiveLink::set_pace(Pace pace) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (state_.ended) return "the run is over";
    if (!state_.can_pace) return "a real-time run follows the wall clock; it cannot be paced";
    state_.pace = pace;
    anchor_wall_s_ = -1.0;  // real time restarts from where the run is
  }
  changed_.notify_all();
  return "";
}

std::string LiveLink::camera_jpeg(const std::string& camera, std::string& jpeg) {
  if (!handlers_.camera_jpeg) return "this run has no camera panel";
  const std::lock_guard<std::mutex> one_at_a_time(camera_mutex_);
  std::string error = post(
      [&] {
        camera_ = CameraRequest{true, false, camera, "", ""};
        camera_asked_wall_s_ = wall_now_s();
      },
      [this] { return camera_.answered; });
  std::lock_guard<std::mutex> lock(mutex_);
  if (error.empty()) {
    error = camera_.error;
    jpeg = std::move(camera_.jpeg);
  }
  camera_ = CameraRequest{};
  return error;
}

void LiveLink::apply_pending(std::unique_lock<std::mutex>& lock) {
  // The camera panel: ROIs are kept only while a page keeps asking.
  const bool want_camera = wall_now_s() - camera_asked_wall_s_ < kCameraInterestS;
  if (want_camera != keeping_camera_ && handlers_.keep_camera) {
    keeping_camera_ = want_camera;
    lock.unlock();
    handlers_.keep_camera(want_camera);
    lock.lock();
  }
  if (camera_.asked && !camera_.answered) {
    const std::string camera = camera_.camera;
    std::string jpeg, error;
    lock.unlock();
    try {
      error = handlers_.camera_jpeg(camera, jpeg);
    } catch (const std::exception& e) {
      error = e.what();
    }
    lock.lock();
    camera_.answered = true;
    camera_.jpeg = std::move(jpeg);
    camera_.error = std::move(error);
    changed_.notify_all();
  }
  while (want_stopped_ != state_.stopped) {
    const bool stopping = want_stopped_;
    const auto& handler = stopping ? handlers_.stop : handlers_.resume;
    lock.unlock();  // the handler reaches into the run; the server may post meanwhile
    if (handler) handler();
    lock.lock();
    state_.stopped = stopping;
    changed_.notify_all();
  }
}

void LiveLink::serve(double sim_now_s) {
  std::unique_lock<std::mutex> lock(mutex_);
  state_.sim_time_s = sim_now_s;
  apply_pending(lock);
  for (;;) {
    if (!state_.can_pace || state_.pace == Pace::Fast) return;
    if (state_.pace == Pace::Paused) {
      changed_.wait(lock, [this] { return state_.pace != Pace::Paused || pending(); });
      anchor_wall_s_ = -1.0;
    } else {
      if (anchor_wall_s_ < 0) {
        anchor_wall_s_ = wall_now_s();
        anchor_sim_s_ = sim_now_s;
      }
      const double due = anchor_wall_s_ + (sim_now_s - anchor_sim_s_);
      const Pace pace_before = state_.pace;
      const bool woken = changed_.wait_until(
          lock, wall_point(due), [&] { return state_.pace != pace_before || pending(); });
      if (!woken) return;  // on time
    }
    apply_pending(lock);
  }
}

void LiveLink::end() {
  std::lock_guard<std::mutex> lock(mutex_);
  state_.ended = true;
  changed_.notify_all();
}

}  // namespace mint::view
