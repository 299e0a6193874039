#include "tracker/server/zmq_transport.hpp"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <fstream>
#include <regex>
#include <stdexcept>

namespace mint::tracker::server {
namespace {

using Clock = std::chrono::steady_clock;

}  // namespace

ZmqCameraServer::ZmqCameraServer(CameraService& service, ServerTransportOptions options, zmq::context_t* context)
    : service_(service), replier_(options.endpoint, options.curve, options.hard_max_message_bytes, context, "",
                options.allowed_clients) {}

std::string ZmqCameraServer::reply_to(const void* data, size_t size, bool multipart) {
  if (!multipart) return service_.handle(data, size);
  mint::v1::CameraReply r;
  r.set_schema_version(kSchemaVersion);
  r.set_server_id(service_.options().server_id);
  set_error(*r.mutable_error(), mint::v1::Error::MALFORMED, "multipart message: expected one CameraRequest frame");
  std::string reply;
  r.SerializeToString(&reply);
  return reply;
}

bool ZmqCameraServer::serve_one(int timeout_ms) {
  return replier_.serve_one(timeout_ms, [this](const void* d, size_t n, bool m) { return reply_to(d, n, m); });
}

void ZmqCameraServer::serve(const std::atomic<bool>& stop) {
  while (!stop.load()) serve_one(100);
}

// ---- client pool --------------------------------------------------------------

struct CameraClientPool::Connection {
  zmq::socket_t socket;
};

CameraClientPool::CameraClientPool(std::vector<ServerAddress> servers, ClientOptions options, zmq::context_t* context)
    : servers_(std::move(servers)), options_(std::move(options)), context_(context) {
  if (servers_.empty()) throw std::invalid_argument("camera client pool: no servers");
  if (!context_) {
    own_context_ = std::make_unique<zmq::context_t>(1);
    context_ = own_context_.get();
  }
  for (const auto& s : servers_) {
    if (!s.server_public_z85.empty() && s.server_public_z85.size() != 40)
      throw std::invalid_argument("camera client pool: server key of " + s.endpoint + " is not a 40-character Z85 key");
    if (!s.server_public_z85.empty() && !options_.curve) options_.curve = generate_curve_keypair();
  }
  if (options_.max_backoff_rounds < 0)
    throw std::invalid_argument("camera client pool: max_backoff_rounds must be >= 0");
  connections_.resize(servers_.size());
  state_.assign(servers_.size(), ServerState{});
}

CameraClientPool::~CameraClientPool() = default;

std::vector<std::optional<mint::v1::CameraReply>> CameraClientPool::round_trip(
    const std::map<size_t, mint::v1::CameraRequest>& requests, std::map<size_t, std::string>& failures,
    int timeout_ms) {
  std::vector<std::optional<mint::v1::CameraReply>> replies(servers_.size());
  std::vector<size_t> waiting;
  for (const auto& [i, request] : requests) {
    // A fresh REQ socket per server that lost a previous round ("lazy pirate"):
    // a REQ socket that never got its reply cannot send again.
    if (!connections_[i]) {
      auto c = std::make_unique<Connection>();
      c->socket = zmq::socket_t(*context_, zmq::socket_type::req);
      c->socket.set(zmq::sockopt::linger, 0);
      c->socket.set(zmq::sockopt::maxmsgsize, options_.max_reply_bytes);
      if (!servers_[i].server_public_z85.empty()) {
        zmqlink::apply_client_curve(c->socket, servers_[i].server_public_z85, *options_.curve);
      }
      try {
        c->socket.connect(servers_[i].endpoint);
      } catch (const zmq::error_t& e) {
        failures[i] = servers_[i].endpoint + ": cannot connect: " + e.what();
        continue;
      }
      connections_[i] = std::move(c);
    }
    std::string bytes;
    request.SerializeToString(&bytes);
    if (!connections_[i]->socket.send(zmq::buffer(bytes), zmq::send_flags::dontwait)) {
      failures[i] = servers_[i].endpoint + ": not connected (send would block)";
      connections_[i].reset();
      continue;
    }
    waiting.push_back(i);
  }
  const auto deadline = Clock::now() + std::chrono::milliseconds(timeout_ms);
  while (!waiting.empty()) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
    if (left.count() <= 0) break;
    std::vector<zmq::pollitem_t> items;
    for (size_t i : waiting) items.push_back({static_cast<void*>(connections_[i]->socket), 0, ZMQ_POLLIN, 0});
    try {
      zmq::poll(items.data(), items.size(), left);
    } catch (const zmq::error_t& e) {
      if (e.num() != EINTR) throw;
      continue;  // interrupted by a signal: poll again until the deadline
    }
    std::vector<size_t> still;
    for (size_t k = 0; k < waiting.size(); ++k) {
      const size_t i = waiting[k];
      if (!(items[k].revents & ZMQ_POLLIN)) {
        still.push_back(i);
        continue;
      }
      zmq::message_t msg;
      (void)connections_[i]->socket.recv(msg, zmq::recv_flags::none);
      mint::v1::CameraReply reply;
      if (!reply.ParseFromArray(msg.data(), static_cast<int>(msg.size()))) {
        failures[i] = servers_[i].endpoint + ": reply is not a mint.v1.CameraReply";
      } else if (reply.schema_version() != kSchemaVersion) {
        failures[i] = servers_[i].endpoint + ": reply speaks schema version " + std::to_string(reply.schema_version());
      } else if (reply.request_id() != requests.at(i).request_id()) {
        failures[i] = servers_[i].endpoint + ": reply to another request";
        connections_[i].reset();
      } else if (reply.has_error() && reply.error().code() != mint::v1::Error::OK) {
        failures[i] = servers_[i].endpoint + ": " + reply.error().message();
      } else {
        replies[i] = std::move(reply);
      }
    }
    waiting = std::move(still);
  }
  for (size_t i : waiting) {
    failures[i] = servers_[i].endpoint + ": no reply within " + std::to_string(timeout_ms) + " ms";
    connections_[i].reset();
  }
  return replies;
}

mint::v1::CameraRequest CameraClientPool::describe_request() {
  mint::v1::CameraRequest r;
  r.set_schema_version(kSchemaVersion);
  r.set_request_id(next_request_id_++);
  r.mutable_describe();
  return r;
}

namespace {

bool same_model(const RemoteCamera& a, const RemoteCamera& b) {
  if (a.size != b.size || a.image_to_arena != b.image_to_arena || a.lens.has_value() != b.lens.has_value())
    return false;
  return !a.lens || (a.lens->camera_matrix == b.lens->camera_matrix && a.lens->coefficients == b.lens->coefficients);
}

}  // namespace

void CameraClientPool::apply_description(size_t i, const mint::v1::CameraReply& reply,
                                         std::map<size_t, std::string>& failures, std::vector<std::string>& redescribed,
                                         std::vector<size_t>& changed) {
  const std::string& endpoint = servers_[i].endpoint;
  if (!reply.has_describe()) {
    failures[i] = endpoint + ": answered a describe request with something else";
    return;
  }
  std::vector<std::string> listed;
  for (const auto& d : reply.describe().cameras()) {
    listed.push_back(d.camera_id());
    RemoteCamera cam;
    cam.camera_id = d.camera_id();
    cam.size = {d.width(), d.height()};
    if (d.image_to_arena_size() != 9 || d.width() <= 0 || d.height() <= 0) {
      failures[i] = endpoint + ": camera " + d.camera_id() + " has an incomplete description";
      continue;
    }
    for (int k = 0; k < 9; ++k) cam.image_to_arena(k / 3, k % 3) = d.image_to_arena(k);
    if (d.camera_matrix_size() == 9) {
      tracker::LensDistortion lens;
      for (int k = 0; k < 9; ++k) lens.camera_matrix(k / 3, k % 3) = d.camera_matrix(k);
      lens.coefficients.assign(d.distortion_coefficients().begin(), d.distortion_coefficients().end());
      cam.lens = lens;
    }
    cam.server = i;
    const auto known = std::find_if(cameras_.begin(), cameras_.end(),
                                    [&](const RemoteCamera& c) { return c.camera_id == cam.camera_id; });
    if (known == cameras_.end()) {
      cameras_.push_back(cam);
      continue;
    }
    if (known->server != i) {
      failures[i] = endpoint + ": camera " + d.camera_id() + " is already served by another server";
      continue;
    }
    // A re-description (the server came back after failing).
    if (!known->served) redescribed.push_back(endpoint + ": serves camera " + cam.camera_id + " again");
    if (same_model(*known, cam)) {
      known->served = true;
      continue;
    }
    *known = cam;
    changed.push_back(static_cast<size_t>(known - cameras_.begin()));
    redescribed.push_back(endpoint + ": camera " + cam.camera_id +
                          " came back with a different model (size, homography or lens): using the new one");
  }
  for (auto& c : cameras_)
    if (c.server == i && c.served && std::find(listed.begin(), listed.end(), c.camera_id) == listed.end()) {
      c.served = false;
      redescribed.push_back(endpoint + ": no longer serves camera " + c.camera_id);
    }
  state_[i].described = true;
  state_[i].ever_described = true;
}

std::vector<std::string> CameraClientPool::discover() {
  std::vector<size_t> which;
  for (size_t i = 0; i < servers_.size(); ++i)
    if (!state_[i].described) which.push_back(i);
  return describe(which);
}

std::vector<std::string> CameraClientPool::describe(const std::vector<size_t>& which) {
  std::map<size_t, mint::v1::CameraRequest> requests;
  for (size_t i : which) requests[i] = describe_request();
  std::map<size_t, std::string> failures;
  const auto replies = round_trip(requests, failures, options_.timeout_ms);
  std::vector<std::string> redescribed;
  std::vector<size_t> changed;
  for (const auto& [i, request] : requests)
    if (replies[i]) apply_description(i, *replies[i], failures, redescribed, changed);
  std::vector<std::string> out;
  for (const auto& [i, why] : failures) out.push_back(why);
  return out;
}

PoolReply CameraClientPool::track(uint64_t frame_id, double frame_time_s, const std::vector<CameraRoi>& rois,
                                  const mint::v1::VirtualScene* virtual_scene) {
  PoolReply out;
  // Servers never described yet are asked first (and tracked in this call when they answer).
  std::vector<size_t> fresh;
  for (size_t i = 0; i < servers_.size(); ++i)
    if (!state_[i].ever_described) fresh.push_back(i);
  if (!fresh.empty())
    for (auto& why : describe(fresh)) out.failed_servers.push_back(std::move(why));
  TrackRound round;
  choose_servers(round);
  out.results.resize(rois.size());
  for (size_t k = 0; k < rois.size(); ++k) add_roi(k, rois[k], frame_id, frame_time_s, virtual_scene, round, out);
  std::map<size_t, std::string> failures;
  const int timeout_ms =
      round.full_scan ? std::max(options_.full_scan_timeout_ms, options_.timeout_ms) : options_.timeout_ms;
  const auto replies = round_trip(round.requests, failures, timeout_ms);
  update_server_states(round, replies, failures, out);
  for (const auto& [server, why] : failures) out.failed_servers.push_back(why);
  take_results(round, replies, failures, out);
  return out;
}

void CameraClientPool::choose_servers(TrackRound& round) {
  round.not_tracking.assign(servers_.size(), "");
  for (size_t i = 0; i < servers_.size(); ++i) {
    ServerState& st = state_[i];
    if (!st.ever_described) {
      round.not_tracking[i] = servers_[i].endpoint + ": has not described its cameras";
    } else if (st.skip_left > 0) {
      --st.skip_left;
      round.not_tracking[i] = servers_[i].endpoint + ": backing off after " + std::to_string(st.failures) +
                              " failed round(s) in a row; probed again in " + std::to_string(st.skip_left + 1) +
                              " cycle(s)";
    } else if (!st.described) {
      round.requests[i] = describe_request();
      round.not_tracking[i] = servers_[i].endpoint + ": being asked to describe its cameras again after failing";
    }
  }
}

void CameraClientPool::add_roi(size_t k, const CameraRoi& roi, uint64_t frame_id, double frame_time_s,
                               const mint::v1::VirtualScene* virtual_scene, TrackRound& round, PoolReply& out) {
  RoiMatches& res = out.results[k];
  res.roi_id = roi.roi_id;
  res.camera_id = roi.camera_id;
  const RemoteCamera* cam = nullptr;
  for (const auto& c : cameras_)
    if (c.camera_id == roi.camera_id) cam = &c;
  if (!cam) {
    res.error = "no reachable server owns camera " + roi.camera_id;
    return;
  }
  if (!cam->served) {
    res.error = servers_[cam->server].endpoint + " no longer serves camera " + roi.camera_id;
    return;
  }
  if (!round.not_tracking[cam->server].empty()) {
    res.error = round.not_tracking[cam->server];
    return;
  }
  auto& request = round.requests[cam->server];
  if (request.request_id() == 0) {
    request.set_schema_version(kSchemaVersion);
    request.set_request_id(next_request_id_++);
    request.mutable_track()->set_frame_id(frame_id);
    request.mutable_track()->set_frame_time_s(frame_time_s);
    if (virtual_scene) *request.mutable_track()->mutable_virtual_scene() = *virtual_scene;
  }
  auto* wire = request.mutable_track()->add_rois();
  const uint32_t wire_id = static_cast<uint32_t>(request.track().rois_size() - 1);  // unique per request
  wire->set_roi_id(wire_id);
  wire->set_camera_id(roi.camera_id);
  wire->set_x(roi.rect.x);
  wire->set_y(roi.rect.y);
  wire->set_width(roi.rect.width);
  wire->set_height(roi.rect.height);
  for (const auto& t : roi.tag_ids) wire->add_tag_ids(t);
  wire->set_max_features(roi.max_features);
  round.slot[{cam->server, wire_id}].push_back(k);
  round.full_scan = round.full_scan || roi.rect == cv::Rect(cv::Point(0, 0), cam->size);
  res.error = "no reply";  // until one arrives
}

void CameraClientPool::update_server_states(const TrackRound& round,
                                            const std::vector<std::optional<mint::v1::CameraReply>>& replies,
                                            std::map<size_t, std::string>& failures, PoolReply& out) {
  for (const auto& [i, request] : round.requests) {
    ServerState& st = state_[i];
    if (!connections_[i]) {  // lost the round (no reply in time, cannot connect): leave it out a while
      ++st.failures;
      st.skip_left = std::min(options_.max_backoff_rounds, 1 << std::min(st.failures - 1, 20));
      st.described = false;
    } else if (request.has_describe()) {
      if (replies[i]) apply_description(i, *replies[i], failures, out.redescribed, out.changed_models);
    } else if (replies[i]) {
      st.failures = 0;
    }
  }
}

void CameraClientPool::take_results(const TrackRound& round,
                                    const std::vector<std::optional<mint::v1::CameraReply>>& replies,
                                    const std::map<size_t, std::string>& failures, PoolReply& out) {
  // ROIs whose server sent no track reply say why.
  for (const auto& [key, indices] : round.slot) {
    const auto& reply = replies[key.first];
    for (size_t k : indices) {
      if (!reply || !reply->has_track()) {
        const auto f = failures.find(key.first);
        out.results[k].error = f != failures.end() ? f->second : "server sent no track reply";
      }
    }
  }
  for (size_t server = 0; server < replies.size(); ++server) {
    if (!replies[server] || !replies[server]->has_track()) continue;
    for (const auto& r : replies[server]->track().results()) {
      const auto it = round.slot.find({server, r.roi_id()});
      if (it == round.slot.end()) continue;  // a result for an ROI we did not ask about
      for (size_t k : it->second) take_result(server, r, out.results[k]);
    }
  }
}

void CameraClientPool::take_result(size_t server, const mint::v1::RoiResult& r, RoiMatches& res) {
  res.server_ms = r.process_ms();
  if (r.has_error() && r.error().code() != mint::v1::Error::OK) {
    res.error = r.error().message();
    // Restarted between two rounds without missing one, serving other cameras: describe it again.
    if (r.error().code() == mint::v1::Error::UNKNOWN_CAMERA) state_[server].described = false;
    return;
  }
  res.ok = true;
  res.error.clear();
  for (const auto& m : r.matches()) {
    tracker::TagMatches tm;
    tm.tag_id = m.tag_id();
    for (const auto& p : m.pairs())
      tm.pairs.push_back({cv::Point2f(p.image_x(), p.image_y()), cv::Point2f(p.tag_x(), p.tag_y()), p.response()});
    res.matches.push_back(std::move(tm));
  }
}

}  // namespace mint::tracker::server
