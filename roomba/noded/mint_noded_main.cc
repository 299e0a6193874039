// mint-noded: one robot's driver in its own process, serving the agent over
// ZeroMQ REQ/REP + protobuf (mint.v1.NodedRequest / NodedReply).
#include <cmath>
#include <fstream>
#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "mint/cli_args.hpp"
#include "mint/daemon.hpp"
#include "mint/geometry.hpp"
#include "mint/zmq_link.hpp"
#include "roomba/noded/noded_flags.hpp"
#include "roomba/noded/noded_protocol.hpp"
#include "roomba/noded/noded_service.hpp"

namespace {

using namespace mint;
using namespace mint::roomba;

const char* kUsage = R"(usage: mint-noded --robot virtual --protocol sci|oi --start X,Y,DEG [--seed N] [options]
       mint-noded --robot DEVICE --protocol sci|oi [--baud B] [options]
       mint-noded --gen-curve-keys DIR

One robot's driver (the noded movement module) in its own process, serving
the mobility agent over ZeroMQ REQ/REP with mint.v1.NodedRequest/NodedReply.
Prints the bound endpoint on stdout once it serves.

  --robot virtual       a virtual Roomba in this process, over a pty (real
                        bytes), on a virtual clock that only the agent's
                        "advance to T" requests move (lockstep)
  --robot DEVICE        a serial robot (/dev/ttyUSB0, or a pty such as
                        mint-roomba-sim's), on the wall clock; the robot stops
                        when the agent falls silent
  --protocol sci|oi     Roomba 400 SCI or 500/600/Create 2 OI
  --start X,Y,DEG       start pose (arena inches, heading in degrees);
                        required for virtual, default 0,0,0 for serial
  --seed N              virtual: noise seed (default 1)
  --baud B              line speed (default: SCI 57600, OI 115200)
  --oi-stream           OI: odometry from a sensor stream, not QUERY_LIST
  --max-speed MM_S      driver's wheel speed cap, (0, 500] (default 500)
  --odometry L,R,WB     odometry calibration: left and right wheel scales and
                        the effective wheelbase in mm (measured against the
                        camera; roomba/odometry_calibration.hpp)
  --agent-timeout S     serial: every drive command's lease; the robot stops
                        when no valid request of the agent's control loop
                        renewed it for S seconds while it has steps
                        (default 0.5; garbage and Hello probes renew nothing)
  --reply-timeout S     serial: the robot is taken as silent (link lost, the
                        stop retried) when a sensor request goes unanswered
                        for S seconds, in (0, 5] (default 0.1; more for a
                        USB adapter with latency or a loaded host)
  --bind ENDPOINT       default tcp://127.0.0.1:5580; tcp://127.0.0.1:* picks
                        a free port; a non-loopback address requires
                        --curve-keys and --allow-client-key
)";
const char* kUsageEnd = R"(  The agent needs noded.public (testbed file: noded_public_key).
  --help                this text
)";

std::string usage() { return kUsage + mint::daemon::curve_flags_help("noded") + kUsageEnd; }

using cli::UsageError;
using noded::Flags;
using noded::parse_flags;

}  // namespace

int main(int argc, char** argv) {
  Flags flags;
  try {
    bool help = false;
    flags = parse_flags(argc, argv, help);
    if (help) {
      std::cout << usage();
      return 0;
    }
  } catch (const UsageError& e) {
    std::cerr << "mint-noded: " << e.what() << "\n" << usage();
    return 2;
  }
  try {
    if (flags.curve.generating()) return mint::daemon::generate_keys(flags.curve, "noded", std::cout);
    const std::optional<zmqlink::CurveKeyPair> curve = flags.curve.server_keys("noded");
    const std::vector<std::string> allowed = flags.curve.allowed_clients();
    // The bind rule before the robot is opened (a serial robot would start its handshake).
    mint::daemon::check_bind(flags.bind, curve, allowed);

    DriverConfig driver;
    driver.protocol = parse_protocol(flags.protocol);
    driver.oi_stream = flags.oi_stream;
    driver.initial_pose = flags.start;
    driver.max_speed_mm_s = flags.max_speed_mm_s;
    driver.odometry = flags.odometry;
    if (flags.robot != "virtual") driver.command_lease_s = flags.agent_timeout_s;  // every drive command expires
    if (flags.reply_timeout_s > 0) driver.reply_timeout_s = flags.reply_timeout_s;
    std::unique_ptr<noded::NodedRobot> robot;
    if (flags.robot == "virtual") {
      VirtualRoombaConfig sim;
      sim.protocol = driver.protocol;
      sim.start = flags.start;
      sim.seed = flags.seed;
      sim.baud = flags.baud;
      robot = noded::NodedRobot::open_virtual(sim, driver);
    } else {
      const int baud = flags.baud > 0 ? flags.baud : geometry_of(driver.protocol).default_baud;
      robot = noded::NodedRobot::open_serial_robot(flags.robot, baud, driver);
    }
    noded::NodedServiceOptions service_options;
    service_options.agent_timeout_s = flags.agent_timeout_s;
    noded::NodedService service(*robot, service_options);
    zmqlink::ZmqReplier replier(flags.bind, curve, 64 * 1024, nullptr, " (give --curve-keys DIR)", allowed,
                                [](const std::string& line) { std::cerr << "mint-noded: " << line << "\n"; });
    const mint::daemon::StopSignals stop;
    std::cerr << "mint-noded: " << (robot->virtual_time() ? "virtual Roomba on " : "robot on ") << robot->device()
              << " (" << flags.protocol << ", " << (robot->virtual_time() ? "virtual time" : "wall clock")
              << ") serving on " << replier.endpoint() << (curve ? " (CURVE)" : "")
              << (allowed.empty() ? "" : ", " + std::to_string(allowed.size()) + " client key(s) allowed") << "\n";
    std::cout << replier.endpoint() << std::endl;
    const auto handler = [&](const void* data, size_t size, bool multipart) {
      return multipart
                 ? service.reject(mint::v1::Error::MALFORMED, "multipart message: expected one NodedRequest frame")
                 : service.handle(data, size);
    };
    mint::daemon::serve_until_stopped(stop, [&](int timeout_ms) {
      if (robot->virtual_time()) {
        replier.serve_one(timeout_ms, handler);  // time moves only inside the requests
        return;
      }
      const double wait_s = robot->poll_if_due();
      replier.serve_one(static_cast<int>(std::ceil(wait_s * 1000.0)), handler);
      robot->poll_if_due();
      service.check_agent_silence();
    });
    std::cerr << "mint-noded: stopped\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "mint-noded: " << e.what() << "\n";
    return 1;
  }
}
