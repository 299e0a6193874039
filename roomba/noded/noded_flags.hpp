#pragma once
// mint-noded's command line, apart from main() so that it can be tested and
// fuzzed (tests/fuzz/cli_flags_fuzz.cc).
#include <string>

#include "mint/daemon.hpp"
#include "mint/geometry.hpp"
#include "roomba/noded/noded_protocol.hpp"
#include "roomba/odometry_calibration.hpp"

namespace mint::roomba::noded {

struct Flags {
  std::string robot;  // "virtual" or a device
  std::string protocol;
  bool have_start = false;
  Pose2 start;
  unsigned seed = 1;
  bool have_seed = false;
  int baud = 0;
  bool oi_stream = false;
  double max_speed_mm_s = 500.0;
  OdometryCalibration odometry;
  double agent_timeout_s = 0.5;
  bool have_agent_timeout = false;
  double reply_timeout_s = 0.0;  // 0: the driver's default (DriverConfig::reply_timeout_s)
  std::string bind = roomba::noded::kDefaultEndpoint;
  mint::daemon::CurveFlags curve{"mint-noded"};
};

// Throws cli::UsageError naming the flag; `help` set on --help (the rest
// of the flags unread).
Flags parse_flags(int argc, char** argv, bool& help);

}  // namespace mint::roomba::noded
