#pragma once
// ns's end of one node's radio: the DEALER link to the node's mint-radiod,
// on a thread of its own so that ns's scheduler never waits on the network.
// ns hands it frames (transmit) and drains what came back (events) when
// notify_fd() is readable — a Tcl file handler under ns's RealTime
// scheduler. Clock probes run on the thread every second; received frames'
// arrival times are converted to this machine's clock with the measured
// offset (radio/clock_sync.hpp).
#include <atomic>
#include <cstdint>
#include <deque>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "common/mint/zmq_link.hpp"
#include "radio/clock_sync.hpp"

namespace mint::radio {

struct RadioLinkConfig {
  std::string endpoint;               // the radiod's --bind
  std::string server_public_key_z85;  // off loopback: the radiod's CURVE key
  // With a server key: who ns is to the radiod's allow-list (the testbed
  // file's client_keys); a fresh pair (served only by a radiod without an
  // allow-list, i.e. on loopback) when not given.
  std::optional<zmqlink::CurveKeyPair> client_keys;
  std::string interface;              // what the testbed file says it drives (checked at hello)
  uint64_t experiment_id = 0;
  int32_t mac_address = 0;
  double hello_timeout_s = 3.0;
  double silent_after_s = 2.0;      // no reply for this long: the daemon is reported silent
  double transmit_timeout_s = 0.5;  // a frame without a result by then counts as undelivered
};

struct RadioEvent {
  enum class Kind { Received, TransmitResult, DaemonSilent, DaemonBack, Rejected };
  Kind kind = Kind::Received;
  // Received
  int32_t src_mac = 0, dst_mac = 0;
  std::string ns_packet;
  double arrival_local_s = 0;  // this machine's wall clock
  // TransmitResult
  uint64_t frame_id = 0;
  bool delivered = false;
  int attempts = 0;
  bool timed_out = false;  // no result from the daemon in time
  // Rejected / DaemonSilent
  std::string message;
};

struct RadioLinkCounters {
  uint64_t sent = 0, delivered = 0, undelivered = 0, timed_out = 0, received = 0;
};

class RadioLink {
 public:
  // Connects and says hello; throws std::runtime_error naming the daemon when
  // it does not answer in time or drives another interface than configured.
  explicit RadioLink(RadioLinkConfig config);
  ~RadioLink();
  RadioLink(const RadioLink&) = delete;
  RadioLink& operator=(const RadioLink&) = delete;

  void transmit(uint64_t frame_id, int32_t dst_mac, std::string ns_packet);
  // Readable while events are waiting.
  int notify_fd() const { return notify_fd_; }
  std::vector<RadioEvent> drain();
  double clock_offset_s() const;
  double clock_uncertainty_s() const;
  int retry_limit() const { return retry_limit_; }
  static double wall_s();

 private:
  struct Outgoing {
    uint64_t frame_id;
    int32_t dst_mac;
    std::string ns_packet;
  };
  class Loop;  // the thread's steps (radio_link.cc)
  void loop();
  void push(RadioEvent event);

  RadioLinkConfig config_;
  int notify_fd_ = -1;  // eventfd: thread -> ns
  int wake_fd_ = -1;    // eventfd: ns -> thread
  int retry_limit_ = 0;
  std::atomic<bool> stop_{false};
  mutable std::mutex mutex_;
  std::deque<Outgoing> outgoing_;
  std::vector<RadioEvent> events_;
  ClockOffsetEstimator clock_;
  std::thread thread_;
  struct Socket;
  Socket* socket_ = nullptr;
};

}  // namespace mint::radio
