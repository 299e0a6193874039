#include "mint/daemon.hpp"

#include <filesystem>
#include <iostream>
#include <stdexcept>

namespace mint::daemon {
namespace {

volatile std::sig_atomic_t g_stop_signal = 0;  // set by the signal handler only
extern "C" void on_stop_signal(int) { g_stop_signal = 1; }

}  // namespace

std::string curve_flags_help(const std::string& key_name) {
  return "  --curve-keys DIR      serve with CURVE: DIR/" + key_name + ".public, DIR/" + key_name +
         ".secret\n"
         "                        (Z85, first line; the secret must be mode 0600)\n"
         "  --gen-curve-keys DIR  write a new key pair to DIR/" +
         key_name + ".public and DIR/" + key_name +
         ".secret\n"
         "                        (0600), then exit\n"
         "  --gen-client-keys DIR  write the agent's client identity, DIR/client.public\n"
         "                        and DIR/client.secret (testbed file: client_keys: DIR)\n"
         "  --allow-client-key FILE  serve only clients with this CURVE public key\n"
         "                        (repeatable; required off loopback): e.g. the\n"
         "                        agent's client.public (testbed file: client_keys)\n";
}

bool CurveFlags::take(cli::FlagReader& args) {
  if (args.take("--curve-keys", keys_dir_) || args.take("--gen-curve-keys", gen_keys_dir_)) return true;
  if (args.take("--gen-client-keys", gen_keys_dir_)) {
    client_keys_ = true;
    return true;
  }
  if (args.flag() == "--allow-client-key") {
    allowed_client_files_.push_back(args.value());
    return true;
  }
  if (args.take("--curve-public", deprecated_public_) || args.take("--curve-secret", deprecated_secret_)) {
    std::cerr << program_ << ": warning: " << args.flag() << " is deprecated; use --curve-keys DIR\n";
    return true;
  }
  return false;
}

std::optional<zmqlink::CurveKeyPair> CurveFlags::server_keys(const std::string& key_name) const {
  if (!keys_dir_.empty() && (!deprecated_public_.empty() || !deprecated_secret_.empty()))
    throw cli::UsageError("--curve-keys and the deprecated --curve-public/--curve-secret exclude each other");
  if (deprecated_public_.empty() != deprecated_secret_.empty())
    throw cli::UsageError("--curve-public and --curve-secret go together");
  if (!deprecated_public_.empty())
    return zmqlink::CurveKeyPair{zmqlink::read_curve_key(deprecated_public_),
                                 zmqlink::read_secret_curve_key(deprecated_secret_)};
  if (keys_dir_.empty()) return std::nullopt;
  return zmqlink::read_curve_keypair(keys_dir_, key_name);
}

std::vector<std::string> CurveFlags::allowed_clients(const std::vector<std::string>& extra) const {
  std::vector<std::string> keys = extra;
  for (const std::string& file : allowed_client_files_) keys.push_back(zmqlink::read_curve_key(file));
  return keys;
}

int generate_keys(const CurveFlags& flags, const std::string& daemon_key_name, std::ostream& out) {
  const std::string& dir = flags.gen_keys_dir();
  const std::string key_name = flags.generating_client_keys() ? "client" : daemon_key_name;
  std::error_code error;  // a new DIR is made; writing the files then names what went wrong
  std::filesystem::create_directories(dir, error);
  zmqlink::write_curve_keypair(dir, key_name, zmqlink::generate_curve_keypair());
  out << "wrote " << dir << "/" << key_name << ".public and " << dir << "/" << key_name << ".secret (mode 0600)\n";
  return 0;
}

void check_bind(const std::string& endpoint, const std::optional<zmqlink::CurveKeyPair>& keys,
                const std::vector<std::string>& allowed_clients) {
  if (zmqlink::is_loopback_endpoint(endpoint)) {
    if (!allowed_clients.empty() && !keys)
      throw std::runtime_error("--allow-client-key needs --curve-keys DIR (clients are known by their CURVE key)");
    return;
  }
  if (!keys)
    throw std::runtime_error("refusing to bind " + endpoint +
                             " without CURVE keys: only loopback addresses may be served unencrypted "
                             "(give --curve-keys DIR; make keys with --gen-curve-keys DIR)");
  if (allowed_clients.empty())
    throw std::runtime_error("refusing to bind " + endpoint +
                             " without an allow-list: anyone holding this server's public key would be served "
                             "(give --allow-client-key FILE with the agent's client.public)");
}

StopSignals::StopSignals() {
  std::signal(SIGINT, on_stop_signal);
  std::signal(SIGTERM, on_stop_signal);
  std::signal(SIGHUP, on_stop_signal);
}

bool StopSignals::requested() const { return g_stop_signal != 0; }

void serve_until_stopped(const StopSignals& stop, const std::function<void(int)>& serve_one, int timeout_ms) {
  while (!stop.requested()) serve_one(timeout_ms);
}

}  // namespace mint::daemon
