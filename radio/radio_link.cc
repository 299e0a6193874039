#include "radio/radio_link.hpp"

#include <chrono>
#include <cstdio>
#include <map>
#include <stdexcept>

#include <sys/eventfd.h>
#include <unistd.h>

#include <zmq.hpp>

#include "mint.pb.h"
#include "common/mint/zmq_link.hpp"

namespace mint::radio {

struct RadioLink::Socket {
  zmq::context_t context{1};
  zmq::socket_t dealer{context, zmq::socket_type::dealer};
};

double RadioLink::wall_s() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

namespace {

void send_request(zmq::socket_t& s, v1::RadioRequest& request) {
  request.set_schema_version(v1::SCHEMA_VERSION_CURRENT);
  const std::string bytes = request.SerializeAsString();
  s.send(zmq::buffer(bytes), zmq::send_flags::dontwait);
}

void signal_fd(int fd) {
  const uint64_t one = 1;
  [[maybe_unused]] ssize_t n = ::write(fd, &one, sizeof one);
}

std::string seconds_text(double s) {
  char text[32];
  std::snprintf(text, sizeof text, "%g s", s);
  return text;
}

void clear_fd(int fd) {
  uint64_t value;
  [[maybe_unused]] ssize_t n = ::read(fd, &value, sizeof value);
}

}  // namespace

RadioLink::RadioLink(RadioLinkConfig config) : config_(std::move(config)), socket_(new Socket) {
  const std::string who = "radio daemon " + config_.endpoint;
  auto& s = socket_->dealer;
  s.set(zmq::sockopt::linger, 0);
  if (!config_.server_public_key_z85.empty())
    zmqlink::apply_client_curve(s, config_.server_public_key_z85,
                                config_.client_keys ? *config_.client_keys : zmqlink::generate_curve_keypair());
  else if (!zmqlink::is_loopback_endpoint(config_.endpoint)) {
    delete socket_;
    throw std::runtime_error(
        who + " is not on loopback: the testbed file must name its public key (radio: {daemon_public_key: FILE})");
  }
  s.connect(config_.endpoint);
  v1::RadioRequest hello;
  hello.mutable_hello()->set_experiment_id(config_.experiment_id);
  hello.mutable_hello()->set_mac_address(config_.mac_address);
  send_request(s, hello);
  zmq::pollitem_t item{s.handle(), 0, ZMQ_POLLIN, 0};
  zmq::poll(&item, 1, std::chrono::milliseconds(static_cast<int>(config_.hello_timeout_s * 1000)));
  zmq::message_t message;
  v1::RadioReply reply;
  if (!(item.revents & ZMQ_POLLIN) || !s.recv(message, zmq::recv_flags::dontwait) ||
      !reply.ParseFromArray(message.data(), static_cast<int>(message.size()))) {
    delete socket_;
    throw std::runtime_error(who + " did not answer within " + seconds_text(config_.hello_timeout_s) + " (" +
                             (config_.server_public_key_z85.empty()
                                  ? std::string("is mint-radiod running there?")
                                  : "is mint-radiod running there, and does its --allow-client-key list this "
                                    "testbed's client_keys?") +
                             ")");
  }
  if (reply.has_error()) {
    delete socket_;
    throw std::runtime_error(who + " refused: " + reply.error().message());
  }
  if (!config_.interface.empty() && reply.hello().interface() != config_.interface) {
    delete socket_;
    throw std::runtime_error(who + " drives interface " + reply.hello().interface() + ", not " + config_.interface +
                             " as the testbed file says");
  }
  retry_limit_ = reply.hello().retry_limit();
  notify_fd_ = eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  wake_fd_ = eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  thread_ = std::thread([this] { loop(); });
}

RadioLink::~RadioLink() {
  stop_.store(true);
  if (wake_fd_ >= 0) signal_fd(wake_fd_);
  if (thread_.joinable()) thread_.join();
  delete socket_;
  if (notify_fd_ >= 0) ::close(notify_fd_);
  if (wake_fd_ >= 0) ::close(wake_fd_);
}

void RadioLink::transmit(uint64_t frame_id, int32_t dst_mac, std::string ns_packet) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    outgoing_.push_back({frame_id, dst_mac, std::move(ns_packet)});
  }
  signal_fd(wake_fd_);
}

std::vector<RadioEvent> RadioLink::drain() {
  std::lock_guard<std::mutex> lock(mutex_);
  clear_fd(notify_fd_);
  std::vector<RadioEvent> out;
  out.swap(events_);
  return out;
}

double RadioLink::clock_offset_s() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return clock_.offset_s();
}

double RadioLink::clock_uncertainty_s() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return clock_.uncertainty_s();
}

void RadioLink::push(RadioEvent event) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    events_.push_back(std::move(event));
  }
  signal_fd(notify_fd_);
}

// The link's thread: once a second a clock probe, the frames ns handed over,
// the daemon's replies, then the transmits that timed out and the daemon's
// silence. Its state is its own (no lock); events go out through push().
class RadioLink::Loop {
 public:
  explicit Loop(RadioLink& link) : link_(link), s_(link.socket_->dealer), last_reply_(wall_s()) {}

  void run() {
    while (!link_.stop_.load()) {
      probe_clock(wall_s());
      zmq::pollitem_t items[] = {{s_.handle(), 0, ZMQ_POLLIN, 0}, {nullptr, link_.wake_fd_, ZMQ_POLLIN, 0}};
      zmq::poll(items, 2, std::chrono::milliseconds(50));
      if (items[1].revents & ZMQ_POLLIN) send_outgoing();
      read_replies();
      const double after = wall_s();
      expire_transmits(after);
      watch_silence(after);
    }
  }

 private:
  void probe_clock(double now) {
    if (now < next_probe_) return;
    v1::RadioRequest probe;
    probe.mutable_clock_probe()->set_client_send_s(now);
    send_request(s_, probe);
    next_probe_ = now + 1.0;
  }

  void send_outgoing() {
    clear_fd(link_.wake_fd_);
    std::deque<Outgoing> batch;
    {
      std::lock_guard<std::mutex> lock(link_.mutex_);
      batch.swap(link_.outgoing_);
    }
    for (auto& o : batch) {
      v1::RadioRequest request;
      request.mutable_transmit()->set_frame_id(o.frame_id);
      request.mutable_transmit()->set_dst_mac(o.dst_mac);
      request.mutable_transmit()->set_ns_packet(std::move(o.ns_packet));
      send_request(s_, request);
      in_flight_[o.frame_id] = wall_s();
    }
  }

  void read_replies() {
    zmq::message_t message;
    while (s_.recv(message, zmq::recv_flags::dontwait)) {
      v1::RadioReply reply;
      const double t1 = wall_s();
      if (!reply.ParseFromArray(message.data(), static_cast<int>(message.size()))) {
        RadioEvent e;
        e.kind = RadioEvent::Kind::Rejected;
        e.message = "a reply that is not a RadioReply";
        link_.push(std::move(e));
        continue;
      }
      last_reply_ = t1;
      if (silent_) {
        silent_ = false;
        RadioEvent e;
        e.kind = RadioEvent::Kind::DaemonBack;
        link_.push(std::move(e));
      }
      handle(reply, t1);
    }
  }

  void handle(const v1::RadioReply& reply, double t1) {
    if (reply.has_clock()) {
      std::lock_guard<std::mutex> lock(link_.mutex_);
      link_.clock_.add(reply.clock().client_send_s(), reply.clock().server_s(), t1);
    } else if (reply.has_transmit_status()) {
      const auto& st = reply.transmit_status();
      if (!in_flight_.erase(st.frame_id())) return;  // already given up on
      RadioEvent e;
      e.kind = RadioEvent::Kind::TransmitResult;
      e.frame_id = st.frame_id();
      e.delivered = st.delivered();
      e.attempts = st.attempts();
      link_.push(std::move(e));
    } else if (reply.has_received()) {
      const auto& r = reply.received();
      RadioEvent e;
      e.kind = RadioEvent::Kind::Received;
      e.src_mac = r.src_mac();
      e.dst_mac = r.dst_mac();
      e.ns_packet = r.ns_packet();
      {
        std::lock_guard<std::mutex> lock(link_.mutex_);
        e.arrival_local_s = link_.clock_.to_local(r.arrival_s());
      }
      link_.push(std::move(e));
    } else if (reply.has_error()) {
      RadioEvent e;
      e.kind = RadioEvent::Kind::Rejected;
      e.message = reply.error().message();
      link_.push(std::move(e));
    }
  }

  void expire_transmits(double now) {
    for (auto it = in_flight_.begin(); it != in_flight_.end();) {
      if (now - it->second < link_.config_.transmit_timeout_s) {
        ++it;
        continue;
      }
      RadioEvent e;
      e.kind = RadioEvent::Kind::TransmitResult;
      e.frame_id = it->first;
      e.timed_out = true;
      link_.push(std::move(e));
      it = in_flight_.erase(it);
    }
  }

  void watch_silence(double now) {
    if (silent_ || !(now - last_reply_ > link_.config_.silent_after_s)) return;
    silent_ = true;
    RadioEvent e;
    e.kind = RadioEvent::Kind::DaemonSilent;
    e.message =
        "radio daemon " + link_.config_.endpoint + " silent for " + std::to_string(link_.config_.silent_after_s) + " s";
    link_.push(std::move(e));
  }

  RadioLink& link_;
  zmq::socket_t& s_;
  std::map<uint64_t, double> in_flight_;  // frame id -> when it was handed over
  double last_reply_;
  double next_probe_ = 0.0;
  bool silent_ = false;
};

void RadioLink::loop() { Loop(*this).run(); }

}  // namespace mint::radio
