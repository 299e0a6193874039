#include "mint/zmq_link.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <iostream>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace mint::zmqlink {
namespace {

void apply_server_curve(zmq::socket_t& s, const CurveKeyPair& keys) {
  s.set(zmq::sockopt::curve_server, 1);
  s.set(zmq::sockopt::curve_secretkey, keys.secret_z85);
}

// A Z85 key as the 32 bytes ZAP hands over; throws naming the key.
std::string z85_to_binary(const std::string& z85) {
  std::uint8_t bin[32];
  if (z85.size() != 40 || !zmq_z85_decode(bin, z85.c_str()))
    throw std::invalid_argument("client key '" + z85 + "' is not a 40-character Z85 key");
  return std::string(reinterpret_cast<const char*>(bin), sizeof bin);
}

std::string binary_to_z85(const std::string& bin) {
  if (bin.size() != 32) return "(" + std::to_string(bin.size()) + "-byte key)";
  char z85[41] = {};
  zmq_z85_encode(z85, reinterpret_cast<const std::uint8_t*>(bin.data()), bin.size());
  return z85;
}

}  // namespace

void apply_client_curve(zmq::socket_t& s, const std::string& server_public_z85, const CurveKeyPair& client) {
  s.set(zmq::sockopt::curve_serverkey, server_public_z85);
  s.set(zmq::sockopt::curve_publickey, client.public_z85);
  s.set(zmq::sockopt::curve_secretkey, client.secret_z85);
}

CurveKeyPair generate_curve_keypair() {
  char pub[41] = {}, sec[41] = {};
  if (zmq_curve_keypair(pub, sec) != 0)
    throw std::runtime_error("cannot generate CURVE keys (libzmq built without CURVE support?)");
  return {pub, sec};
}

// ZAP (RFC 27) for CURVE, one thread per server context.
ClientAllowList::ClientAllowList(zmq::context_t& context, const std::vector<std::string>& allowed_z85,
                                 const std::string& endpoint, SecurityLog log)
    : socket_(context, zmq::socket_type::rep), endpoint_(endpoint), log_(std::move(log)) {
  if (!log_) log_ = [](const std::string& line) { std::cerr << line << "\n"; };
  for (const std::string& k : allowed_z85) allowed_.push_back(z85_to_binary(k));
  socket_.set(zmq::sockopt::linger, 0);
  try {
    socket_.bind("inproc://zeromq.zap.01");
  } catch (const zmq::error_t& e) {
    throw std::runtime_error("cannot start the CURVE client check (ZAP) for " + endpoint + ": " + e.what());
  }
  thread_ = std::thread([this] { run(); });
}

ClientAllowList::~ClientAllowList() {
  stop_ = true;
  thread_.join();
}

void ClientAllowList::guard(zmq::socket_t& server) const { server.set(zmq::sockopt::zap_domain, "mint"); }

void ClientAllowList::run() {
  while (!stop_) {
    zmq::pollitem_t item{static_cast<void*>(socket_), 0, ZMQ_POLLIN, 0};
    try {
      zmq::poll(&item, 1, std::chrono::milliseconds(50));
      if (item.revents & ZMQ_POLLIN) answer_one();
    } catch (const zmq::error_t& e) {
      if (e.num() == ETERM) return;
      if (e.num() != EINTR) log_("CURVE client check (ZAP) on " + endpoint_ + ": " + e.what());
    }
  }
}

void ClientAllowList::answer_one() {
  std::vector<std::string> frames;
  do {
    zmq::message_t m;
    if (!socket_.recv(m, zmq::recv_flags::none)) return;
    frames.emplace_back(static_cast<const char*>(m.data()), m.size());
  } while (socket_.get(zmq::sockopt::rcvmore));
  // version, request id, domain, address, identity, mechanism, credentials...
  const std::string version = frames.size() > 0 ? frames[0] : "";
  const std::string request_id = frames.size() > 1 ? frames[1] : "";
  const std::string address = frames.size() > 3 ? frames[3] : "?";
  const std::string mechanism = frames.size() > 5 ? frames[5] : "";
  const std::string key = frames.size() > 6 ? frames[6] : "";
  const bool allowed = frames.size() >= 7 && version == "1.0" && mechanism == "CURVE" &&
                       std::find(allowed_.begin(), allowed_.end(), key) != allowed_.end();
  if (!allowed)
    log_("refused a client from " + address + " on " + endpoint_ + ": " +
         (mechanism == "CURVE" ? "public key " + binary_to_z85(key) + " is not on the allow-list"
                               : "mechanism '" + mechanism + "' (CURVE required)"));
  const std::vector<std::string> reply = {
      "1.0", request_id, allowed ? "200" : "400", allowed ? "OK" : "client not allowed", allowed ? "client" : "", ""};
  for (std::size_t i = 0; i < reply.size(); ++i)
    socket_.send(zmq::buffer(reply[i]), i + 1 < reply.size() ? zmq::send_flags::sndmore : zmq::send_flags::none);
}

ZmqReplier::ZmqReplier(const std::string& endpoint, const std::optional<CurveKeyPair>& curve,
                       int64_t hard_max_message_bytes, zmq::context_t* context, const std::string& hint,
                       std::vector<std::string> allowed_clients, SecurityLog log) {
  if (!context) {
    own_context_ = std::make_unique<zmq::context_t>(1);
    context = own_context_.get();
  }
  if (!is_loopback_endpoint(endpoint) && !curve)
    throw std::runtime_error("refusing to bind " + endpoint +
                             " without CURVE keys: only loopback addresses may be served unencrypted" + hint);
  if (!allowed_clients.empty() && !curve)
    throw std::runtime_error(endpoint + ": a client allow-list needs CURVE keys (clients are known by their key)");
  if (!log) log = [](const std::string& line) { std::cerr << line << "\n"; };
  if (!allowed_clients.empty()) allow_list_ = std::make_unique<ClientAllowList>(*context, allowed_clients, endpoint, log);
  socket_ = zmq::socket_t(*context, zmq::socket_type::rep);
  socket_.set(zmq::sockopt::linger, 0);
  socket_.set(zmq::sockopt::maxmsgsize, hard_max_message_bytes);
  if (curve) apply_server_curve(socket_, *curve);
  if (allow_list_) allow_list_->guard(socket_);
  try {
    socket_.bind(endpoint);
  } catch (const zmq::error_t& e) {
    throw std::runtime_error("cannot bind " + endpoint + ": " + e.what());
  }
  endpoint_ = socket_.get(zmq::sockopt::last_endpoint);
}

ZmqReplier::~ZmqReplier() { socket_.close(); }

bool ZmqReplier::serve_one(int timeout_ms, const Handler& handler) {
  zmq::pollitem_t item{static_cast<void*>(socket_), 0, ZMQ_POLLIN, 0};
  try {
    zmq::poll(&item, 1, std::chrono::milliseconds(timeout_ms));
  } catch (const zmq::error_t& e) {
    if (e.num() == EINTR) return false;  // a signal: let the caller check its stop flag
    throw;
  }
  if (!(item.revents & ZMQ_POLLIN)) return false;
  zmq::message_t request;
  if (!socket_.recv(request, zmq::recv_flags::none)) return false;
  bool multipart = false;  // drained; the handler answers it with an error
  while (socket_.get(zmq::sockopt::rcvmore)) {
    zmq::message_t extra;
    (void)socket_.recv(extra, zmq::recv_flags::none);
    multipart = true;
  }
  const std::string reply = handler(request.data(), request.size(), multipart);
  socket_.send(zmq::buffer(reply), zmq::send_flags::none);
  return true;
}

Requester::Requester(zmq::context_t& context, std::string endpoint, RequesterOptions options)
    : context_(context), endpoint_(std::move(endpoint)), options_(std::move(options)) {
  if (!options_.server_public_z85.empty()) {
    if (options_.server_public_z85.size() != 40)
      throw std::invalid_argument(endpoint_ + ": server key is not a 40-character Z85 key");
    if (!options_.curve) options_.curve = generate_curve_keypair();
  }
}

std::optional<std::string> Requester::round_trip(const std::string& request, std::string& problem) {
  const auto fail = [&](const std::string& why) -> std::optional<std::string> {
    socket_.reset();  // out of step: never reused
    problem = why;
    return std::nullopt;
  };
  if (!socket_) {
    auto s = std::make_unique<zmq::socket_t>(context_, zmq::socket_type::req);
    s->set(zmq::sockopt::linger, 0);
    s->set(zmq::sockopt::maxmsgsize, options_.max_reply_bytes);
    if (!options_.server_public_z85.empty()) apply_client_curve(*s, options_.server_public_z85, *options_.curve);
    try {
      s->connect(endpoint_);
    } catch (const zmq::error_t& e) {
      return fail(std::string("cannot connect: ") + e.what());
    }
    socket_ = std::move(s);
  }
  if (!socket_->send(zmq::buffer(request), zmq::send_flags::dontwait)) return fail("not connected");

  using Clock = std::chrono::steady_clock;
  const auto deadline = Clock::now() + std::chrono::milliseconds(options_.timeout_ms);
  zmq::message_t message;
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
    if (left.count() <= 0) return fail("no reply within " + std::to_string(options_.timeout_ms) + " ms");
    zmq::pollitem_t item{static_cast<void*>(*socket_), 0, ZMQ_POLLIN, 0};
    try {
      zmq::poll(&item, 1, left);
    } catch (const zmq::error_t& e) {
      if (e.num() == EINTR) continue;  // a signal: poll again until the deadline
      return fail(std::string("poll failed: ") + e.what());
    }
    if ((item.revents & ZMQ_POLLIN) && socket_->recv(message, zmq::recv_flags::dontwait)) break;
  }
  return std::string(static_cast<const char*>(message.data()), message.size());
}

}  // namespace mint::zmqlink
