#include "view/server.hpp"

#include <httplib.h>
#include <pthread.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <map>
#include <mutex>
#include <stdexcept>
#include <thread>

#include <nlohmann/json.hpp>

#include "view/assets.hpp"
#include "view/run_files.hpp"

namespace mint::view {
namespace {

using nlohmann::json;

constexpr std::size_t kMaxLogChunkBytes = 8u << 20;
constexpr std::size_t kMaxStreamChunkBytes = 1u << 20;
constexpr double kKeepaliveS = 5.0;

json state_json(const RunState& s) {
  return {{"live", s.live},       {"can_pace", s.can_pace}, {"pace", to_string(s.pace)},
          {"stopped", s.stopped}, {"ended", s.ended},       {"sim_time_s", s.sim_time_s}};
}

bool constant_time_equal(const std::string& a, const std::string& b) {
  if (a.size() != b.size()) return false;
  unsigned char diff = 0;
  for (std::size_t i = 0; i < a.size(); ++i) diff |= static_cast<unsigned char>(a[i] ^ b[i]);
  return diff == 0;
}

std::uint64_t offset_param(const httplib::Request& req, const char* name) {
  if (!req.has_param(name)) return 0;
  const std::string text = req.get_param_value(name);
  std::size_t used = 0;
  unsigned long long v = 0;
  try {
    v = std::stoull(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size() || text[0] == '-')
    throw std::invalid_argument(std::string(name) + " must be a byte offset, not '" + text + "'");
  return v;
}

// The tracking cycle from the log's testbed record (its first line), or 50 ms.
double cycle_s_of(const std::string& log_path) {
  const Chunk first = read_lines(log_path, 0, 1);
  if (first.text.empty()) return 0.05;
  const json header = json::parse(first.text, nullptr, false);
  if (header.is_object() && header.value("type", "") == "testbed" && header.contains("cycle_ms") &&
      header["cycle_ms"].is_number() && header["cycle_ms"].get<double>() > 0)
    return header["cycle_ms"].get<double>() / 1000.0;
  return 0.05;
}

// One live page's stream: records past `offset`; poses kept to the latest
// per robot within a send interval, every other record passed on in order.
struct Stream {
  std::uint64_t offset = 0;
  double interval_s = 0.05;
  std::string last_state;
  std::chrono::steady_clock::time_point last_write = std::chrono::steady_clock::now();
};

std::string decimated_events(const std::string& lines) {
  std::string out;
  std::map<std::string, std::string> latest_pose;
  std::size_t start = 0;
  while (start < lines.size()) {
    std::size_t end = lines.find('\n', start);
    if (end == std::string::npos) end = lines.size();
    const std::string line = lines.substr(start, end - start);
    start = end + 1;
    if (line.empty()) continue;
    if (line.find("\"type\":\"pose\"") != std::string::npos) {
      const json pose = json::parse(line, nullptr, false);
      if (pose.is_object() && pose.contains("robot") && pose["robot"].is_string()) {
        latest_pose[pose["robot"].get<std::string>()] = line;
        continue;
      }
    }
    out += "data: " + line + "\n";
  }
  for (const auto& [robot, line] : latest_pose) out += "data: " + line + "\n";
  return out.empty() ? out : "event: log\n" + out + "\n";
}

}  // namespace

bool is_loopback_address(const std::string& address) {
  return address == "localhost" || address == "::1" || address.rfind("127.", 0) == 0;
}

struct ViewServer::Impl {
  ServerOptions options;
  RunControl* control = nullptr;
  RunFiles files;
  httplib::Server http;
  std::thread thread;
  int port = -1;
  std::atomic<bool> stopping{false};
  std::mutex mutex;
  std::condition_variable wake;

  bool authorised(const httplib::Request& req) const {
    if (options.token.empty()) return true;
    const std::string given =
        req.has_header("X-Mint-Token") ? req.get_header_value("X-Mint-Token") : req.get_param_value("token");
    return constant_time_equal(given, options.token);
  }
  RunState state() const { return control ? control->state() : RunState{}; }
  // routes(): the token check and error replies, the page's assets, the
  // finished run's files, the live stream and camera, the controls.
  void routes();
  void guard_routes();
  void run_routes();
  void serve_stream(const httplib::Request& req, httplib::Response& res);
  void serve_camera(const httplib::Request& req, httplib::Response& res);
  void control_route(const std::string& path, const std::function<std::string(const httplib::Request&)>& act);
  bool pump(Stream& stream, httplib::DataSink& sink);
};

bool ViewServer::Impl::pump(Stream& stream, httplib::DataSink& sink) {
  {
    std::unique_lock<std::mutex> lock(mutex);
    wake.wait_for(lock, std::chrono::duration<double>(stream.interval_s), [this] { return stopping.load(); });
  }
  if (stopping) {
    sink.done();
    return true;
  }
  std::string message;
  const std::string state_text = state_json(state()).dump();
  if (state_text != stream.last_state) {
    stream.last_state = state_text;
    message += "event: state\ndata: " + state_text + "\n\n";
  }
  const Chunk chunk = read_lines(files.log(), stream.offset, kMaxStreamChunkBytes);
  stream.offset = chunk.next_offset;
  message += decimated_events(chunk.text);
  const auto now = std::chrono::steady_clock::now();
  if (message.empty() && now - stream.last_write > std::chrono::duration<double>(kKeepaliveS))
    message = ": keepalive\n\n";  // a closed page's stream ends at this write
  if (message.empty()) return true;
  stream.last_write = now;
  return sink.write(message.data(), message.size());
}

void ViewServer::Impl::control_route(const std::string& path,
                                     const std::function<std::string(const httplib::Request&)>& act) {
  http.Post(path, [this, act](const httplib::Request& req, httplib::Response& res) {
    // A custom header: a cross-origin page cannot send it without a preflight we never answer.
    if (!req.has_header("X-Mint-Control")) {
      res.status = 403;
      res.set_content("control requests need the X-Mint-Control header (the page sends it)\n", "text/plain");
      return;
    }
    if (!control) {
      res.status = 409;
      res.set_content("a finished run has no controls\n", "text/plain");
      return;
    }
    const std::string error = act(req);
    res.status = error.empty() ? 200 : 409;
    res.set_content(json{{"ok", error.empty()}, {"error", error}, {"state", state_json(control->state())}}.dump(),
                    "application/json");
  });
}

void ViewServer::Impl::routes() {
  guard_routes();
  for (std::size_t i = 0; i < kAssetCount; ++i) {
    const Asset& asset = kAssets[i];
    http.Get(asset.path, [&asset](const httplib::Request&, httplib::Response& res) {
      res.set_content(asset.body, asset.size, asset.type);
    });
  }
  run_routes();
  http.Get("/api/stream", [this](const httplib::Request& req, httplib::Response& res) { serve_stream(req, res); });
  http.Get("/api/camera", [this](const httplib::Request& req, httplib::Response& res) { serve_camera(req, res); });
  control_route("/api/stop", [this](const httplib::Request&) { return control->stop(); });
  control_route("/api/resume", [this](const httplib::Request&) { return control->resume(); });
  control_route("/api/pace", [this](const httplib::Request& req) -> std::string {
    const std::string mode = req.get_param_value("mode");
    const auto pace = parse_pace(mode);
    if (!pace) return "pace mode must be realtime, fast or pause, not '" + mode + "'";
    return control->set_pace(*pace);
  });
}

void ViewServer::Impl::guard_routes() {
  http.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
    if (authorised(req)) return httplib::Server::HandlerResponse::Unhandled;
    res.status = 403;
    res.set_content("this view needs its token: open the URL it printed (…?token=…)\n", "text/plain");
    return httplib::Server::HandlerResponse::Handled;
  });
  http.set_exception_handler([](const httplib::Request&, httplib::Response& res, std::exception_ptr ep) {
    res.status = 500;
    std::string what = "unknown error";
    try {
      std::rethrow_exception(ep);
    } catch (const std::invalid_argument& e) {  // a bad parameter
      res.status = 400;
      what = e.what();
    } catch (const std::exception& e) {
      what = e.what();
    }
    res.set_content(what + "\n", "text/plain");
  });
}

void ViewServer::Impl::run_routes() {
  http.Get("/api/info", [this](const httplib::Request&, httplib::Response& res) {
    json info = state_json(state());
    info["run"] = options.run_dir.substr(options.run_dir.find_last_of('/') + 1);
    info["controls"] = control != nullptr;
    res.set_content(info.dump(), "application/json");
  });
  http.Get("/api/log", [this](const httplib::Request& req, httplib::Response& res) {
    const Chunk chunk = read_lines(files.log(), offset_param(req, "from"), kMaxLogChunkBytes);
    res.set_header("X-Next-Offset", std::to_string(chunk.next_offset));
    res.set_content(chunk.text, "application/x-ndjson");
  });
  http.Get("/api/trace", [this](const httplib::Request& req, httplib::Response& res) {
    const Chunk chunk = read_lines(files.trace(), offset_param(req, "from"), kMaxLogChunkBytes);
    const std::uint64_t from = offset_param(req, "from");
    json summary = summarise_trace(chunk.text, 1);
    summary["next"] = chunk.next_offset;
    if (from == 0) summary["nodes"] = nam_initial_positions(read_lines(files.nam(), 0, 256u << 10).text);
    res.set_content(summary.dump(), "application/json");
  });
}

void ViewServer::Impl::serve_stream(const httplib::Request& req, httplib::Response& res) {
  auto stream = std::make_shared<Stream>();
  stream->offset = offset_param(req, "from");
  double fraction = 1.0;
  if (req.has_param("fraction")) {
    const std::string text = req.get_param_value("fraction");
    try {
      fraction = std::stod(text);
    } catch (const std::exception&) {
      fraction = -1;
    }
    if (!(fraction > 0.0 && fraction <= 1.0)) {
      res.status = 400;
      res.set_content("fraction must be a number in (0, 1] (of the tracking rate), not '" + text + "'\n", "text/plain");
      return;
    }
  }
  stream->interval_s = cycle_s_of(files.log()) / fraction;
  res.set_header("Cache-Control", "no-cache");
  res.set_chunked_content_provider(
      "text/event-stream", [this, stream](std::size_t, httplib::DataSink& sink) { return pump(*stream, sink); });
}

void ViewServer::Impl::serve_camera(const httplib::Request& req, httplib::Response& res) {
  const std::string camera = req.get_param_value("id");
  if (camera.empty()) throw std::invalid_argument("camera: give its id (?id=cam0)");
  std::string jpeg;
  const std::string why_not = control ? control->camera_jpeg(camera, jpeg)
                                      : "a finished run keeps no camera frames: the camera panel is for live runs";
  res.set_header("Cache-Control", "no-store");
  if (!why_not.empty()) {
    res.status = 409;
    res.set_content(why_not + "\n", "text/plain");
    return;
  }
  res.set_content(jpeg, "image/jpeg");
}

ViewServer::ViewServer(ServerOptions options, RunControl* control) : impl_(std::make_unique<Impl>()) {
  impl_->options = std::move(options);
  impl_->control = control;
  impl_->files.dir = impl_->options.run_dir;
}

ViewServer::~ViewServer() { stop(); }

void ViewServer::start() {
  Impl& s = *impl_;
  const std::string where = s.options.bind + ":" + std::to_string(s.options.port);
  if (!is_loopback_address(s.options.bind) && s.options.token.empty())
    throw std::runtime_error("view: refusing to serve " + where +
                             " without a token: off loopback the stop button must not be open to anyone "
                             "(give --token TEXT)");
  s.routes();
  s.http.set_keep_alive_timeout(1);  // an idle connection must not hold up the end of a run
  s.port = s.options.port == 0 ? s.http.bind_to_any_port(s.options.bind)
                               : (s.http.bind_to_port(s.options.bind, s.options.port) ? s.options.port : -1);
  if (s.port <= 0)
    throw std::runtime_error("view: cannot listen on " + where + " (in use? another --port, or 0 for any)");
  s.thread = std::thread([&s] {
    // Named so its CPU can be told from the run's (`./mint bench view`); the
    // worker threads httplib starts from here inherit the name.
    pthread_setname_np(pthread_self(), "mint-view");
    s.http.listen_after_bind();
  });
}

void ViewServer::stop() {
  Impl& s = *impl_;
  if (!s.thread.joinable()) return;
  {
    std::lock_guard<std::mutex> lock(s.mutex);
    s.stopping = true;
  }
  s.wake.notify_all();
  s.http.stop();
  s.thread.join();
}

int ViewServer::port() const { return impl_->port; }

std::string ViewServer::url() const {
  const std::string& host = impl_->options.bind == "0.0.0.0" ? std::string("127.0.0.1") : impl_->options.bind;
  std::string u = "http://" + host + ":" + std::to_string(impl_->port) + "/";
  if (!impl_->options.token.empty()) u += "?token=" + impl_->options.token;
  return u;
}

}  // namespace mint::view
