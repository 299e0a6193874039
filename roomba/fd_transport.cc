#include "roomba/fd_transport.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>

namespace mint::roomba {
namespace {

std::string errno_text(const std::string& what) { return what + ": " + std::strerror(errno); }

speed_t termios_speed(int baud) {
  switch (baud) {
    case 300:
      return B300;
    case 600:
      return B600;
    case 1200:
      return B1200;
    case 2400:
      return B2400;
    case 4800:
      return B4800;
    case 9600:
      return B9600;
    case 19200:
      return B19200;
    case 38400:
      return B38400;
    case 57600:
      return B57600;
    case 115200:
      return B115200;
    default:
      return B0;
  }
}

void make_raw(int fd, speed_t speed, const std::string& name) {
  termios tio{};
  if (tcgetattr(fd, &tio) != 0) throw TransportError(errno_text(name + ": tcgetattr"));
  cfmakeraw(&tio);
  tio.c_cflag &= ~static_cast<tcflag_t>(CSTOPB | PARENB | CRTSCTS | CSIZE);
  tio.c_cflag |= CS8 | CLOCAL | CREAD;
  tio.c_iflag &= ~static_cast<tcflag_t>(IXON | IXOFF | IXANY);
  tio.c_cc[VMIN] = 0;
  tio.c_cc[VTIME] = 0;
  if (speed != B0 && (cfsetispeed(&tio, speed) != 0 || cfsetospeed(&tio, speed) != 0))
    throw TransportError(errno_text(name + ": cfsetspeed"));
  if (tcsetattr(fd, TCSANOW, &tio) != 0) throw TransportError(errno_text(name + ": tcsetattr"));
}

void set_nonblocking(int fd, const std::string& name) {
  const int flags = fcntl(fd, F_GETFL);
  if (flags < 0 || fcntl(fd, F_SETFL, flags | O_NONBLOCK) != 0) throw TransportError(errno_text(name + ": fcntl"));
}

}  // namespace

bool fd_hung_up(int fd) {
  pollfd p{fd, 0, 0};
  if (poll(&p, 1, 0) < 0) return errno != EINTR;
  return (p.revents & (POLLHUP | POLLERR | POLLNVAL)) != 0;
}

bool fd_wait_readable(int fd, double timeout_s) {
  pollfd p{fd, POLLIN, 0};
  const int ms = timeout_s <= 0 ? 0 : static_cast<int>(std::ceil(timeout_s * 1000.0));
  const int r = poll(&p, 1, ms);
  return r > 0 && (p.revents & POLLIN);
}

FdTransport::FdTransport(int fd, std::string name, int hold_fd)
    : fd_(fd), hold_fd_(hold_fd), is_socket_(false), name_(std::move(name)) {
  struct stat st {};
  if (fstat(fd_, &st) != 0) {
    const std::string msg = errno_text(name_ + ": fstat");
    ::close(fd_);
    if (hold_fd_ >= 0) ::close(hold_fd_);
    throw TransportError(msg);
  }
  is_socket_ = S_ISSOCK(st.st_mode);
  set_nonblocking(fd_, name_);
}

FdTransport::~FdTransport() {
  ::close(fd_);
  if (hold_fd_ >= 0) ::close(hold_fd_);
}

std::unique_ptr<FdTransport> FdTransport::open_tty(const std::string& path, int baud) {
  const speed_t speed = termios_speed(baud);
  if (speed == B0) throw TransportError(path + ": baud rate " + std::to_string(baud) + " is not supported by termios");
  const int fd = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) throw TransportError(errno_text("cannot open " + path));
  if (!isatty(fd)) {
    ::close(fd);
    throw TransportError(path + " is not a terminal");
  }
  try {
    make_raw(fd, speed, path);
  } catch (...) {
    ::close(fd);
    throw;
  }
  tcflush(fd, TCIOFLUSH);  // stale bytes from a previous client are not ours
  return std::make_unique<FdTransport>(fd, path);
}

std::unique_ptr<FdTransport> FdTransport::open_pty_master(std::string& slave_path) {
  const int master = posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC);
  if (master < 0) throw TransportError(errno_text("posix_openpt"));
  if (grantpt(master) != 0 || unlockpt(master) != 0) {
    const std::string msg = errno_text("grantpt/unlockpt");
    ::close(master);
    throw TransportError(msg);
  }
  char buf[128];
  if (ptsname_r(master, buf, sizeof buf) != 0) {
    const std::string msg = errno_text("ptsname_r");
    ::close(master);
    throw TransportError(msg);
  }
  slave_path = buf;
  const int hold = ::open(buf, O_RDWR | O_NOCTTY | O_CLOEXEC);
  if (hold < 0) {
    const std::string msg = errno_text("cannot open " + slave_path);
    ::close(master);
    throw TransportError(msg);
  }
  try {
    make_raw(hold, B0, slave_path);
  } catch (...) {
    ::close(master);
    ::close(hold);
    throw;
  }
  return std::make_unique<FdTransport>(master, "pty master of " + slave_path, hold);
}

std::pair<std::unique_ptr<FdTransport>, std::unique_ptr<FdTransport>> FdTransport::socket_pair(
    const std::string& name) {
  int fds[2];
  if (socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, fds) != 0) throw TransportError(errno_text("socketpair"));
  auto a = std::make_unique<FdTransport>(fds[0], name + " (robot side)");
  auto b = std::make_unique<FdTransport>(fds[1], name + " (controller side)");
  return {std::move(a), std::move(b)};
}

std::size_t FdTransport::write_some(const std::uint8_t* data, std::size_t n) {
  if (n == 0) return 0;
  const ssize_t r = is_socket_ ? ::send(fd_, data, n, MSG_NOSIGNAL | MSG_DONTWAIT) : ::write(fd_, data, n);
  if (r >= 0) return static_cast<std::size_t>(r);
  if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) return 0;
  throw TransportError(errno_text(name_ + ": write"));
}

std::size_t FdTransport::read_some(std::uint8_t* out, std::size_t max) {
  if (max == 0) return 0;
  const ssize_t r = ::read(fd_, out, max);
  if (r > 0) return static_cast<std::size_t>(r);
  if (r == 0) {
    // End of file on a socket; on a tty in non-canonical mode with VMIN = 0 a
    // plain "nothing waiting", unless the other side hung up.
    if (is_socket_) throw TransportError(name_ + ": link closed by the other side");
    if (fd_hung_up(fd_)) throw TransportError(name_ + ": link hung up");
    return 0;
  }
  if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) {
    if (fd_hung_up(fd_)) throw TransportError(name_ + ": link hung up");
    return 0;
  }
  throw TransportError(errno_text(name_ + ": read"));
}

std::size_t FdTransport::available() {
  int n = 0;
  if (ioctl(fd_, FIONREAD, &n) != 0 || n < 0) return 0;
  return static_cast<std::size_t>(n);
}

bool FdTransport::wait_readable(double timeout_s) { return fd_wait_readable(fd_, timeout_s); }

}  // namespace mint::roomba
