#include "roomba/noded/noded_flags.hpp"

#include <string>
#include <vector>

#include "mint/cli_args.hpp"

namespace mint::roomba::noded {

namespace {

using cli::UsageError;

Pose2 parse_start(const std::string& text) {
  const std::vector<double> v = cli::parse_numbers(text, "--start", 3, "X,Y,DEG (inches, inches, degrees)");
  return {v[0], v[1], v[2] * kPi / 180.0};
}

OdometryCalibration parse_odometry(const std::string& text) {
  const std::vector<double> v = cli::parse_numbers(text, "--odometry", 3, "LEFT_SCALE,RIGHT_SCALE,WHEELBASE_MM");
  return {v[0], v[1], v[2]};  // the driver checks they are plausible
}

}  // namespace

// Throws UsageError naming the flag.
Flags parse_flags(int argc, char** argv, bool& help) {
  Flags f;
  cli::FlagReader args(argc, argv);
  while (args.next()) {
    if (args.take("--bind", f.bind) || f.curve.take(args)) continue;
    const std::string& flag = args.flag();
    if (args.help()) {
      help = true;
      return f;
    } else if (flag == "--robot") {
      f.robot = args.value();
      if (f.robot.empty()) throw UsageError("--robot needs 'virtual' or a device path");
    } else if (flag == "--protocol") {
      f.protocol = args.value();
      if (f.protocol != "sci" && f.protocol != "oi")
        throw UsageError("--protocol must be sci or oi, not '" + f.protocol + "'");
    } else if (flag == "--start") {
      f.start = parse_start(args.value());
      f.have_start = true;
    } else if (flag == "--seed") {
      f.seed = static_cast<unsigned>(args.integer(0, 4294967295L));
      f.have_seed = true;
    } else if (flag == "--baud") {
      f.baud = static_cast<int>(args.integer(1, 4000000));
    } else if (flag == "--oi-stream") {
      f.oi_stream = true;
    } else if (flag == "--max-speed") {
      f.max_speed_mm_s = args.number();
      if (!(f.max_speed_mm_s > 0) || f.max_speed_mm_s > 500) throw UsageError("--max-speed must be in (0, 500] mm/s");
    } else if (flag == "--odometry") {
      f.odometry = parse_odometry(args.value());
    } else if (flag == "--agent-timeout") {
      f.agent_timeout_s = args.number();
      if (!(f.agent_timeout_s > 0)) throw UsageError("--agent-timeout must be > 0 seconds");
      f.have_agent_timeout = true;
    } else if (flag == "--reply-timeout") {
      f.reply_timeout_s = args.number();
      if (!(f.reply_timeout_s > 0) || f.reply_timeout_s > 5)
        throw UsageError("--reply-timeout must be in (0, 5] seconds");
    } else {
      throw args.unknown();
    }
  }
  if (f.curve.generating()) return f;
  if (f.robot.empty()) throw UsageError("--robot is required (virtual, or a serial device)");
  if (f.protocol.empty()) throw UsageError("--protocol is required (sci or oi)");
  const bool is_virtual = f.robot == "virtual";
  if (is_virtual && !f.have_start) throw UsageError("--robot virtual needs --start X,Y,DEG");
  if (!is_virtual && f.have_seed) throw UsageError("--seed is for --robot virtual only");
  if (is_virtual && f.have_agent_timeout)
    throw UsageError("--agent-timeout is for serial robots (virtual time has no silence)");
  if (is_virtual && f.reply_timeout_s > 0)
    throw UsageError("--reply-timeout is for serial robots (a virtual robot answers in lockstep)");
  if (f.oi_stream && f.protocol != "oi") throw UsageError("--oi-stream needs --protocol oi");
  return f;
}


}  // namespace mint::roomba::noded
