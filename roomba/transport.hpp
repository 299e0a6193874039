#pragma once
// One byte-link interface above the serial device (libserialport), the
// pseudo-terminal / socket (termios, plain fds) and whatever else carries a
// Roomba's bytes. Every call is non-blocking: timeouts belong to the caller,
// who measures them on its injected mint::Clock. A link that is gone (device
// unplugged, peer closed) throws TransportError from the next read or write.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>

namespace mint::roomba {

class TransportError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Transport {
 public:
  virtual ~Transport() = default;
  // Writes what the OS accepts now; returns the number of bytes taken.
  virtual std::size_t write_some(const std::uint8_t* data, std::size_t n) = 0;
  // Reads what is waiting (at most max bytes); returns 0 when nothing is.
  virtual std::size_t read_some(std::uint8_t* out, std::size_t max) = 0;
  // Bytes waiting to be read now.
  virtual std::size_t available() = 0;
  // Waits (wall clock) at most timeout_s for bytes to read; true if some are
  // waiting. Only for real-time loops and for kernel delivery barriers: in
  // virtual time nothing waits for simulated time this way.
  virtual bool wait_readable(double timeout_s) = 0;
  virtual std::string name() const = 0;
};

// Opens a serial device 8N1 at `baud`, no flow control: a Unix98
// pseudo-terminal (/dev/pts/N, also through a symlink) with termios, which
// libserialport refuses; anything else with libserialport. Throws
// TransportError naming the device and the reason.
std::unique_ptr<Transport> open_serial(const std::string& device, int baud);

// True if `device` is (a link to) a Unix98 pseudo-terminal slave.
bool is_pty_slave(const std::string& device);

}  // namespace mint::roomba
