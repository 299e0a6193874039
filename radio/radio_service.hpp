#pragma once
// mint-radiod's work: carries ns-2's frames for one node over a real network
// interface. ns (Mac/MintRadio, through radio::RadioLink) sends frames and
// clock probes on a DEALER socket; this daemon's ROUTER answers with transmit
// results and pushes up every frame the interface receives for that node.
//
// The MAC it stands in for is 802.11's, reduced to what ns-2's routing
// protocols observe: broadcast frames go out once; a unicast frame waits for
// the receiver's acknowledgement (a frame of its own over the same air) and
// is sent again up to retry_limit times before it is reported undelivered —
// the failed-unicast callback AODV and DSR detect broken links by. Receivers
// drop duplicates (a lost acknowledgement) and frames of other experiments.
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <zmq.hpp>

#include "mint.pb.h"
#include "common/mint/zmq_link.hpp"
#include "radio/air_frame.hpp"
#include "radio/air_socket.hpp"

namespace mint::radio {

struct RadioServiceConfig {
  std::string interface;
  uint16_t udp_port = 5600;
  int retry_limit = 7;           // attempts of a unicast frame (802.11's short retry limit)
  double ack_timeout_s = 0.005;  // per attempt
  double clock_offset_s = 0.0;   // added to this daemon's clock: rig tests of the clock correction
  int64_t max_request_bytes = 1 << 20;
  // CURVE only: when not empty, only ns processes holding one of these
  // client keys (Z85; the testbed file's client_keys) are served, others
  // get no reply and are logged to `security_log` (default std::cerr).
  std::vector<std::string> allowed_clients;
  zmqlink::SecurityLog security_log;
};

class RadioService {
 public:
  // Binds `endpoint` (loopback or ipc:// without keys; anything else only
  // with CURVE keys and an allow-list of clients, the rule every daemon
  // follows: mint::daemon::check_bind) and opens the interface. Throws
  // std::runtime_error naming what failed.
  RadioService(RadioServiceConfig config, const std::string& endpoint,
               const std::optional<zmqlink::CurveKeyPair>& curve);
  // The checks every request passes before it is acted on (parses, schema
  // version, a hello's MAC, a frame's size); what on_request runs first. On
  // a refusal, `code` and `message` say why and false is returned.
  static bool parse_request(const void* data, size_t size, v1::RadioRequest& request, v1::Error::Code& code,
                            std::string& message);
  // One round: waits up to timeout_ms for a request or a datagram.
  void serve_once(int timeout_ms);
  double now_s() const;
  const v1::RadioCounters& counters() const { return counters_; }
  const std::string& endpoint() const { return endpoint_; }

 private:
  struct PendingUnicast {
    uint64_t frame_id = 0;
    AirFrame frame;
    int attempts = 0;
    double deadline_s = 0;
  };
  void on_request(const std::string& client, const zmq::message_t& body);
  void on_transmit(const v1::RadioTransmitRequest& t);
  void on_datagram(const std::string& datagram);
  void deliver_up(const AirFrame& frame, double arrival_s);
  void acknowledge(const AirFrame& frame);
  void retransmit_due();
  void reply(const v1::RadioReply& reply);
  void reply_error(const std::string& client, v1::Error::Code code, const std::string& message);
  void send_on_air(const AirFrame& frame);

  RadioServiceConfig config_;
  zmq::context_t context_;
  std::unique_ptr<zmqlink::ClientAllowList> allow_list_;  // before router_: outlives its handshakes
  zmq::socket_t router_;
  std::string endpoint_;
  AirSocket air_;
  std::string client_;  // routing id of the ns that said hello
  uint64_t experiment_id_ = 0;
  int32_t mac_ = -1;
  bool joined_ = false;
  uint32_t next_seq_ = 1;
  std::map<uint32_t, PendingUnicast> pending_;  // by sequence number
  std::map<int32_t, uint32_t> last_seq_from_;   // duplicate filter, per sender
  v1::RadioCounters counters_;
};

}  // namespace mint::radio
