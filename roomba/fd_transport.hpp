#pragma once
// Transports over a POSIX file descriptor: a tty configured with termios
// (pseudo-terminals), a pty master, or one end of a socketpair.
#include <memory>
#include <string>
#include <utility>

#include "roomba/transport.hpp"

namespace mint::roomba {

class FdTransport final : public Transport {
 public:
  // Adopts `fd` (set non-blocking here); `hold_fd` (or -1) is an extra
  // descriptor kept open for the transport's lifetime (see open_pty_master).
  FdTransport(int fd, std::string name, int hold_fd = -1);
  ~FdTransport() override;
  FdTransport(const FdTransport&) = delete;
  FdTransport& operator=(const FdTransport&) = delete;

  // Opens a tty raw 8N1 at `baud` without flow control.
  static std::unique_ptr<FdTransport> open_tty(const std::string& path, int baud);

  // Creates a pseudo-terminal and returns its master side; `slave_path`
  // receives the slave's path. The slave is put in raw mode (no echo, no
  // line discipline) and one slave descriptor is held open, so the master
  // neither sees a hang-up before a client connects nor between clients.
  static std::unique_ptr<FdTransport> open_pty_master(std::string& slave_path);

  // A connected pair of local stream sockets: bytes written on one end are
  // readable on the other as soon as write_some returns.
  static std::pair<std::unique_ptr<FdTransport>, std::unique_ptr<FdTransport>> socket_pair(const std::string& name);

  std::size_t write_some(const std::uint8_t* data, std::size_t n) override;
  std::size_t read_some(std::uint8_t* out, std::size_t max) override;
  std::size_t available() override;
  bool wait_readable(double timeout_s) override;
  std::string name() const override { return name_; }

 private:
  int fd_;
  int hold_fd_;
  bool is_socket_;
  std::string name_;
};

}  // namespace mint::roomba

namespace mint::roomba {
// poll(2) helpers shared by the fd-based transports.
// True if the descriptor reports hang-up, error or invalid (link gone).
bool fd_hung_up(int fd);
// Waits up to timeout_s (wall clock) for the descriptor to become readable.
bool fd_wait_readable(int fd, double timeout_s);
}  // namespace mint::roomba
