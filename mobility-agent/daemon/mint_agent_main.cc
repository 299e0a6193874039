// mint-agent: serves one MobilityAgent (the testbed file's embedded agent)
// over ZeroMQ REQ/REP + protobuf, for ns2-mint on this or another machine.
#include <csignal>
#include <fstream>
#include <iostream>
#include <stdexcept>
#include <string>

#include "mint/cli_args.hpp"
#include "mobility-agent/agent_factory.hpp"
#include "mobility-agent/daemon/agent_protocol.hpp"
#include "mobility-agent/daemon/agent_server.hpp"

namespace {

const char* kUsage = R"(usage: mint-agent --testbed FILE [--bind ENDPOINT] [--curve-keys DIR] [--wall-clock]
       mint-agent --gen-curve-keys DIR

Serves the testbed's mobility agent (the embedded virtual testbed, or the
kinematic model for pose_source: ground-truth) over ZeroMQ REQ/REP with
mint.v1.AgentRequest/AgentReply messages. The client owns simulation time.

  --testbed FILE        testbed file (YAML); its `agent:` line is ignored here
  --bind ENDPOINT       default tcp://127.0.0.1:5570; a non-loopback address
                        requires --curve-keys
  --curve-keys DIR      serve with CURVE: DIR/agent.public and DIR/agent.secret
                        (Z85, first line); clients need agent.public
  --gen-curve-keys DIR  write a new key pair to DIR/agent.public and
                        DIR/agent.secret, then exit
  --wall-clock          for clients in real time (ns-2's RealTime scheduler,
                        which then paces the steps): real robots (mint-noded
                        on a serial port) and real cameras may join
  --help                this text
)";

volatile std::sig_atomic_t g_stop_signal = 0;  // set by the signal handler only
void on_signal(int) { g_stop_signal = 1; }

}  // namespace

int main(int argc, char** argv) {
  std::string testbed_file, bind = mint::agent::wire::kDefaultEndpoint, keys_dir, gen_keys_dir;
  bool wall_clock = false;
  try {
    mint::cli::FlagReader args(argc, argv);
    while (args.next()) {
      if (args.take("--testbed", testbed_file) || args.take("--bind", bind) || args.take("--curve-keys", keys_dir) ||
          args.take("--gen-curve-keys", gen_keys_dir))
        continue;
      if (args.help()) {
        std::cout << kUsage;
        return 0;
      } else if (args.flag() == "--wall-clock") {
        wall_clock = true;
      } else {
        throw args.unknown();
      }
    }
    if (gen_keys_dir.empty() && testbed_file.empty()) throw std::invalid_argument("--testbed is required");
  } catch (const std::exception& e) {
    std::cerr << "mint-agent: " << e.what() << "\n" << kUsage;
    return 2;
  }
  try {
    if (!gen_keys_dir.empty()) {
      const auto keys = mint::zmqlink::generate_curve_keypair();
      mint::zmqlink::write_curve_key(gen_keys_dir + "/agent.public", keys.public_z85);
      mint::zmqlink::write_curve_key(gen_keys_dir + "/agent.secret", keys.secret_z85);
      std::cout << "wrote " << gen_keys_dir << "/agent.public and " << gen_keys_dir << "/agent.secret\n";
      return 0;
    }
    auto config = mint::agent::load_testbed(testbed_file);
    config.agent = "embedded";  // this process is the agent the file may point to
    mint::agent::AgentServerOptions transport;
    transport.endpoint = bind;
    if (!keys_dir.empty())
      transport.curve = mint::zmqlink::CurveKeyPair{mint::zmqlink::read_curve_key(keys_dir + "/agent.public"),
                                                    mint::zmqlink::read_curve_key(keys_dir + "/agent.secret")};
    // Check the bind policy before the (slow) testbed comes up.
    if (!mint::zmqlink::is_loopback_endpoint(bind) && !transport.curve)
      throw std::runtime_error("refusing to bind " + bind +
                               " without CURVE keys: only loopback addresses may be served unencrypted "
                               "(give --curve-keys DIR; make keys with --gen-curve-keys DIR)");
    // The client steps it (and paces the steps in real time).
    const auto agent = mint::agent::make_stepped_testbed(
        config, wall_clock ? mint::agent::TestbedTime::Wall : mint::agent::TestbedTime::Virtual);
    mint::agent::AgentService service(*agent, config);
    mint::agent::AgentServer server(service, transport);
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    std::cerr << "mint-agent: serving " << config.file << " (" << agent->pose_source() << ", " << config.robots.size()
              << " robots) on " << server.endpoint() << (transport.curve ? " (CURVE)" : "") << "\n";
    while (!g_stop_signal) server.serve_one(100);
    std::cerr << "mint-agent: stopped\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "mint-agent: " << e.what() << "\n";
    return 1;
  }
}
