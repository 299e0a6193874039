#include "radio/air_socket.hpp"

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include <arpa/inet.h>
#include <ifaddrs.h>
#include <net/if.h>
#include <sys/socket.h>
#include <unistd.h>

namespace mint::radio {
namespace {

std::runtime_error failure(const std::string& interface, const std::string& what) {
  return std::runtime_error("radio interface " + interface + ": " + what);
}

sockaddr_in broadcast_address_of(const std::string& interface, uint16_t port) {
  ifaddrs* list = nullptr;
  if (getifaddrs(&list) != 0) throw failure(interface, std::string("getifaddrs: ") + std::strerror(errno));
  std::optional<sockaddr_in> found;
  for (ifaddrs* a = list; a; a = a->ifa_next) {
    if (!a->ifa_name || interface != a->ifa_name || !a->ifa_addr || a->ifa_addr->sa_family != AF_INET) continue;
    if (!(a->ifa_flags & IFF_BROADCAST) || !a->ifa_broadaddr) continue;
    sockaddr_in b;
    std::memcpy(&b, a->ifa_broadaddr, sizeof b);
    found = b;
    break;
  }
  freeifaddrs(list);
  if (!found)
    throw failure(interface, "has no IPv4 broadcast address (give it an address, e.g. ip addr add 10.77.0.1/24 dev " +
                                 interface + ")");
  found->sin_port = htons(port);
  return *found;
}

}  // namespace

bool interface_exists(const std::string& interface) { return if_nametoindex(interface.c_str()) != 0; }

AirSocket::AirSocket(const std::string& interface, uint16_t port) : interface_(interface) {
  if (!interface_exists(interface)) throw failure(interface, "no such network interface");
  broadcast_ = broadcast_address_of(interface, port);
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw failure(interface, std::string("socket: ") + std::strerror(errno));
  const int one = 1;
  auto fail_close = [&](const std::string& what) {
    const std::string text = what + ": " + std::strerror(errno);
    ::close(fd_);
    fd_ = -1;
    return failure(interface, text);
  };
  if (setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one) != 0) throw fail_close("SO_REUSEADDR");
  if (setsockopt(fd_, SOL_SOCKET, SO_BROADCAST, &one, sizeof one) != 0) throw fail_close("SO_BROADCAST");
  if (setsockopt(fd_, SOL_SOCKET, SO_BINDTODEVICE, interface.c_str(), static_cast<socklen_t>(interface.size())) != 0)
    throw fail_close("SO_BINDTODEVICE (needs root)");
  sockaddr_in any{};
  any.sin_family = AF_INET;
  any.sin_addr.s_addr = htonl(INADDR_ANY);
  any.sin_port = htons(port);
  if (::bind(fd_, reinterpret_cast<sockaddr*>(&any), sizeof any) != 0)
    throw fail_close("bind UDP port " + std::to_string(port));
}

AirSocket::~AirSocket() {
  if (fd_ >= 0) ::close(fd_);
}

bool AirSocket::broadcast(const std::string& datagram) {
  const ssize_t n = ::sendto(fd_, datagram.data(), datagram.size(), 0, reinterpret_cast<const sockaddr*>(&broadcast_),
                             sizeof broadcast_);
  return n == static_cast<ssize_t>(datagram.size());
}

std::optional<std::string> AirSocket::receive() {
  char buffer[65536];
  const ssize_t n = ::recv(fd_, buffer, sizeof buffer, 0);
  if (n < 0) return std::nullopt;
  return std::string(buffer, static_cast<size_t>(n));
}

}  // namespace mint::radio
