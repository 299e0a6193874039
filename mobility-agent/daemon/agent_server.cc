#include "mobility-agent/daemon/agent_server.hpp"

#include <cerrno>
#include <chrono>
#include <stdexcept>

namespace mint::agent {

AgentServer::AgentServer(AgentService& service, AgentServerOptions options, zmq::context_t* context)
    : service_(service) {
  if (!context) {
    own_context_ = std::make_unique<zmq::context_t>(1);
    context = own_context_.get();
  }
  if (!camsrv::is_loopback_endpoint(options.endpoint) && !options.curve)
    throw std::runtime_error("refusing to bind " + options.endpoint +
                             " without CURVE keys: only loopback addresses may be served unencrypted "
                             "(give --curve-keys DIR)");
  socket_ = zmq::socket_t(*context, zmq::socket_type::rep);
  socket_.set(zmq::sockopt::linger, 0);
  socket_.set(zmq::sockopt::maxmsgsize, options.hard_max_message_bytes);
  if (options.curve) {
    socket_.set(zmq::sockopt::curve_server, 1);
    socket_.set(zmq::sockopt::curve_secretkey, options.curve->secret_z85);
  }
  try {
    socket_.bind(options.endpoint);
  } catch (const zmq::error_t& e) {
    throw std::runtime_error("cannot bind " + options.endpoint + ": " + e.what());
  }
  endpoint_ = socket_.get(zmq::sockopt::last_endpoint);
}

bool AgentServer::serve_one(int timeout_ms) {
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
  bool multipart = false;
  while (socket_.get(zmq::sockopt::rcvmore)) {
    zmq::message_t extra;
    (void)socket_.recv(extra, zmq::recv_flags::none);
    multipart = true;
  }
  const std::string reply =
      multipart ? service_.reject(mint::v1::Error::MALFORMED, "multipart message: expected one AgentRequest frame")
                : service_.handle(request.data(), request.size());
  socket_.send(zmq::buffer(reply), zmq::send_flags::none);
  return true;
}

void AgentServer::serve(const std::atomic<bool>& stop) {
  while (!stop.load()) serve_one(100);
}

}  // namespace mint::agent
