// mint-radiod's CURVE client allow-list: an ns process holding the testbed's
// client key is served, any other gets no reply (and is logged), and a
// radiod off loopback refuses to start without an allow-list.
//
// The radio needs an interface with a broadcast address, so the test makes
// its own: a network namespace of its own (unshare, root only) with a veth
// pair in it — nothing of the host's network is touched. Without root
// it exits 77 (ctest reports it skipped, saying why).
#include <sched.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "radio/radio_link.hpp"
#include "radio/radio_service.hpp"

namespace {

using namespace mint;

int failures = 0;

void expect(bool ok, const std::string& what) {
  std::cout << (ok ? "ok:   " : "FAIL: ") << what << "\n";
  if (!ok) ++failures;
}

// Serves `service` on a thread until destroyed.
class Serving {
 public:
  explicit Serving(radio::RadioService& service)
      : thread_([this, &service] {
          while (!stop_) service.serve_once(20);
        }) {}
  ~Serving() {
    stop_ = true;
    thread_.join();
  }

 private:
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

radio::RadioLinkConfig link_to(const std::string& endpoint, const std::string& server_public,
                               const zmqlink::CurveKeyPair& client) {
  radio::RadioLinkConfig c;
  c.endpoint = endpoint;
  c.server_public_key_z85 = server_public;
  c.client_keys = client;
  c.interface = "mintauth0";
  c.experiment_id = 42;
  c.mac_address = 1;
  c.hello_timeout_s = 0.7;
  return c;
}

}  // namespace

int main() {
  if (geteuid() != 0 || unshare(CLONE_NEWNET) != 0) {
    std::cout << "skipped: a network namespace of the test's own needs root (unshare CLONE_NEWNET)\n";
    return 77;
  }
  // A veth pair (what the hybrid rig uses; some kernels lack the dummy type).
  if (std::system("ip link set lo up && ip link add mintauth0 type veth peer name mintauth1 && "
                  "ip addr add 10.77.9.1/24 brd + dev mintauth0 && ip link set mintauth1 up && "
                  "ip link set mintauth0 up") != 0) {
    std::cout << "skipped: cannot create a veth pair in the test's namespace (ip link add ... type veth)\n";
    return 77;
  }
  const zmqlink::CurveKeyPair server = zmqlink::generate_curve_keypair();
  const zmqlink::CurveKeyPair agent = zmqlink::generate_curve_keypair();
  const zmqlink::CurveKeyPair stranger = zmqlink::generate_curve_keypair();

  std::mutex log_mutex;
  std::vector<std::string> security_log;
  radio::RadioServiceConfig config;
  config.interface = "mintauth0";
  config.udp_port = 5691;
  config.allowed_clients = {agent.public_z85};
  config.security_log = [&](const std::string& line) {
    std::lock_guard<std::mutex> lock(log_mutex);
    security_log.push_back(line);
  };
  radio::RadioService service(config, "tcp://127.0.0.1:*", server);
  Serving serving(service);

  try {
    radio::RadioLink allowed(link_to(service.endpoint(), server.public_z85, agent));
    expect(allowed.retry_limit() == config.retry_limit, "the listed client is served (hello answered)");
  } catch (const std::exception& e) {
    expect(false, std::string("the listed client is served: ") + e.what());
  }

  std::string refusal;
  try {
    radio::RadioLink refused(link_to(service.endpoint(), server.public_z85, stranger));
  } catch (const std::exception& e) {
    refusal = e.what();
  }
  expect(!refusal.empty(), "an unlisted client gets no reply: " + refusal);
  expect(refusal.find("client_keys") != std::string::npos, "the client's error names the testbed's client_keys");
  {
    std::lock_guard<std::mutex> lock(log_mutex);
    bool logged = false;
    for (const auto& line : security_log) logged |= line.find(stranger.public_z85) != std::string::npos;
    expect(logged, "the radiod logs the refused client's key");
  }

  std::string no_list;
  try {
    radio::RadioServiceConfig open = config;
    open.allowed_clients.clear();
    open.udp_port = 5692;
    radio::RadioService off_loopback(open, "tcp://10.77.9.1:*", server);
  } catch (const std::exception& e) {
    no_list = e.what();
  }
  expect(no_list.find("allow-list") != std::string::npos,
         "off loopback without an allow-list the radiod refuses to start: " + no_list);

  std::cout << (failures ? "radio_auth_test: FAILED\n" : "radio_auth_test: ok\n");
  return failures ? 1 : 0;
}
