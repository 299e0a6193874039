#include "mint/curve_keys.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <regex>
#include <sstream>
#include <stdexcept>

namespace mint::zmqlink {
namespace {

std::string octal_mode(unsigned mode) {
  std::ostringstream o;
  o << "0" << std::oct << (mode & 0777);
  return o.str();
}

}  // namespace

std::string read_curve_key(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw std::runtime_error(path + ": cannot read CURVE key file");
  std::string key;
  std::getline(f, key);
  while (!key.empty() && (key.back() == '\r' || key.back() == ' ')) key.pop_back();
  if (key.size() != 40) throw std::runtime_error(path + ": expected a 40-character Z85 CURVE key on the first line");
  return key;
}

std::string read_secret_curve_key(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0)
    throw std::runtime_error(path + ": cannot read CURVE secret key file: " + std::strerror(errno));
  if (st.st_mode & 077)
    throw std::runtime_error(path + ": CURVE secret key file has mode " + octal_mode(st.st_mode) +
                             ", readable or writable by others; refusing it (chmod 600 " + path + ")");
  return read_curve_key(path);
}

CurveKeyPair read_curve_keypair(const std::string& dir, const std::string& name) {
  return {read_curve_key(dir + "/" + name + ".public"), read_secret_curve_key(dir + "/" + name + ".secret")};
}

void write_curve_keypair(const std::string& dir, const std::string& name, const CurveKeyPair& keys) {
  write_curve_key(dir + "/" + name + ".public", keys.public_z85, 0644);
  write_curve_key(dir + "/" + name + ".secret", keys.secret_z85, 0600);
}

bool is_loopback_endpoint(const std::string& endpoint) {
  if (endpoint.rfind("ipc://", 0) == 0 || endpoint.rfind("inproc://", 0) == 0) return true;
  static const std::regex loopback(R"(^tcp://(127\.\d{1,3}\.\d{1,3}\.\d{1,3}|localhost|\[::1\]):(\d+|\*)$)");
  return std::regex_match(endpoint, loopback);
}

void write_curve_key(const std::string& path, const std::string& key_z85, unsigned mode) {
  // Created with its final mode (umask may only narrow it), then forced to
  // it: an existing file keeps no wider mode.
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, static_cast<mode_t>(mode));
  if (fd < 0) throw std::runtime_error(path + ": cannot write: " + std::strerror(errno));
  const std::string text = key_z85 + "\n";
  const bool ok = ::fchmod(fd, static_cast<mode_t>(mode)) == 0 &&
                  ::write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size());
  const int saved = errno;
  if (::close(fd) != 0 || !ok) throw std::runtime_error(path + ": cannot write: " + std::strerror(ok ? errno : saved));
}

}  // namespace mint::zmqlink
