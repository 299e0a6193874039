// mint-camera-server: serves ROI-tracking requests for the cameras of a
// testbed file over ZeroMQ REQ/REP (mint.v1 protobuf).
#include <atomic>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "mint/cli_args.hpp"
#include "mint/daemon.hpp"
#include "testbed/testbed_config.hpp"
#include "tracker/server/testbed_cameras.hpp"
#include "tracker/server/zmq_transport.hpp"

namespace {

constexpr const char* kUsage = R"(usage: mint-camera-server --testbed FILE [options]
       mint-camera-server --gen-curve-keys DIR

Owns the cameras of a testbed file and answers ROI-tracking requests
(mint.v1.CameraRequest over ZeroMQ REQ/REP): for each ROI, the SIFT features
matched to the requested tags, as pairs of image pixels and tag inches.

  --testbed FILE         testbed file (cameras, robots and their tags)
  --cameras ID,ID,...    serve only these cameras (default: all)
  --bind ENDPOINT        default: the `server:` of the served cameras in the
                         testbed file, else tcp://127.0.0.1:5560; a non-loopback
                         address requires --curve-keys and --allow-client-key
  --server-id NAME       name in replies and log lines (default camera-server)
  --max-request-bytes N  larger requests get an OVERSIZED error reply (default 65536)
  --help                 this text

Virtual cameras render the testbed's robots where the requests' virtual
scene puts them (the agent's virtual robots), at their start poses until a
request brings one. Stops on SIGINT/SIGTERM/SIGHUP.

)";

std::string usage() {
  return kUsage + mint::daemon::curve_flags_help("camera-server") +
         "  (deprecated: --curve-public FILE --curve-secret FILE)\n"
         "  Clients need camera-server.public (testbed file: server_public_key).\n";
}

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
  std::string testbed_file, cameras, bind;
  mint::daemon::CurveFlags curve("mint-camera-server");
  mint::tracker::server::ServiceOptions service_options;
  try {
    mint::cli::FlagReader args(argc, argv);
    while (args.next()) {
      if (args.take("--testbed", testbed_file) || args.take("--cameras", cameras) || args.take("--bind", bind) ||
          curve.take(args) || args.take("--server-id", service_options.server_id))
        continue;
      if (args.help()) {
        std::cout << usage();
        return 0;
      } else if (args.flag() == "--max-request-bytes") {
        service_options.max_request_bytes = static_cast<size_t>(args.integer(1, 1L << 30));
      } else {
        throw mint::cli::UsageError(args.unknown().what() + std::string(" (see --help)"));
      }
    }
    if (!curve.generating() && testbed_file.empty()) throw std::invalid_argument("--testbed is required");
  } catch (const std::exception& e) {
    std::cerr << "mint-camera-server: " << e.what() << "\n";
    return 2;
  }

  try {
    if (curve.generating()) return mint::daemon::generate_keys(curve, "camera-server", std::cout);
    const auto testbed = mint::testbed::load_testbed(testbed_file);
    auto owned = mint::tracker::server::open_testbed_cameras(testbed, split_ids(cameras));
    std::string served;
    for (const auto& c : owned.cameras) served += (served.empty() ? "" : ",") + c.model.id();
    if (bind.empty()) bind = mint::tracker::server::default_bind_endpoint(testbed, split_ids(cameras));
    mint::tracker::server::ServerTransportOptions transport;
    transport.endpoint = bind;
    transport.curve = curve.server_keys("camera-server");
    // The testbed file's agent (client_keys) is allowed too.
    transport.allowed_clients = curve.allowed_clients(
        testbed.client_keys ? std::vector<std::string>{testbed.client_keys->public_z85} : std::vector<std::string>{});
    mint::daemon::check_bind(bind, transport.curve, transport.allowed_clients);
    mint::tracker::server::CameraService service(std::move(owned.cameras), std::move(owned.tags), service_options,
                                                 nullptr, owned.scene.get());

    mint::tracker::server::ZmqCameraServer server(service, transport);
    const mint::daemon::StopSignals stop;
    std::cerr << service_options.server_id << ": serving cameras " << served << " on " << server.endpoint()
              << (transport.curve ? " (CURVE)" : "") << "\n";
    mint::daemon::serve_until_stopped(stop, [&](int timeout_ms) { server.serve_one(timeout_ms); });
    std::cerr << service_options.server_id << ": stopped\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "mint-camera-server: " << e.what() << "\n";
    return 1;
  }
}
