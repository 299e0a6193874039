// mint-roomba-sim: a virtual Roomba on a pseudo-terminal, on the wall clock.
// Prints the pty's slave path on stdout; connect any SCI/OI client to it.
#include <signal.h>

#include <cstdio>
#include <ctime>
#include <iostream>
#include <vector>
#include <string>

#include "mint/cli_args.hpp"
#include "roomba/fd_transport.hpp"
#include "roomba/virtual_roomba.hpp"

using namespace mint;
using namespace mint::roomba;

namespace {

void usage(std::ostream& out) {
  out << "usage: mint-roomba-sim [options]\n"
         "  A protocol-accurate virtual Roomba on a pseudo-terminal. Prints the slave\n"
         "  path (e.g. /dev/pts/7) on stdout, then speaks SCI or OI on it byte for\n"
         "  byte until SIGINT/SIGTERM.\n"
         "options:\n"
         "  --protocol sci|oi     Roomba 400 SCI (default) or 500/600/Create 2 OI\n"
         "  --seed N              seed of the noise model (default 1)\n"
         "  --start x,y,theta     start pose: arena inches and radians (default 0,0,0)\n"
         "  --ideal               no noise: the robot does exactly what it is told\n"
         "  --print-pose SECONDS  print the true pose on stderr this often (0 = never)\n"
         "  --help                this text\n";
}

[[noreturn]] void bad_argument(const std::string& what) {
  std::cerr << "mint-roomba-sim: " << what << "\n";
  usage(std::cerr);
  std::exit(2);
}

}  // namespace

int main(int argc, char** argv) {
  VirtualRoombaConfig cfg;
  double print_every = 0;
  try {
    cli::FlagReader args(argc, argv);
    while (args.next()) {
      const std::string& a = args.flag();
      if (a == "--help" || a == "-h") {
        usage(std::cout);
        return 0;
      } else if (a == "--protocol") {
        cfg.protocol = parse_protocol(args.value());  // std::invalid_argument naming the protocol
      } else if (a == "--seed") {
        cfg.seed = static_cast<unsigned>(args.integer(0, 4294967295L));
      } else if (a == "--start") {
        const std::vector<double> v = args.numbers(3, "x,y,theta (inches, inches, radians)");
        cfg.start = {v[0], v[1], v[2]};
      } else if (a == "--ideal") {
        cfg.noise = NoiseParams::ideal();
      } else if (a == "--print-pose") {
        print_every = args.number();
        if (print_every < 0) bad_argument("--print-pose needs seconds >= 0");
      } else {
        bad_argument("unknown argument '" + a + "'");
      }
    }
  } catch (const std::invalid_argument& e) {  // cli::UsageError, or the protocol's
    bad_argument(e.what());
  }

  // Signals are taken synchronously (no handler, no global flag).
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  sigaddset(&stop_signals, SIGHUP);
  sigprocmask(SIG_BLOCK, &stop_signals, nullptr);

  try {
    WallClock clock;
    std::string slave;
    auto master = FdTransport::open_pty_master(slave);
    FdTransport* link = master.get();  // owned by the robot, which lives until the end
    VirtualRoomba robot(clock, std::move(master), cfg);
    std::cout << slave << std::endl;
    double next_print = 0;
    const timespec no_wait{0, 0};
    while (sigtimedwait(&stop_signals, nullptr, &no_wait) < 0) {
      robot.service();
      if (robot.link_lost()) {
        std::cerr << "mint-roomba-sim: link lost: " << robot.link_error() << "\n";
        return 1;
      }
      if (print_every > 0 && clock.now() >= next_print) {
        const Pose2 p = robot.true_pose();
        std::fprintf(stderr, "t=%.3f x=%.3f y=%.3f theta=%.4f mode=%s\n", clock.now(), p.x, p.y, p.theta,
                     to_string(robot.mode()));
        next_print = clock.now() + print_every;
      }
      link->wait_readable(0.002);  // bytes or the next physics / stream slot
    }
  } catch (const std::exception& e) {
    std::cerr << "mint-roomba-sim: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
