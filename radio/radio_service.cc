#include "radio/radio_service.hpp"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace mint::radio {
namespace {

double wall_s() { return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count(); }

}  // namespace

RadioService::RadioService(RadioServiceConfig config, const std::string& endpoint,
                           const std::optional<zmqlink::CurveKeyPair>& curve)
    : config_(std::move(config)), context_(1), air_(config_.interface, config_.udp_port) {
  if (config_.retry_limit < 1) throw std::runtime_error("radio: retry limit must be at least 1");
  if (!(config_.ack_timeout_s > 0)) throw std::runtime_error("radio: the acknowledgement timeout must be positive");
  if (!zmqlink::is_loopback_endpoint(endpoint) && (!curve || config_.allowed_clients.empty()))
    throw std::runtime_error("radio: " + endpoint +
                             " is not loopback: serve it with CURVE keys and an allow-list of clients "
                             "(--curve-keys DIR --allow-client-key FILE)");
  if (!config_.allowed_clients.empty() && !curve)
    throw std::runtime_error("radio: an allow-list of clients needs CURVE keys (clients are known by their key)");
  if (!config_.allowed_clients.empty())
    allow_list_ = std::make_unique<zmqlink::ClientAllowList>(context_, config_.allowed_clients, endpoint,
                                                             config_.security_log);
  router_ = zmq::socket_t(context_, zmq::socket_type::router);
  if (curve) {
    router_.set(zmq::sockopt::curve_server, 1);
    router_.set(zmq::sockopt::curve_secretkey, curve->secret_z85);
  }
  if (allow_list_) allow_list_->guard(router_);
  router_.set(zmq::sockopt::maxmsgsize, config_.max_request_bytes);
  router_.set(zmq::sockopt::linger, 0);
  try {
    router_.bind(endpoint);
  } catch (const zmq::error_t& e) {
    throw std::runtime_error("radio: cannot bind " + endpoint + ": " + e.what());
  }
  endpoint_ = router_.get(zmq::sockopt::last_endpoint);
}

double RadioService::now_s() const { return wall_s() + config_.clock_offset_s; }

void RadioService::serve_once(int timeout_ms) {
  // Retransmissions are due within the acknowledgement timeout: wait no longer.
  if (!pending_.empty()) {
    double next = pending_.begin()->second.deadline_s;
    for (const auto& entry : pending_) next = std::min(next, entry.second.deadline_s);
    const int until_ms = static_cast<int>(std::max(0.0, (next - now_s()) * 1000.0)) + 1;
    timeout_ms = std::min(timeout_ms, until_ms);
  }
  zmq::pollitem_t items[] = {{router_.handle(), 0, ZMQ_POLLIN, 0}, {nullptr, air_.fd(), ZMQ_POLLIN, 0}};
  try {
    zmq::poll(items, 2, std::chrono::milliseconds(timeout_ms));
  } catch (const zmq::error_t& e) {
    if (e.num() == EINTR) return;  // a signal: the caller checks whether to stop
    throw;
  }
  if (items[1].revents & ZMQ_POLLIN)
    while (auto datagram = air_.receive()) on_datagram(*datagram);
  if (items[0].revents & ZMQ_POLLIN) {
    zmq::message_t id, body;
    while (router_.recv(id, zmq::recv_flags::dontwait)) {
      if (!id.more()) continue;  // a routing id always precedes the body
      if (!router_.recv(body, zmq::recv_flags::none)) break;
      bool extra = body.more();
      while (extra) {  // a multipart request is never valid: drain it
        zmq::message_t rest;
        (void)router_.recv(rest, zmq::recv_flags::none);
        extra = rest.more();
      }
      on_request(id.to_string(), body);
    }
  }
  retransmit_due();
}

void RadioService::reply(const v1::RadioReply& r) {
  if (client_.empty()) return;
  v1::RadioReply out = r;
  out.set_schema_version(v1::SCHEMA_VERSION_CURRENT);
  *out.mutable_counters() = counters_;
  const std::string bytes = out.SerializeAsString();
  router_.send(zmq::buffer(client_), zmq::send_flags::sndmore | zmq::send_flags::dontwait);
  router_.send(zmq::buffer(bytes), zmq::send_flags::dontwait);
}

void RadioService::reply_error(const std::string& client, v1::Error::Code code, const std::string& message) {
  std::fprintf(stderr, "mint-radiod: rejected a request: %s\n", message.c_str());
  v1::RadioReply r;
  r.set_schema_version(v1::SCHEMA_VERSION_CURRENT);
  r.mutable_error()->set_code(code);
  r.mutable_error()->set_message(message);
  const std::string bytes = r.SerializeAsString();
  router_.send(zmq::buffer(client), zmq::send_flags::sndmore | zmq::send_flags::dontwait);
  router_.send(zmq::buffer(bytes), zmq::send_flags::dontwait);
}

bool RadioService::parse_request(const void* data, size_t size, v1::RadioRequest& request, v1::Error::Code& code,
                                 std::string& message) {
  auto refuse = [&](v1::Error::Code c, std::string m) {
    code = c;
    message = std::move(m);
    return false;
  };
  if (size > static_cast<size_t>(std::numeric_limits<int>::max()) ||
      !request.ParseFromArray(data, static_cast<int>(size)))
    return refuse(v1::Error::MALFORMED, "not a RadioRequest");
  if (request.schema_version() != v1::SCHEMA_VERSION_CURRENT)
    return refuse(v1::Error::UNSUPPORTED_VERSION,
                  "schema version " + std::to_string(request.schema_version()) + " (this daemon speaks 1)");
  if (request.has_hello() && request.hello().mac_address() < 0)
    return refuse(v1::Error::INVALID_ARGUMENT, "negative MAC address");
  if (request.has_transmit() && request.transmit().ns_packet().size() > kMaxAirPayloadBytes)
    return refuse(v1::Error::OVERSIZED, "frame larger than " + std::to_string(kMaxAirPayloadBytes));
  return true;
}

void RadioService::on_request(const std::string& client, const zmq::message_t& body) {
  v1::RadioRequest request;
  v1::Error::Code code = v1::Error::MALFORMED;
  std::string why;
  if (!parse_request(body.data(), body.size(), request, code, why)) return reply_error(client, code, why);
  if (request.has_hello()) {
    // A new hello (ns restarted, or another experiment) takes the daemon over.
    client_ = client;
    experiment_id_ = request.hello().experiment_id();
    mac_ = request.hello().mac_address();
    joined_ = true;
    pending_.clear();
    last_seq_from_.clear();
    v1::RadioReply r;
    r.mutable_hello()->set_server_version("mint-radiod 1");
    r.mutable_hello()->set_interface(air_.interface());
    r.mutable_hello()->set_retry_limit(config_.retry_limit);
    return reply(r);
  }
  if (client != client_ || !joined_)
    return reply_error(client, v1::Error::INVALID_ARGUMENT, "say hello first (this daemon serves one experiment)");
  if (request.has_clock_probe()) {
    v1::RadioReply r;
    r.mutable_clock()->set_client_send_s(request.clock_probe().client_send_s());
    r.mutable_clock()->set_server_s(now_s());
    return reply(r);
  }
  if (request.has_transmit()) return on_transmit(request.transmit());
  reply_error(client, v1::Error::MALFORMED, "empty RadioRequest");
}

void RadioService::send_on_air(const AirFrame& frame) {
  if (air_.broadcast(encode_air_frame(frame))) counters_.set_sent(counters_.sent() + 1);
}

void RadioService::on_transmit(const v1::RadioTransmitRequest& t) {
  AirFrame frame;
  frame.kind = AirFrameKind::Data;
  frame.experiment_id = experiment_id_;
  frame.src_mac = mac_;
  frame.dst_mac = t.dst_mac() < 0 ? kBroadcastMac : t.dst_mac();
  frame.seq = next_seq_++;
  frame.payload = t.ns_packet();
  send_on_air(frame);
  if (frame.dst_mac == kBroadcastMac) {
    v1::RadioReply r;
    r.mutable_transmit_status()->set_frame_id(t.frame_id());
    r.mutable_transmit_status()->set_delivered(true);
    r.mutable_transmit_status()->set_attempts(1);
    return reply(r);
  }
  pending_[frame.seq] = {t.frame_id(), std::move(frame), 1, now_s() + config_.ack_timeout_s};
}

void RadioService::retransmit_due() {
  const double now = now_s();
  for (auto it = pending_.begin(); it != pending_.end();) {
    PendingUnicast& p = it->second;
    if (p.deadline_s > now) {
      ++it;
      continue;
    }
    if (p.attempts < config_.retry_limit) {
      ++p.attempts;
      p.deadline_s = now + config_.ack_timeout_s;
      send_on_air(p.frame);
      ++it;
      continue;
    }
    counters_.set_failed(counters_.failed() + 1);
    v1::RadioReply r;
    r.mutable_transmit_status()->set_frame_id(p.frame_id);
    r.mutable_transmit_status()->set_delivered(false);
    r.mutable_transmit_status()->set_attempts(p.attempts);
    it = pending_.erase(it);
    reply(r);
  }
}

void RadioService::on_datagram(const std::string& datagram) {
  const double arrival = now_s();
  std::string why;
  auto frame = decode_air_frame(datagram.data(), datagram.size(), &why);
  if (!frame) {
    counters_.set_dropped_malformed(counters_.dropped_malformed() + 1);
    return;
  }
  if (!joined_ || frame->src_mac == mac_) return;  // our own broadcast, looped back
  if (frame->experiment_id != experiment_id_) {
    counters_.set_dropped_other_experiment(counters_.dropped_other_experiment() + 1);
    return;
  }
  if (frame->kind == AirFrameKind::Ack) {
    if (frame->dst_mac != mac_) return;
    auto it = pending_.find(frame->seq);
    if (it == pending_.end() || it->second.frame.dst_mac != frame->src_mac) return;  // late or stray
    counters_.set_acked(counters_.acked() + 1);
    v1::RadioReply r;
    r.mutable_transmit_status()->set_frame_id(it->second.frame_id);
    r.mutable_transmit_status()->set_delivered(true);
    r.mutable_transmit_status()->set_attempts(it->second.attempts);
    pending_.erase(it);
    return reply(r);
  }
  if (frame->dst_mac != kBroadcastMac && frame->dst_mac != mac_) return;  // for another node
  if (frame->dst_mac == mac_) {
    acknowledge(*frame);
    auto last = last_seq_from_.find(frame->src_mac);
    if (last != last_seq_from_.end() && last->second == frame->seq) return;  // a retry whose ack was lost
    last_seq_from_[frame->src_mac] = frame->seq;
  }
  deliver_up(*frame, arrival);
}

void RadioService::acknowledge(const AirFrame& frame) {
  AirFrame ack;
  ack.kind = AirFrameKind::Ack;
  ack.experiment_id = experiment_id_;
  ack.src_mac = mac_;
  ack.dst_mac = frame.src_mac;
  ack.seq = frame.seq;
  if (air_.broadcast(encode_air_frame(ack))) counters_.set_sent(counters_.sent() + 1);
}

void RadioService::deliver_up(const AirFrame& frame, double arrival_s) {
  counters_.set_received(counters_.received() + 1);
  v1::RadioReply r;
  auto* up = r.mutable_received();
  up->set_src_mac(frame.src_mac);
  up->set_dst_mac(frame.dst_mac);
  up->set_ns_packet(frame.payload);
  up->set_arrival_s(arrival_s);
  up->set_has_rssi(false);  // a UDP socket does not see the signal strength
  reply(r);
}

}  // namespace mint::radio
