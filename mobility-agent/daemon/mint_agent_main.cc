// mint-agent: serves one MobilityAgent (the testbed file's embedded agent)
// over ZeroMQ REQ/REP + protobuf, for ns2-mint on this or another machine.
#include <fstream>
#include <iostream>
#include <stdexcept>
#include <string>

#include "mint/cli_args.hpp"
#include "mint/daemon.hpp"
#include "mobility-agent/agent_factory.hpp"
#include "mobility-agent/daemon/agent_protocol.hpp"
#include "mobility-agent/daemon/agent_server.hpp"

namespace {

const char* kUsage =
    R"(usage: mint-agent --testbed FILE [--bind ENDPOINT] [--curve-keys DIR] [--allow-client-key FILE] [--wall-clock]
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

std::string usage() {
  return kUsage + mint::daemon::curve_flags_help("agent") + "  Clients (ns2-mint) need agent.public.\n";
}

}  // namespace

int main(int argc, char** argv) {
  std::string testbed_file, bind = mint::agent::wire::kDefaultEndpoint;
  mint::daemon::CurveFlags curve("mint-agent");
  bool wall_clock = false;
  try {
    mint::cli::FlagReader args(argc, argv);
    while (args.next()) {
      if (args.take("--testbed", testbed_file) || args.take("--bind", bind) || curve.take(args)) continue;
      if (args.help()) {
        std::cout << usage();
        return 0;
      } else if (args.flag() == "--wall-clock") {
        wall_clock = true;
      } else {
        throw args.unknown();
      }
    }
    if (!curve.generating() && testbed_file.empty()) throw std::invalid_argument("--testbed is required");
  } catch (const std::exception& e) {
    std::cerr << "mint-agent: " << e.what() << "\n" << usage();
    return 2;
  }
  try {
    if (curve.generating()) return mint::daemon::generate_keys(curve, "agent", std::cout);
    auto config = mint::agent::load_testbed(testbed_file);
    config.agent = mint::testbed::AgentKind::Embedded;  // this process is the agent the file may point to
    config.agent_endpoint.clear();
    mint::agent::AgentServerOptions transport;
    transport.endpoint = bind;
    transport.curve = curve.server_keys("agent");
    // The testbed file's own clients (ns2-mint with client_keys) are allowed too.
    transport.allowed_clients = curve.allowed_clients(
        config.client_keys ? std::vector<std::string>{config.client_keys->public_z85} : std::vector<std::string>{});
    // Check the bind policy before the (slow) testbed comes up.
    mint::daemon::check_bind(bind, transport.curve, transport.allowed_clients);
    // The client steps it (and paces the steps in real time).
    const auto agent = mint::agent::make_stepped_testbed(
        config, wall_clock ? mint::agent::TestbedTime::Wall : mint::agent::TestbedTime::Virtual);
    mint::agent::AgentService service(*agent, config);
    mint::agent::AgentServer server(service, transport);
    const mint::daemon::StopSignals stop;
    std::cerr << "mint-agent: serving " << config.file << " (" << pose_origin_name(agent->pose_source()) << ", " << config.robots.size()
              << " robots) on " << server.endpoint() << (transport.curve ? " (CURVE)" : "") << "\n";
    mint::daemon::serve_until_stopped(stop, [&](int timeout_ms) { server.serve_one(timeout_ms); });
    std::cerr << "mint-agent: stopped\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "mint-agent: " << e.what() << "\n";
    return 1;
  }
}
