// mint-roomba-sim: a virtual Roomba on a pseudo-terminal, on the wall clock.
// Prints the pty's slave path on stdout; connect any SCI/OI client to it.
#include <signal.h>

#include <cmath>
#include <cstdio>
#include <ctime>
#include <iostream>
#include <sstream>
#include <string>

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

double parse_number(const std::string& text, const std::string& option) {
  std::size_t used = 0;
  double v = 0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size() || !std::isfinite(v))
    bad_argument(option + " needs a number, got '" + text + "'");
  return v;
}

Pose2 parse_pose(const std::string& text) {
  std::stringstream ss(text);
  std::string part;
  double v[3];
  int n = 0;
  while (std::getline(ss, part, ',')) {
    if (n == 3) bad_argument("--start needs x,y,theta, got '" + text + "'");
    v[n++] = parse_number(part, "--start");
  }
  if (n != 3) bad_argument("--start needs x,y,theta, got '" + text + "'");
  return {v[0], v[1], v[2]};
}

}  // namespace

int main(int argc, char** argv) {
  VirtualRoombaConfig cfg;
  double print_every = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) bad_argument(a + " needs a value");
      return argv[++i];
    };
    if (a == "--help" || a == "-h") {
      usage(std::cout);
      return 0;
    } else if (a == "--protocol") {
      try {
        cfg.protocol = parse_protocol(value());
      } catch (const std::invalid_argument& e) {
        bad_argument(e.what());
      }
    } else if (a == "--seed") {
      const double s = parse_number(value(), "--seed");
      if (s < 0 || s > 4294967295.0 || s != std::floor(s)) bad_argument("--seed needs a whole number >= 0");
      cfg.seed = static_cast<unsigned>(s);
    } else if (a == "--start") {
      cfg.start = parse_pose(value());
    } else if (a == "--ideal") {
      cfg.noise = NoiseParams::ideal();
    } else if (a == "--print-pose") {
      print_every = parse_number(value(), "--print-pose");
      if (print_every < 0) bad_argument("--print-pose needs seconds >= 0");
    } else {
      bad_argument("unknown argument '" + a + "'");
    }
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
