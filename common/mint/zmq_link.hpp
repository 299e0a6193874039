#pragma once
// What every ZeroMQ link of the project shares (camera server, mint-agent,
// mint-noded): the bind rule and CURVE keys, and the REP loop.
//
// Security: a server binds to loopback (tcp://127.0.0.1:PORT, ipc://,
// inproc://) without keys; any other address requires CURVE keys, and
// clients must then know the server's public key. With an allow-list of
// client public keys a ZAP handler (ZeroMQ's authentication protocol, on
// inproc://zeromq.zap.01 of the server's context) admits only those
// clients: any other gets no reply (its handshake fails) and is logged.
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <zmq.hpp>

#include "mint/curve_keys.hpp"

namespace mint::zmqlink {

// Uses libzmq (zmq_curve_keypair); the file half is mint/curve_keys.hpp.
CurveKeyPair generate_curve_keypair();

// Called with one line per refused client (ZAP) or other security event.
using SecurityLog = std::function<void(const std::string&)>;

// Client side of CURVE: `socket` will only talk to the server holding the
// secret key of `server_public_z85`, authenticating itself with `client`.
void apply_client_curve(zmq::socket_t& socket, const std::string& server_public_z85, const CurveKeyPair& client);

// The allow-list of a CURVE server: a ZAP handler (ZeroMQ's authentication
// protocol, RFC 27) on `context`'s inproc://zeromq.zap.01 that admits the
// clients whose public key is listed and refuses any other (its handshake
// fails: it gets no reply), logging each refusal. One per context; create
// it before the server socket binds and keep it alive as long as that
// socket; call guard() on the socket before bind().
class ClientAllowList {
 public:
  // Throws std::runtime_error when the context already has a ZAP handler.
  // `log` defaults to std::cerr.
  ClientAllowList(zmq::context_t& context, const std::vector<std::string>& allowed_z85, const std::string& endpoint,
                  SecurityLog log = {});
  ~ClientAllowList();
  ClientAllowList(const ClientAllowList&) = delete;
  ClientAllowList& operator=(const ClientAllowList&) = delete;
  // Makes `server` (a CURVE server socket, not yet bound) ask this list.
  void guard(zmq::socket_t& server) const;

 private:
  void run();
  void answer_one();
  zmq::socket_t socket_;
  std::string endpoint_;
  SecurityLog log_;
  std::vector<std::string> allowed_;  // binary, 32 bytes each
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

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
  // `allowed_clients` (Z85 public keys; CURVE only): when not empty, only
  // these clients are served; refusals go to `log` (default std::cerr).
  ZmqReplier(const std::string& endpoint, const std::optional<CurveKeyPair>& curve, int64_t hard_max_message_bytes,
             zmq::context_t* context, const std::string& hint = "", std::vector<std::string> allowed_clients = {},
             SecurityLog log = {});
  ~ZmqReplier();
  // The bound endpoint (with the real port when bound to port 0 / '*').
  const std::string& endpoint() const { return endpoint_; }
  // Answers at most one request, waiting up to timeout_ms for it.
  bool serve_one(int timeout_ms, const Handler& handler);

 private:
  std::unique_ptr<zmq::context_t> own_context_;
  std::unique_ptr<ClientAllowList> allow_list_;  // before socket_: it must outlive the socket's handshakes
  zmq::socket_t socket_;
  std::string endpoint_;
};

// The client end of one REQ/REP link with a wall-clock deadline per round
// trip. A REQ socket that missed its reply is out of step and can never send
// again, so after a miss the socket is dropped and the next round trip
// connects afresh ("lazy pirate").
struct RequesterOptions {
  int timeout_ms = 1000;
  std::string server_public_z85;      // set: the server speaks CURVE
  std::optional<CurveKeyPair> curve;  // client keys (generated when a server key is set)
  int64_t max_reply_bytes = 16 * 1024 * 1024;
};

class Requester {
 public:
  // Throws std::invalid_argument for a server key that is not 40 Z85 characters.
  Requester(zmq::context_t& context, std::string endpoint, RequesterOptions options);
  // Sends `request` and waits for one reply. nullopt, with `problem` saying
  // why ("not connected", "no reply within N ms", ...), when there is none.
  std::optional<std::string> round_trip(const std::string& request, std::string& problem);
  const std::string& endpoint() const { return endpoint_; }
  const RequesterOptions& options() const { return options_; }

 private:
  zmq::context_t& context_;
  std::string endpoint_;
  RequesterOptions options_;
  std::unique_ptr<zmq::socket_t> socket_;
};

}  // namespace mint::zmqlink
