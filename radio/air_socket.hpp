#pragma once
// The radio daemon's side of the air: a UDP socket on one network interface
// (SO_BINDTODEVICE), sending every datagram to the interface's broadcast
// address, as a shared medium. Needs CAP_NET_RAW (root) for the binding.
#include <cstdint>
#include <optional>
#include <string>

#include <netinet/in.h>

namespace mint::radio {

class AirSocket {
 public:
  // Throws std::runtime_error naming the interface when it does not exist,
  // has no IPv4 broadcast address, or cannot be bound.
  AirSocket(const std::string& interface, uint16_t port);
  ~AirSocket();
  AirSocket(const AirSocket&) = delete;
  AirSocket& operator=(const AirSocket&) = delete;

  int fd() const { return fd_; }
  const std::string& interface() const { return interface_; }
  // False when the kernel refused the datagram (interface down...).
  bool broadcast(const std::string& datagram);
  // One waiting datagram, or nullopt (never blocks).
  std::optional<std::string> receive();

 private:
  std::string interface_;
  int fd_ = -1;
  sockaddr_in broadcast_{};
};

// True when a network interface of that name exists here.
bool interface_exists(const std::string& interface);

}  // namespace mint::radio
