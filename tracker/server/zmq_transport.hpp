#pragma once
// ZeroMQ REQ/REP transport of the camera server, and the client pool the
// tracking server uses to gather feature pairs from several camera servers
// with a deadline (a server that does not answer in time = its cameras'
// features missing this cycle, reported; the others are used).
//
// A server that lost a round is left out of the following rounds, for twice
// as many each time it fails again (up to max_backoff_rounds), so a dead
// server does not cost the deadline every cycle; then it is probed by asking
// it to describe its cameras again (a restarted server may have been
// re-calibrated or serve other cameras), and tracked from the next round.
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

namespace mint::tracker::server {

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
  std::vector<std::string> allowed_clients = {};  // CURVE: serve only these client keys (Z85; empty: any)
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
  int timeout_ms = 250;  // per request round, wall clock
  // A round with a whole-frame ROI (a full scan: SIFT over every frame, at
  // start-up and while a robot is lost) waits this long instead.
  int full_scan_timeout_ms = 1500;
  int max_backoff_rounds = 20;        // longest a failed server is left out (rounds)
  std::optional<CurveKeyPair> curve;  // client keys (generated if a server needs CURVE and none given)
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
  std::string error;  // why not ok
  std::vector<tracker::TagMatches> matches;
  double server_ms = 0;
};

struct PoolReply {
  std::vector<RoiMatches> results;          // one per requested ROI, in request order
  std::vector<std::string> failed_servers;  // "endpoint: reason" of servers that did not answer usefully
  std::vector<std::string> redescribed;     // what a returning server's description changed (to log)
  std::vector<size_t> changed_models;       // indices into cameras() whose model a re-description changed
};

struct RemoteCamera {
  std::string camera_id;
  cv::Size size;
  cv::Matx33d image_to_arena;  // undistorted px -> arena in
  std::optional<tracker::LensDistortion> lens;
  size_t server = 0;   // index into the pool's servers
  bool served = true;  // false: its server, re-described, no longer serves it
  // The camera model to convert its pairs' image points to the arena.
  // Throws tracker::CameraModelError for a bad description.
  tracker::CameraModel model() const { return tracker::CameraModel(camera_id, size, image_to_arena, lens); }
};

class CameraClientPool {
 public:
  CameraClientPool(std::vector<ServerAddress> servers, ClientOptions options = {}, zmq::context_t* context = nullptr);
  ~CameraClientPool();

  // Asks every server not yet described for its cameras (in parallel, one
  // deadline). Servers that do not answer are listed in the returned
  // failures and asked again by later calls.
  std::vector<std::string> discover();
  const std::vector<RemoteCamera>& cameras() const { return cameras_; }

  // Sends each server the ROIs of its cameras, waits up to the deadline and
  // returns what came back. ROIs of a camera no server owns, or of a server
  // that failed, is backing off or is being re-described this round, come
  // back !ok with the reason. `virtual_scene` (virtual cameras only: the
  // robots' true poses) goes to every server asked.
  PoolReply track(uint64_t frame_id, double frame_time_s, const std::vector<CameraRoi>& rois,
                  const mint::v1::VirtualScene* virtual_scene = nullptr);

 private:
  struct Connection;
  // Sends one request per server index in `requests`; returns replies by
  // index (nullopt + reason on timeout/garbage).
  std::vector<std::optional<mint::v1::CameraReply>> round_trip(
      const std::map<size_t, mint::v1::CameraRequest>& requests, std::map<size_t, std::string>& failures,
      int timeout_ms);
  // The steps of track(): which servers take part in this round (the others
  // say why), each ROI into its server's request, the servers' back-off
  // after the round trip, then each ROI's matches or error from the replies.
  struct TrackRound {
    std::map<size_t, mint::v1::CameraRequest> requests;  // by server index
    std::vector<std::string> not_tracking;               // per server: why it sits out (empty: it tracks)
    std::map<std::pair<size_t, uint32_t>, std::vector<size_t>> slot;  // (server, wire roi id) -> result indices
    bool full_scan = false;  // a whole frame asked for: the round gets the full-scan deadline
  };
  void choose_servers(TrackRound& round);
  void add_roi(size_t k, const CameraRoi& roi, uint64_t frame_id, double frame_time_s,
               const mint::v1::VirtualScene* virtual_scene, TrackRound& round, PoolReply& out);
  void update_server_states(const TrackRound& round, const std::vector<std::optional<mint::v1::CameraReply>>& replies,
                            std::map<size_t, std::string>& failures, PoolReply& out);
  void take_results(const TrackRound& round, const std::vector<std::optional<mint::v1::CameraReply>>& replies,
                    const std::map<size_t, std::string>& failures, PoolReply& out);
  void take_result(size_t server, const mint::v1::RoiResult& r, RoiMatches& res);
  mint::v1::CameraRequest describe_request();
  // One round of describe requests to these servers; returns the failures.
  std::vector<std::string> describe(const std::vector<size_t>& which);
  // Takes server i's description: new cameras are added; on a re-description
  // a known camera's changed model replaces the old one (noted in
  // `redescribed`, its index in `changed`) and a camera it no longer lists
  // stops being served. Problems go to failures[i].
  void apply_description(size_t i, const mint::v1::CameraReply& reply, std::map<size_t, std::string>& failures,
                         std::vector<std::string>& redescribed, std::vector<size_t>& changed);

  std::vector<ServerAddress> servers_;
  ClientOptions options_;
  std::unique_ptr<zmq::context_t> own_context_;
  zmq::context_t* context_;
  std::vector<std::unique_ptr<Connection>> connections_;
  struct ServerState {
    bool described = false;  // false: (re-)describe it before tracking
    bool ever_described = false;
    int failures = 0;   // rounds lost in a row (reset by an answered track round)
    int skip_left = 0;  // rounds still to leave it out
  };
  std::vector<ServerState> state_;
  std::vector<RemoteCamera> cameras_;
  uint64_t next_request_id_ = 1;
};

}  // namespace mint::tracker::server
