// mint-radiod: a robot's real wireless interface under its ns-2 node
// (hybrid experiments). Runs beside mint-noded on the robot's computer.
#include <iostream>
#include <stdexcept>
#include <string>

#include "mint/cli_args.hpp"
#include "mint/daemon.hpp"
#include "mint/zmq_link.hpp"
#include "radio/radio_service.hpp"

namespace {

const char* kUsage = R"(usage: mint-radiod --interface IF [--bind ENDPOINT] [options]
       mint-radiod --gen-curve-keys DIR

Carries ns-2's frames for one node over the network interface IF: every
frame its ns node's link layer hands to the MAC goes out on IF (UDP
broadcast: the medium is shared), unicast frames wait for the receiver's
acknowledgement and are retried, and every frame IF receives for the node
goes back up to ns with its arrival time. Prints the bound endpoint on
stdout once it serves.

  --interface IF        the radio's interface (wlan0; on the test rig a veth)
  --bind ENDPOINT       where ns reaches this daemon (default
                        tcp://127.0.0.1:5590; ipc://PATH works across network
                        namespaces); a non-loopback address requires
                        --curve-keys and --allow-client-key
  --port N              UDP port on the air (default 5600; the same on every robot)
  --retries N           attempts of a unicast frame before it is reported
                        undelivered (default 7, 802.11's short retry limit)
  --ack-timeout-ms MS   wait per attempt (default 5)
  --clock-offset-s S    add S to this daemon's clock (tests of the clock correction)
  --help                this text
)";

std::string usage() { return kUsage + mint::daemon::curve_flags_help("radiod"); }

}  // namespace

int main(int argc, char** argv) {
  using namespace mint;
  try {
    radio::RadioServiceConfig config;
    std::string bind = "tcp://127.0.0.1:5590";
    daemon::CurveFlags curve_flags{"mint-radiod"};
    cli::FlagReader args(argc, argv);
    while (args.next()) {
      if (args.take("--interface", config.interface) || args.take("--bind", bind) || curve_flags.take(args))
        continue;
      if (args.help()) {
        std::cout << usage();
        return 0;
      }
      if (args.flag() == "--port")
        config.udp_port = static_cast<uint16_t>(args.integer(1, 65535));
      else if (args.flag() == "--retries")
        config.retry_limit = static_cast<int>(args.integer(1, 100));
      else if (args.flag() == "--ack-timeout-ms")
        config.ack_timeout_s = args.number() / 1000.0;
      else if (args.flag() == "--clock-offset-s")
        config.clock_offset_s = args.number();
      else
        throw args.unknown();
    }
    if (curve_flags.generating()) return daemon::generate_keys(curve_flags, "radiod", std::cout);
    if (config.interface.empty()) throw cli::UsageError("--interface IF is required");
    if (!(config.ack_timeout_s > 0)) throw cli::UsageError("--ack-timeout-ms must be positive");
    const std::optional<zmqlink::CurveKeyPair> curve = curve_flags.server_keys("radiod");
    config.allowed_clients = curve_flags.allowed_clients();
    daemon::check_bind(bind, curve, config.allowed_clients);
    const daemon::StopSignals stop;
    radio::RadioService service(config, bind, curve);
    std::cout << service.endpoint() << std::endl;
    if (curve)
      std::cerr << "mint-radiod: serving with CURVE, " << config.allowed_clients.size() << " client key(s) allowed\n";
    daemon::serve_until_stopped(stop, [&](int timeout_ms) { service.serve_once(timeout_ms); });
    const auto& c = service.counters();
    std::cerr << "mint-radiod: " << config.interface << ": sent " << c.sent() << ", received " << c.received()
              << ", acknowledged " << c.acked() << ", undelivered " << c.failed() << ", dropped "
              << c.dropped_other_experiment() << " of other experiments and " << c.dropped_malformed()
              << " malformed\n";
    return 0;
  } catch (const cli::UsageError& e) {
    std::cerr << "mint-radiod: " << e.what() << "\n" << usage();
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "mint-radiod: " << e.what() << "\n";
    return 1;
  }
}
