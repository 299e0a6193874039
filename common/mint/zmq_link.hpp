#pragma once
// What every ZeroMQ link of the project shares (camera server, mint-agent,
// mint-noded): the bind rule and CURVE keys, and the REP loop.
//
// Security: a server binds to loopback (tcp://127.0.0.1:PORT, ipc://,
// inproc://) without keys; any other address requires CURVE keys, and
// clients must then know the server's public key.
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include <zmq.hpp>

namespace mint::zmqlink {

struct CurveKeyPair {
  std::string public_z85;  // 40 characters
  std::string secret_z85;
};
CurveKeyPair generate_curve_keypair();
// Reads a key file: its first line, a 40-character Z85 key. Throws
// std::runtime_error naming the file.
std::string read_curve_key(const std::string& path);

// True for tcp://127.x.x.x:*, tcp://localhost:*, tcp://[::1]:*, ipc:// and inproc://.
bool is_loopback_endpoint(const std::string& endpoint);

// Client side of CURVE: `socket` will only talk to the server holding the
// secret key of `server_public_z85`, authenticating itself with `client`.
void apply_client_curve(zmq::socket_t& socket, const std::string& server_public_z85, const CurveKeyPair& client);

// A REP socket bound under the rule above that answers one request at a
// time through a handler. A multipart message reaches the handler with
// multipart = true (it is never a valid request; the handler says so in
// its own reply format).
class ZmqReplier {
 public:
  using Handler = std::function<std::string(const void* data, size_t size, bool multipart)>;
  // Binds. Throws std::runtime_error for a non-loopback endpoint without
  // CURVE keys (`hint` is appended: how to give keys), or when the bind
  // fails (naming the endpoint). Messages over hard_max_message_bytes make
  // ZeroMQ drop the connection (the services reply OVERSIZED below it).
  ZmqReplier(const std::string& endpoint, const std::optional<CurveKeyPair>& curve, int64_t hard_max_message_bytes,
             zmq::context_t* context, const std::string& hint = "");
  // The bound endpoint (with the real port when bound to port 0 / '*').
  const std::string& endpoint() const { return endpoint_; }
  // Answers at most one request, waiting up to timeout_ms for it.
  bool serve_one(int timeout_ms, const Handler& handler);

 private:
  std::unique_ptr<zmq::context_t> own_context_;
  zmq::socket_t socket_;
  std::string endpoint_;
};

}  // namespace mint::zmqlink
