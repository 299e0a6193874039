#pragma once
// What mint-agent, mint-camera-server and mint-noded share: the CURVE flags
// (one set for all three), key generation, stop signals and the serve loop.
//
//   daemon::CurveFlags curve;
//   while (args.next()) { if (curve.take(args)) continue; ... }
//   if (curve.generating()) return daemon::generate_keys(curve, "noded", std::cout);  // or "client"
//   const auto keys = curve.server_keys("noded");      // nullopt without --curve-keys
//   daemon::check_bind(bind, keys, curve.allowed_clients());
//   daemon::StopSignals stop;                          // SIGINT, SIGTERM, SIGHUP
//   daemon::serve_until_stopped(stop, [&](int ms) { replier.serve_one(ms, handler); });
#include <csignal>
#include <functional>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "mint/cli_args.hpp"
#include "mint/zmq_link.hpp"

namespace mint::daemon {

// The flags' usage lines; `key_name` is the daemon's key file name (noded,
// agent, camera-server).
std::string curve_flags_help(const std::string& key_name);

class CurveFlags {
 public:
  // `program` prefixes the deprecation warnings.
  explicit CurveFlags(std::string program) : program_(std::move(program)) {}
  // Takes --curve-keys DIR, --gen-curve-keys DIR, --allow-client-key FILE
  // (repeatable), and the deprecated --curve-public FILE / --curve-secret
  // FILE (a warning on stderr). True when the current flag was one.
  bool take(cli::FlagReader& args);
  // --gen-curve-keys DIR (the daemon's pair) or --gen-client-keys DIR (the
  // agent's client pair, DIR/client.*) was given.
  bool generating() const { return !gen_keys_dir_.empty(); }
  bool generating_client_keys() const { return client_keys_; }
  // DIR/KEY_NAME.public and .secret (the secret refused when others may
  // read it), or the deprecated pair; nullopt when none was given. Throws
  // std::runtime_error naming the file.
  std::optional<zmqlink::CurveKeyPair> server_keys(const std::string& key_name) const;
  // The public keys of the clients to serve (read from their files), plus `extra`.
  std::vector<std::string> allowed_clients(const std::vector<std::string>& extra = {}) const;
  const std::string& gen_keys_dir() const { return gen_keys_dir_; }

 private:
  std::string program_;
  std::string keys_dir_, gen_keys_dir_;
  std::string deprecated_public_, deprecated_secret_;
  std::vector<std::string> allowed_client_files_;
  bool client_keys_ = false;
};

// --gen-curve-keys DIR: makes DIR if needed, writes DIR/KEY_NAME.public (0644) and .secret (0600)
// (--gen-client-keys DIR: DIR/client.*), says so on `out`; returns the exit
// code (0).
int generate_keys(const CurveFlags& flags, const std::string& key_name, std::ostream& out);

// The bind rule, checked before anything slow or physical starts: off
// loopback a daemon needs CURVE keys and an allow-list of clients (else
// anyone holding the server's public key — which is public — is served).
// Throws std::runtime_error saying which flag is missing.
void check_bind(const std::string& endpoint, const std::optional<zmqlink::CurveKeyPair>& keys,
                const std::vector<std::string>& allowed_clients);

// SIGINT, SIGTERM and SIGHUP ask the daemon to stop (the handler only sets
// a flag). One per process.
class StopSignals {
 public:
  StopSignals();
  bool requested() const;
};

// Calls serve_one(timeout_ms) until a stop signal; serve_one returns
// within about timeout_ms.
void serve_until_stopped(const StopSignals& stop, const std::function<void(int timeout_ms)>& serve_one,
                         int timeout_ms = 100);

}  // namespace mint::daemon
