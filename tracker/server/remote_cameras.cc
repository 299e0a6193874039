#include "tracker/server/remote_cameras.hpp"

#include <algorithm>
#include <chrono>
#include <iostream>
#include <stdexcept>
#include <thread>

namespace mint::tracker::server {

PooledCameraServers::PooledCameraServers(const std::vector<ExpectedCamera>& expected, RemoteCameraOptions options)
    : log_(std::move(options.log)) {
  if (!log_) log_ = [](const std::string& line) { std::cerr << "camera servers: " << line << "\n"; };
  if (expected.empty()) throw std::invalid_argument("camera servers: no cameras expected from any server");
  std::vector<ServerAddress> servers;
  for (const auto& e : expected) {
    const auto same = [&](const ServerAddress& s) { return s.endpoint == e.endpoint; };
    const auto known = std::find_if(servers.begin(), servers.end(), same);
    if (known == servers.end())
      servers.push_back({e.endpoint, e.server_public_z85});
    else if (known->server_public_z85 != e.server_public_z85)
      throw std::invalid_argument("camera servers: cameras of " + e.endpoint + " are given different public keys");
  }
  ClientOptions client;
  client.timeout_ms = options.timeout_ms;
  client.full_scan_timeout_ms = options.full_scan_timeout_ms;
  client.max_backoff_rounds = options.max_backoff_cycles;
  client.curve = options.client_keys;
  pool_ = std::make_unique<CameraClientPool>(servers, client);

  // Freshly started servers may still be loading their tags: ask until all answered.
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::milliseconds(options.startup_timeout_ms);
  std::vector<std::string> failures = pool_->discover();
  while (!failures.empty() && std::chrono::steady_clock::now() < give_up) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    failures = pool_->discover();
  }
  std::string problems;
  for (const auto& f : failures) problems += (problems.empty() ? "" : "; ") + f;
  for (const auto& e : expected) {
    const auto& cams = pool_->cameras();
    const auto it =
        std::find_if(cams.begin(), cams.end(), [&](const RemoteCamera& c) { return c.camera_id == e.camera_id; });
    if (it == cams.end()) {
      const bool answered = std::none_of(failures.begin(), failures.end(),
                                         [&](const std::string& f) { return f.rfind(e.endpoint + ":", 0) == 0; });
      std::string served;
      for (const auto& c : cams)
        if (servers[c.server].endpoint == e.endpoint) served += (served.empty() ? "" : ", ") + c.camera_id;
      if (answered)  // (failures already name the servers that did not)
        problems += (problems.empty() ? "" : "; ") + ("camera " + e.camera_id + " is not served by " + e.endpoint +
                                                      " (it serves " + (served.empty() ? "no camera" : served) + ")");
      continue;
    }
    if (servers[it->server].endpoint != e.endpoint) {
      problems += (problems.empty() ? "" : "; ") + ("camera " + e.camera_id + " is served by " +
                                                    servers[it->server].endpoint + ", not by " + e.endpoint);
      continue;
    }
    try {
      models_.push_back(it->model());
    } catch (const std::exception& ex) {
      problems += (problems.empty() ? "" : "; ") + ("camera " + e.camera_id + ": bad description: " + ex.what());
    }
  }
  if (!problems.empty()) throw std::runtime_error("camera servers: " + problems);
}

void PooledCameraServers::set_virtual_scene(const std::vector<VirtualRobotState>& robots) {
  scene_.Clear();
  for (const auto& r : robots) {
    auto* s = scene_.add_robots();
    s->set_robot_id(r.robot_id);
    s->set_x_in(r.pose.x);
    s->set_y_in(r.pose.y);
    s->set_theta_rad(r.pose.theta);
    s->set_vx_in_s(r.velocity_in_s.x);
    s->set_vy_in_s(r.velocity_in_s.y);
    s->set_omega_rad_s(r.omega_rad_s);
  }
  has_scene_ = true;
}

std::vector<tracker::RemoteCameras::Result> PooledCameraServers::match(uint64_t cycle, double t_s,
                                                                       const std::vector<Roi>& rois) {
  std::vector<CameraRoi> wire;
  for (size_t k = 0; k < rois.size(); ++k)
    wire.push_back({static_cast<uint32_t>(k), rois[k].camera_id, rois[k].rect, rois[k].tag_ids,
                    static_cast<uint32_t>(std::max(0, rois[k].max_features))});
  PoolReply reply = pool_->track(cycle, t_s, wire, has_scene_ ? &scene_ : nullptr);
  failed_servers_ = std::move(reply.failed_servers);
  for (const auto& line : reply.redescribed) log_(line);
  for (size_t index : reply.changed_models) {
    const RemoteCamera& cam = pool_->cameras().at(index);
    for (auto& model : models_) {
      if (model.id() != cam.camera_id) continue;  // (cameras beyond the expected ones are not used)
      try {
        model = cam.model();
        changed_models_.push_back(model);
      } catch (const std::exception& e) {
        log_("camera " + cam.camera_id + ": the new description is unusable, keeping the old model: " + e.what());
      }
    }
  }
  std::vector<Result> out(rois.size());
  for (size_t k = 0; k < rois.size() && k < reply.results.size(); ++k) {
    out[k].ok = reply.results[k].ok;
    out[k].error = std::move(reply.results[k].error);
    out[k].matches = std::move(reply.results[k].matches);
  }
  return out;
}

std::vector<tracker::CameraModel> PooledCameraServers::take_changed_models() {
  std::vector<tracker::CameraModel> out;
  out.swap(changed_models_);
  return out;
}

}  // namespace mint::tracker::server
