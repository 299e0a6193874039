#include "roomba/serial_transport.hpp"

#include <libserialport.h>
#include <sys/stat.h>

#include <climits>
#include <cstdlib>

#include "roomba/fd_transport.hpp"

namespace mint::roomba {
namespace {

std::string sp_reason() {
  char* msg = sp_last_error_message();
  std::string text = msg ? msg : "unknown error";
  sp_free_error_message(msg);
  return text;
}

void check(sp_return r, const std::string& what) {
  if (r < 0)
    throw TransportError(what + ": " + (r == SP_ERR_FAIL ? sp_reason() : "libserialport error " + std::to_string(r)));
}

}  // namespace

SerialTransport::SerialTransport(const std::string& device, int baud) : device_(device) {
  check(sp_get_port_by_name(device.c_str(), &port_), "no serial port " + device);
  try {
    check(sp_open(port_, SP_MODE_READ_WRITE), "cannot open " + device);
    check(sp_set_baudrate(port_, baud), device + ": baud " + std::to_string(baud));
    check(sp_set_bits(port_, 8), device + ": 8 data bits");
    check(sp_set_parity(port_, SP_PARITY_NONE), device + ": no parity");
    check(sp_set_stopbits(port_, 1), device + ": 1 stop bit");
    check(sp_set_flowcontrol(port_, SP_FLOWCONTROL_NONE), device + ": no flow control");
    sp_flush(port_, SP_BUF_BOTH);
  } catch (...) {
    sp_close(port_);
    sp_free_port(port_);
    throw;
  }
}

SerialTransport::~SerialTransport() {
  sp_close(port_);
  sp_free_port(port_);
}

void SerialTransport::check_alive() {
  int fd = -1;
  if (sp_get_port_handle(port_, &fd) == SP_OK && fd >= 0 && fd_hung_up(fd))
    throw TransportError(device_ + ": device hung up (unplugged?)");
  struct stat st {};
  if (stat(device_.c_str(), &st) != 0) throw TransportError(device_ + ": device disappeared (unplugged?)");
}

std::size_t SerialTransport::write_some(const std::uint8_t* data, std::size_t n) {
  if (n == 0) return 0;
  const sp_return r = sp_nonblocking_write(port_, data, n);
  if (r < 0) {
    check_alive();
    check(r, device_ + ": write");
  }
  return static_cast<std::size_t>(r);
}

std::size_t SerialTransport::read_some(std::uint8_t* out, std::size_t max) {
  if (max == 0) return 0;
  const sp_return r = sp_nonblocking_read(port_, out, max);
  if (r < 0) {
    check_alive();
    check(r, device_ + ": read");
  }
  if (r == 0) check_alive();
  return static_cast<std::size_t>(r);
}

std::size_t SerialTransport::available() {
  const sp_return r = sp_input_waiting(port_);
  return r > 0 ? static_cast<std::size_t>(r) : 0;
}

bool SerialTransport::wait_readable(double timeout_s) {
  int fd = -1;
  if (sp_get_port_handle(port_, &fd) != SP_OK) return false;
  return fd_wait_readable(fd, timeout_s);
}

bool is_pty_slave(const std::string& device) {
  char resolved[PATH_MAX];
  if (!realpath(device.c_str(), resolved)) return false;
  return std::string(resolved).rfind("/dev/pts/", 0) == 0;
}

std::unique_ptr<Transport> open_serial(const std::string& device, int baud) {
  if (is_pty_slave(device)) return FdTransport::open_tty(device, baud);
  return std::make_unique<SerialTransport>(device, baud);
}

}  // namespace mint::roomba
