// mint-camera-server: serves ROI-tracking requests for the cameras of a
// testbed file over ZeroMQ REQ/REP (mint.v1 protobuf).
#include <atomic>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "mint/cli_args.hpp"
#include "mobility-agent/testbed_config.hpp"
#include "tracker/server/testbed_cameras.hpp"
#include "tracker/server/zmq_transport.hpp"

namespace {

constexpr const char* kUsage = R"(usage: mint-camera-server --testbed FILE [options]
       mint-camera-server --gen-curve-keys PREFIX

Owns the cameras of a testbed file and answers ROI-tracking requests
(mint.v1.CameraRequest over ZeroMQ REQ/REP): for each ROI, the SIFT features
matched to the requested tags, as pairs of image pixels and tag inches.

  --testbed FILE         testbed file (cameras, robots and their tags)
  --cameras ID,ID,...    serve only these cameras (default: all)
  --bind ENDPOINT        default: the `server:` of the served cameras in the
                         testbed file, else tcp://127.0.0.1:5560; a non-loopback
                         address requires --curve-secret (clients need the public key)
  --curve-public FILE    this server's CURVE public key (Z85, first line)
  --curve-secret FILE    this server's CURVE secret key (Z85, first line)
  --gen-curve-keys P     write a new key pair to P.public and P.secret, then exit
  --server-id NAME       name in replies and log lines (default camera-server)
  --max-request-bytes N  larger requests get an OVERSIZED error reply (default 65536)
  --help                 this text

Virtual cameras render the testbed's robots where the requests' virtual
scene puts them (the agent's virtual robots), at their start poses until a
request brings one. Stops on SIGINT/SIGTERM.
)";

volatile std::sig_atomic_t g_stop_signal = 0;  // set by the signal handler only
void on_signal(int) { g_stop_signal = 1; }

std::vector<std::string> split_ids(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  std::string testbed_file, cameras, bind, curve_public, curve_secret, gen_keys;
  mint::camsrv::ServiceOptions service_options;
  try {
    mint::cli::FlagReader args(argc, argv);
    while (args.next()) {
      if (args.take("--testbed", testbed_file) || args.take("--cameras", cameras) || args.take("--bind", bind) ||
          args.take("--curve-public", curve_public) || args.take("--curve-secret", curve_secret) ||
          args.take("--gen-curve-keys", gen_keys) || args.take("--server-id", service_options.server_id))
        continue;
      if (args.help()) {
        std::cout << kUsage;
        return 0;
      } else if (args.flag() == "--max-request-bytes") {
        service_options.max_request_bytes = static_cast<size_t>(args.integer(1, 1L << 30));
      } else {
        throw mint::cli::UsageError(args.unknown().what() + std::string(" (see --help)"));
      }
    }
    if (gen_keys.empty() && testbed_file.empty()) throw std::invalid_argument("--testbed is required");
    if (curve_public.empty() != curve_secret.empty())
      throw std::invalid_argument("--curve-public and --curve-secret go together");
  } catch (const std::exception& e) {
    std::cerr << "mint-camera-server: " << e.what() << "\n";
    return 2;
  }

  try {
    if (!gen_keys.empty()) {
      const auto keys = mint::camsrv::generate_curve_keypair();
      mint::zmqlink::write_curve_key(gen_keys + ".public", keys.public_z85);
      mint::zmqlink::write_curve_key(gen_keys + ".secret", keys.secret_z85);
      std::cout << "wrote " << gen_keys << ".public and " << gen_keys << ".secret\n";
      return 0;
    }
    const auto testbed = mint::agent::load_testbed(testbed_file);
    auto owned = mint::camsrv::open_testbed_cameras(testbed, split_ids(cameras));
    std::string served;
    for (const auto& c : owned.cameras) served += (served.empty() ? "" : ",") + c.model.id();
    if (bind.empty()) bind = mint::camsrv::default_bind_endpoint(testbed, split_ids(cameras));
    mint::camsrv::CameraService service(std::move(owned.cameras), std::move(owned.tags), service_options, nullptr,
                                        owned.scene.get());

    mint::camsrv::ServerTransportOptions transport;
    transport.endpoint = bind;
    if (!curve_secret.empty())
      transport.curve = mint::camsrv::CurveKeyPair{mint::camsrv::read_curve_key(curve_public),
                                                   mint::camsrv::read_curve_key(curve_secret)};
    mint::camsrv::ZmqCameraServer server(service, transport);
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    std::cerr << service_options.server_id << ": serving cameras " << served << " on " << server.endpoint()
              << (transport.curve ? " (CURVE)" : "") << "\n";
    while (!g_stop_signal) server.serve_one(100);
    std::cerr << service_options.server_id << ": stopped\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "mint-camera-server: " << e.what() << "\n";
    return 1;
  }
}
