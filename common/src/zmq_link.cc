#include "mint/zmq_link.hpp"

#include <cerrno>
#include <chrono>
#include <fstream>
#include <regex>
#include <stdexcept>

namespace mint::zmqlink {
namespace {

void apply_server_curve(zmq::socket_t& s, const CurveKeyPair& keys) {
  s.set(zmq::sockopt::curve_server, 1);
  s.set(zmq::sockopt::curve_secretkey, keys.secret_z85);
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

std::string read_curve_key(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw std::runtime_error(path + ": cannot read CURVE key file");
  std::string key;
  std::getline(f, key);
  while (!key.empty() && (key.back() == '\r' || key.back() == ' ')) key.pop_back();
  if (key.size() != 40) throw std::runtime_error(path + ": expected a 40-character Z85 CURVE key on the first line");
  return key;
}

bool is_loopback_endpoint(const std::string& endpoint) {
  if (endpoint.rfind("ipc://", 0) == 0 || endpoint.rfind("inproc://", 0) == 0) return true;
  static const std::regex loopback(R"(^tcp://(127\.\d{1,3}\.\d{1,3}\.\d{1,3}|localhost|\[::1\]):(\d+|\*)$)");
  return std::regex_match(endpoint, loopback);
}

ZmqReplier::ZmqReplier(const std::string& endpoint, const std::optional<CurveKeyPair>& curve,
                       int64_t hard_max_message_bytes, zmq::context_t* context, const std::string& hint) {
  if (!context) {
    own_context_ = std::make_unique<zmq::context_t>(1);
    context = own_context_.get();
  }
  if (!is_loopback_endpoint(endpoint) && !curve)
    throw std::runtime_error("refusing to bind " + endpoint +
                             " without CURVE keys: only loopback addresses may be served unencrypted" + hint);
  socket_ = zmq::socket_t(*context, zmq::socket_type::rep);
  socket_.set(zmq::sockopt::linger, 0);
  socket_.set(zmq::sockopt::maxmsgsize, hard_max_message_bytes);
  if (curve) apply_server_curve(socket_, *curve);
  try {
    socket_.bind(endpoint);
  } catch (const zmq::error_t& e) {
    throw std::runtime_error("cannot bind " + endpoint + ": " + e.what());
  }
  endpoint_ = socket_.get(zmq::sockopt::last_endpoint);
}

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

void write_curve_key(const std::string& path, const std::string& key_z85) {
  std::ofstream f(path);
  if (!(f << key_z85 << "\n")) throw std::runtime_error(path + ": cannot write");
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
