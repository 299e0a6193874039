#pragma once
// ZeroMQ REQ/REP transport of the camera server, and the client pool the
// tracking server uses to gather feature pairs from several camera servers
// with a deadline (a server that does not answer in time = its cameras'
// features missing this cycle, reported; the others are used).
//
// Security: the bind rule and CURVE keys of mint/zmq_link.hpp.
#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <zmq.hpp>

#include "mint/zmq_link.hpp"
#include "tracker/server/camera_service.hpp"

namespace mint::camsrv {

constexpr const char* kDefaultEndpoint = "tcp://127.0.0.1:5560";

using zmqlink::CurveKeyPair;
using zmqlink::generate_curve_keypair;
using zmqlink::is_loopback_endpoint;
using zmqlink::read_curve_key;

struct ServerTransportOptions {
  std::string endpoint = kDefaultEndpoint;
  std::optional<CurveKeyPair> curve;  // required for a non-loopback endpoint
  // Transport cap: larger messages make ZeroMQ drop the connection outright.
  // Requests between the service's limit and this one get an OVERSIZED reply.
  int64_t hard_max_message_bytes = 16 * 1024 * 1024;
};

class ZmqCameraServer {
 public:
  // Binds (see zmqlink::ZmqReplier).
  ZmqCameraServer(CameraService& service, ServerTransportOptions options, zmq::context_t* context = nullptr);
  const std::string& endpoint() const { return replier_.endpoint(); }
  // Answers at most one request, waiting up to timeout_ms for it.
  bool serve_one(int timeout_ms);
  // Serves until `stop` becomes true (checked every 100 ms).
  void serve(const std::atomic<bool>& stop);

 private:
  std::string reply_to(const void* data, size_t size, bool multipart);

  CameraService& service_;
  zmqlink::ZmqReplier replier_;
};

struct ServerAddress {
  std::string endpoint;
  std::string server_public_z85;  // empty: no CURVE
};

struct ClientOptions {
  int timeout_ms = 250;                   // per request round, wall clock
  std::optional<CurveKeyPair> curve;      // client keys (generated if a server needs CURVE and none given)
  int64_t max_reply_bytes = 16 * 1024 * 1024;
};

struct CameraRoi {
  uint32_t roi_id = 0;
  std::string camera_id;
  cv::Rect rect;
  std::vector<std::string> tag_ids;  // empty = all tags the server knows
  uint32_t max_features = 0;         // 0 = the server's default
};

struct RoiMatches {
  uint32_t roi_id = 0;
  std::string camera_id;
  bool ok = false;
  std::string error;                 // why not ok
  std::vector<tracker::TagMatches> matches;
  double server_ms = 0;
};

struct PoolReply {
  std::vector<RoiMatches> results;            // one per requested ROI, in request order
  std::vector<std::string> failed_servers;    // "endpoint: reason" of servers that did not answer usefully
};

struct RemoteCamera {
  std::string camera_id;
  cv::Size size;
  cv::Matx33d image_to_arena;                  // undistorted px -> arena in
  std::optional<tracker::LensDistortion> lens;
  size_t server = 0;  // index into the pool's servers
  // The camera model to convert its pairs' image points to the arena.
  // Throws tracker::CameraModelError for a bad description.
  tracker::CameraModel model() const { return tracker::CameraModel(camera_id, size, image_to_arena, lens); }
};

class CameraClientPool {
 public:
  CameraClientPool(std::vector<ServerAddress> servers, ClientOptions options = {},
                   zmq::context_t* context = nullptr);
  ~CameraClientPool();

  // Asks every server for its cameras (in parallel, one deadline). Servers
  // that do not answer are listed in the returned failures and asked again
  // by later calls.
  std::vector<std::string> discover();
  const std::vector<RemoteCamera>& cameras() const { return cameras_; }

  // Sends each server the ROIs of its cameras, waits up to the deadline and
  // returns what came back. ROIs of a camera no server owns, or of a server
  // that failed, come back !ok with the reason. `virtual_scene` (virtual
  // cameras only: the robots' true poses) goes to every server asked.
  PoolReply track(uint64_t frame_id, double frame_time_s, const std::vector<CameraRoi>& rois,
                  const mint::v1::VirtualScene* virtual_scene = nullptr);

 private:
  struct Connection;
  // Sends one request per server index in `requests`; returns replies by
  // index (nullopt + reason on timeout/garbage).
  std::vector<std::optional<mint::v1::CameraReply>> round_trip(
      const std::map<size_t, mint::v1::CameraRequest>& requests, std::map<size_t, std::string>& failures);

  std::vector<ServerAddress> servers_;
  ClientOptions options_;
  std::unique_ptr<zmq::context_t> own_context_;
  zmq::context_t* context_;
  std::vector<std::unique_ptr<Connection>> connections_;
  std::vector<bool> described_;
  std::vector<RemoteCamera> cameras_;
  uint64_t next_request_id_ = 1;
};

}  // namespace mint::camsrv
