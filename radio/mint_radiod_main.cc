// mint-radiod: a robot's real wireless interface under its ns-2 node
// (hybrid experiments). Runs beside mint-noded on the robot's computer.
#include <atomic>
#include <csignal>
#include <iostream>
#include <stdexcept>
#include <string>

#include "mint/cli_args.hpp"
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
                        namespaces); a non-loopback address requires --curve-keys
  --port N              UDP port on the air (default 5600; the same on every robot)
  --retries N           attempts of a unicast frame before it is reported
                        undelivered (default 7, 802.11's short retry limit)
  --ack-timeout-ms MS   wait per attempt (default 5)
  --clock-offset-s S    add S to this daemon's clock (tests of the clock correction)
  --curve-keys DIR      serve with CURVE: DIR/radiod.public, DIR/radiod.secret
  --gen-curve-keys DIR  write a new key pair there, then exit
  --help                this text
)";

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop.store(true); }

}  // namespace

int main(int argc, char** argv) {
  using namespace mint;
  try {
    radio::RadioServiceConfig config;
    std::string bind = "tcp://127.0.0.1:5590", keys_dir, gen_dir;
    cli::FlagReader args(argc, argv);
    while (args.next()) {
      if (args.take("--interface", config.interface) || args.take("--bind", bind) ||
          args.take("--curve-keys", keys_dir) || args.take("--gen-curve-keys", gen_dir))
        continue;
      if (args.help()) {
        std::cout << kUsage;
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
    if (!gen_dir.empty()) {
      const auto pair = zmqlink::generate_curve_keypair();
      zmqlink::write_curve_key(gen_dir + "/radiod.public", pair.public_z85);
      zmqlink::write_curve_key(gen_dir + "/radiod.secret", pair.secret_z85);
      std::cout << gen_dir << "/radiod.public\n";
      return 0;
    }
    if (config.interface.empty()) throw cli::UsageError("--interface IF is required");
    if (!(config.ack_timeout_s > 0)) throw cli::UsageError("--ack-timeout-ms must be positive");
    std::optional<zmqlink::CurveKeyPair> curve;
    if (!keys_dir.empty())
      curve = zmqlink::CurveKeyPair{zmqlink::read_curve_key(keys_dir + "/radiod.public"),
                                    zmqlink::read_curve_key(keys_dir + "/radiod.secret")};
    radio::RadioService service(config, bind, curve);
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    std::cout << service.endpoint() << std::endl;
    service.run(g_stop);
    const auto& c = service.counters();
    std::cerr << "mint-radiod: " << config.interface << ": sent " << c.sent() << ", received " << c.received()
              << ", acknowledged " << c.acked() << ", undelivered " << c.failed() << ", dropped "
              << c.dropped_other_experiment() << " of other experiments and " << c.dropped_malformed()
              << " malformed\n";
    return 0;
  } catch (const cli::UsageError& e) {
    std::cerr << "mint-radiod: " << e.what() << "\n" << kUsage;
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "mint-radiod: " << e.what() << "\n";
    return 1;
  }
}
