// mint-stop: the stop that does not need the agent. Sends STOP_NOW straight
// to every mint-noded a testbed file names (with the file's client_keys and
// each noded's public key), for when the agent itself hangs. A software
// stop: a lab also needs a hardware one (the Roomba's own button, a
// cut-off on its power).
#include <iostream>
#include <string>

#include "mint.pb.h"
#include "mint/cli_args.hpp"
#include "mint/zmq_link.hpp"
#include "testbed/testbed_config.hpp"
#include "roomba/noded/noded_protocol.hpp"

namespace {

const char* kUsage = R"(usage: mint-stop TESTBED.yaml [--timeout-ms MS]

Sends stop (wheels 0 at once, steps cancelled) straight to every mint-noded
the testbed file names, without the agent; prints one line per robot. Exit
status 0 when every noded confirmed, 1 when one did not answer (it stops on
its own once its command lease runs out), 2 for a bad command line or file.
./mint stop TESTBED.yaml also signals a running experiment on that file.
)";

// One STOP_NOW round trip; empty on success, else why not.
std::string stop_noded(zmq::context_t& context, const mint::agent::TestbedConfig& tb,
                       const mint::agent::RobotConfig& rc, int timeout_ms) {
  mint::zmqlink::RequesterOptions options;
  options.timeout_ms = timeout_ms;
  options.server_public_z85 = rc.noded_public_z85;
  options.curve = tb.client_keys;
  mint::zmqlink::Requester requester(context, rc.noded, options);
  mint::v1::NodedRequest request;
  request.set_schema_version(mint::roomba::noded::kSchemaVersion);
  request.set_request_id(1);
  request.mutable_command()->set_kind(mint::v1::NodedCommandRequest::STOP_NOW);
  std::string bytes, problem;
  request.SerializeToString(&bytes);
  const auto answer = requester.round_trip(bytes, problem);
  if (!answer) return "not answering (" + problem + ")";
  mint::v1::NodedReply reply;
  if (!reply.ParseFromString(*answer)) return "its reply is not a mint.v1.NodedReply";
  if (reply.has_error() && reply.error().code() != mint::v1::Error::OK) return "refused: " + reply.error().message();
  return "";
}

}  // namespace

int main(int argc, char** argv) {
  std::string file;
  int timeout_ms = 1000;
  try {
    mint::cli::FlagReader args(argc, argv);
    while (args.next()) {
      if (args.help()) {
        std::cout << kUsage;
        return 0;
      } else if (args.flag() == "--timeout-ms") {
        timeout_ms = static_cast<int>(args.integer(1, 60000));
      } else if (args.flag().rfind("--", 0) == 0 || !file.empty()) {
        throw args.unknown();
      } else {
        file = args.flag();
      }
    }
    if (file.empty()) throw mint::cli::UsageError("a testbed file is required");
  } catch (const std::exception& e) {
    std::cerr << "mint-stop: " << e.what() << "\n" << kUsage;
    return 2;
  }
  mint::agent::TestbedConfig tb;
  try {
    tb = mint::agent::load_testbed(file);
  } catch (const std::exception& e) {
    std::cerr << "mint-stop: " << e.what() << "\n";
    return 2;
  }
  zmq::context_t context(1);
  int failed = 0, nodeds = 0;
  for (const auto& rc : tb.robots) {
    if (rc.noded.empty()) continue;
    ++nodeds;
    std::string why;
    try {
      why = stop_noded(context, tb, rc, timeout_ms);
    } catch (const std::exception& e) {
      why = e.what();
    }
    if (why.empty()) {
      std::cout << "mint-stop: robot " << rc.id << " (" << rc.noded << "): stopped\n";
    } else {
      ++failed;
      std::cout << "mint-stop: robot " << rc.id << " (" << rc.noded << "): NOT CONFIRMED: " << why << "\n";
    }
  }
  if (nodeds == 0) std::cout << "mint-stop: " << tb.file << " names no noded (its robots run inside the agent)\n";
  return failed == 0 ? 0 : 1;
}
