#pragma once
// CURVE key files and the loopback rule, without libzmq: the testbed file's
// loader (common/testbed/) reads the keys it names and checks which
// endpoints need them, and must not link ZeroMQ to do so.
#include <string>

namespace mint::zmqlink {

struct CurveKeyPair {
  std::string public_z85;  // 40 characters
  std::string secret_z85;
};
// Reads a key file: its first line, a 40-character Z85 key. Throws
// std::runtime_error naming the file.
std::string read_curve_key(const std::string& path);
// Reads a secret key file; refuses (std::runtime_error naming the file and
// its mode) one that the group or others may read or write.
std::string read_secret_curve_key(const std::string& path);
// Both halves: DIR/NAME.public and DIR/NAME.secret.
CurveKeyPair read_curve_keypair(const std::string& dir, const std::string& name);
// Writes DIR/NAME.public (0644) and DIR/NAME.secret (0600, created so:
// never readable by others, not even for a moment).
void write_curve_keypair(const std::string& dir, const std::string& name, const CurveKeyPair& keys);

// Writes a key file (the key and a newline) with mode `mode`; throws
// std::runtime_error naming the file.
void write_curve_key(const std::string& path, const std::string& key_z85, unsigned mode = 0644);

// True for tcp://127.x.x.x:*, tcp://localhost:*, tcp://[::1]:*, ipc:// and inproc://.
bool is_loopback_endpoint(const std::string& endpoint);

}  // namespace mint::zmqlink
