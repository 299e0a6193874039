// mint-bench-roomba: the thesis' Table 4 on the virtual Roomba.
//  1. Open loop: DRIVE straight at 100 / 200 mm/s for 2000 / 2400 / 4100 /
//     5200 ms with a hard start and stop, then measure how far the robot
//     really went (ground truth), as the thesis did.
//  2. Corrected: the same targets through the Driver over a pseudo-terminal
//     (odometry only, no camera): gentle ramp, closed loop on odometry, ramp-down, with the
//     robot's odometry calibrated once against the camera beforehand (and,
//     for comparison, without that calibration and with perfect tyres).
// Prints a table and writes the figures as JSON (--json FILE).
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "roomba/codec.hpp"
#include "roomba/fd_transport.hpp"
#include "roomba/lockstep.hpp"
#include "roomba/odometry_calibration.hpp"

using namespace mint;
using namespace mint::roomba;

namespace {

struct Row {
  int velocity_mm_s;
  int duration_ms;
  double thesis_moved_in;  // Table 4
};
const std::vector<Row> kTable4 = {{100, 2000, 7.5},  {100, 2400, 9.0},  {100, 4100, 15.0}, {100, 5200, 17.5},
                                  {200, 2000, 12.0}, {200, 2400, 16.0}, {200, 4100, 25.0}, {200, 5200, 29.0}};

double commanded_in(const Row& r) { return r.velocity_mm_s * r.duration_ms / 1000.0 / kMmPerInch; }

// Hard start, hard stop, raw bytes over a socketpair: what the thesis' noded did.
double open_loop_moved(const Row& row, Protocol protocol, unsigned seed) {
  VirtualClock clock;
  auto [robot_end, client] = FdTransport::socket_pair("bench");
  VirtualRoombaConfig cfg;
  cfg.protocol = protocol;
  cfg.seed = seed;
  VirtualRoomba robot(clock, std::move(robot_end), cfg);
  auto send = [&](const Bytes& b) { client->write_some(b.data(), b.size()); };
  auto run_until = [&](double t) {
    while (clock.now() < t - 1e-9) {
      clock.advance_to(std::min(t, clock.now() + 0.005));
      robot.service();
      std::uint8_t sink[256];
      while (client->read_some(sink, sizeof sink) > 0) {}
    }
  };
  send(cmd::start());
  run_until(0.05);
  send(protocol == Protocol::Sci ? cmd::control() : cmd::safe());
  run_until(0.1);
  const Pose2 start = robot.true_pose();
  send(cmd::drive_straight(row.velocity_mm_s));
  run_until(0.1 + row.duration_ms / 1000.0);
  send(cmd::drive_straight(0));
  run_until(0.1 + row.duration_ms / 1000.0 + 1.0);
  return distance(start, robot.true_pose());
}

struct Corrected {
  double error_in;     // true final position vs target
  double odometry_in;  // what the driver believed vs target
  double time_s;
  bool completed;
};

// What the robot's tyres and the driver's odometry model are.
enum class Tyres {
  Nominal,       // no wheel diameter / wheelbase error (the one error odometry cannot see)
  Uncalibrated,  // worn tyres, odometry with the nominal geometry
  Calibrated,    // worn tyres, odometry calibrated once against the camera
};

// The overhead camera as a calibration reference: the tracker's measured
// accuracy (mean 0.01 in / 0.08 deg, p95 0.02 in), as seeded noise.
Pose2 camera_view(const Pose2& truth, std::mt19937& rng) {
  std::normal_distribution<double> position(0.0, 0.015), heading(0.0, 0.1 * M_PI / 180.0);
  return {truth.x + position(rng), truth.y + position(rng), wrap_angle(truth.theta + heading(rng))};
}

// Calibration of this robot (same seed = same tyres) with the library's
// procedure, the camera watching.
OdometryCalibration calibrate(const VirtualRoombaConfig& robot, DriverConfig driver, unsigned seed) {
  VirtualClock clock;
  driver.odometry = {};
  VirtualRobotLink link(clock, robot, driver, VirtualRobotLink::Medium::Pty);
  link.advance_to(0.3);  // handshake
  std::mt19937 rng(seed ^ 0x5eedu);
  return calibrate_odometry(
      link.driver(), [&] { return camera_view(link.robot().true_pose(), rng); },
      [&] {
        for (const double t0 = clock.now(); clock.now() < t0 + 60.0 && link.driver().pending_steps() > 0;)
          link.advance_to(clock.now() + 0.05);
        link.advance_to(clock.now() + 0.5);  // let it stand still
      });
}

Corrected corrected_move(const Row& row, Protocol protocol, bool oi_stream, unsigned seed, Tyres tyres) {
  VirtualClock clock;
  VirtualRoombaConfig rcfg;
  rcfg.protocol = protocol;
  rcfg.seed = seed;
  rcfg.start = {24, 24, 0.3};
  if (tyres == Tyres::Nominal) rcfg.noise.wheel_diameter_sigma = rcfg.noise.wheelbase_sigma = 0;
  DriverConfig dcfg;
  dcfg.protocol = protocol;
  dcfg.oi_stream = oi_stream;
  dcfg.initial_pose = rcfg.start;
  if (tyres == Tyres::Calibrated) dcfg.odometry = calibrate(rcfg, dcfg, seed);
  VirtualRobotLink link(clock, rcfg, dcfg, VirtualRobotLink::Medium::Pty);
  link.advance_to(0.3);  // handshake
  const double d = commanded_in(row);
  const Pose2 target{rcfg.start.x + d * std::cos(rcfg.start.theta), rcfg.start.y + d * std::sin(rcfg.start.theta), 0};
  const double t0 = clock.now();
  link.driver().enqueue_translate(d, row.velocity_mm_s);
  bool completed = false;
  for (double t = t0; t < t0 + 60.0;) {
    t += 0.05;
    link.advance_to(t);
    for (const StepEvent& e : link.driver().drain_events())
      if (e.kind == StepEvent::Kind::Completed) completed = true;
    if (completed || link.driver().state() == DriverState::Failed) break;
  }
  const double elapsed = clock.now() - t0;
  link.advance_to(clock.now() + 0.5);  // anything still rolling?
  return {distance(link.robot().true_pose(), target), distance(link.driver().pose(), target), elapsed, completed};
}

double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0 : s / static_cast<double>(v.size());
}

void usage() {
  std::cout << "usage: mint-bench-roomba [--json FILE] [--seeds N]\n"
               "  Table 4 of the thesis on the virtual Roomba: open-loop straight moves at\n"
               "  100/200 mm/s for 2000/2400/4100/5200 ms, then the same targets through the\n"
               "  driver's odometry correction and ramping over a pty (SCI, OI polled, OI\n"
               "  streamed), each robot's odometry calibrated once against the camera.\n";
}

struct Args {
  std::string json_path;
  int seeds = 10;
};

// The exit status when the command line says to stop (--help, a mistake).
std::optional<int> parse_args(int argc, char** argv, Args& args) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      usage();
      return 0;
    } else if (a == "--json" && i + 1 < argc) {
      args.json_path = argv[++i];
    } else if (a == "--seeds" && i + 1 < argc) {
      try {
        args.seeds = std::stoi(argv[++i]);
      } catch (const std::exception&) {
        args.seeds = 0;
      }
      if (args.seeds < 1 || args.seeds > 1000) {
        std::cerr << "mint-bench-roomba: --seeds needs a number in 1..1000, got '" << argv[i] << "'\n";
        return 2;
      }
    } else {
      std::cerr << "mint-bench-roomba: unknown argument '" << a << "'\n";
      usage();
      return 2;
    }
  }
  return std::nullopt;
}

// The corrected moves' placement errors over all rows, and every run.
struct CorrectedErrors {
  std::vector<double> all, at_200, at_100, nominal_tyres_200, uncalibrated_200;
  nlohmann::json runs = nlohmann::json::array();
};

double max_of(const std::vector<double>& v) { return *std::max_element(v.begin(), v.end()); }

// The fraction of v at or below limit.
double within(const std::vector<double>& v, double limit) {
  return static_cast<double>(std::count_if(v.begin(), v.end(), [&](double e) { return e <= limit; })) /
         static_cast<double>(v.size());
}

void print_header() {
  std::printf("%-6s %-6s %-9s | %-9s %-9s | %-9s %-9s | %-20s %-9s\n", "mm/s", "ms", "cmd in", "thesis", "thesis",
              "sim", "sim", "corrected err (in)", "time");
  std::printf("%-6s %-6s %-9s | %-9s %-9s | %-9s %-9s | %-9s %-10s %-9s\n", "", "", "", "moved", "lost", "moved",
              "lost", "mean", "max", "s");
}

// One row of Table 4: open loop and corrected, every variant and seed; its
// line of the table, and its open-loop figures.
nlohmann::json run_row(const Row& row, int seeds, CorrectedErrors& errors) {
  std::vector<double> moved, err;
  std::vector<double> times;
  int incomplete = 0;
  for (const char* variant : {"SCI", "OI", "OI stream"}) {
    const Protocol p = variant[0] == 'S' ? Protocol::Sci : Protocol::Oi;
    const bool stream = std::string(variant) == "OI stream";
    for (int s = 1; s <= seeds; ++s) {
      const unsigned seed = static_cast<unsigned>(s * 7919 + row.duration_ms + row.velocity_mm_s);
      if (!stream) moved.push_back(open_loop_moved(row, p, seed));
      const Corrected c = corrected_move(row, p, stream, seed, Tyres::Calibrated);
      if (row.velocity_mm_s == 200) {
        errors.nominal_tyres_200.push_back(corrected_move(row, p, stream, seed, Tyres::Nominal).error_in);
        errors.uncalibrated_200.push_back(corrected_move(row, p, stream, seed, Tyres::Uncalibrated).error_in);
      }
      err.push_back(c.error_in);
      times.push_back(c.time_s);
      if (!c.completed) ++incomplete;
      errors.runs.push_back({{"protocol", variant},
                             {"velocity_mm_s", row.velocity_mm_s},
                             {"duration_ms", row.duration_ms},
                             {"seed", seed},
                             {"err_in", c.error_in},
                             {"odometry_err_in", c.odometry_in},
                             {"time_s", c.time_s},
                             {"completed", c.completed}});
    }
  }
  const double cmd_in = commanded_in(row);
  const double moved_in = mean(moved);
  errors.all.insert(errors.all.end(), err.begin(), err.end());
  std::vector<double>& by_speed = row.velocity_mm_s == 200 ? errors.at_200 : errors.at_100;
  by_speed.insert(by_speed.end(), err.begin(), err.end());
  std::printf("%-6d %-6d %-9.2f | %-9.2f %-9.2f | %-9.2f %-9.2f | %-9.3f %-10.3f %-9.2f%s\n", row.velocity_mm_s,
              row.duration_ms, cmd_in, row.thesis_moved_in, cmd_in - row.thesis_moved_in, moved_in, cmd_in - moved_in,
              mean(err), max_of(err), mean(times), incomplete ? "  (some steps did not complete)" : "");
  return {{"velocity_mm_s", row.velocity_mm_s},
          {"duration_ms", row.duration_ms},
          {"commanded_in", cmd_in},
          {"moved_in", moved_in},
          {"thesis_moved_in", row.thesis_moved_in},
          {"moved_in_min", *std::min_element(moved.begin(), moved.end())},
          {"moved_in_max", max_of(moved)}};
}

nlohmann::json corrected_json(const CorrectedErrors& e) {
  return {{"mean_err_in", mean(e.all)},
          {"max_err_in", max_of(e.all)},
          {"mean_err_in_200", mean(e.at_200)},
          {"max_err_in_200", max_of(e.at_200)},
          {"mean_err_in_100", mean(e.at_100)},
          {"max_err_in_100", max_of(e.at_100)},
          {"goal_in", 0.5},
          {"fraction_200_within_goal", within(e.at_200, 0.5)},
          {"mean_err_in_200_nominal_tyres", mean(e.nominal_tyres_200)},
          {"max_err_in_200_nominal_tyres", max_of(e.nominal_tyres_200)},
          {"mean_err_in_200_uncalibrated", mean(e.uncalibrated_200)},
          {"max_err_in_200_uncalibrated", max_of(e.uncalibrated_200)},
          {"odometry", "calibrated once per robot against the camera (60 in straight, 2 turns)"},
          {"runs", e.runs}};
}

void print_summary(const CorrectedErrors& e, int seeds) {
  std::printf(
      "\ncorrected placement error (odometry only during the move; odometry calibrated once per robot\n"
      "against the camera: 60 in straight and 2 turns), %d seeds x (SCI, OI, OI stream) per row:\n",
      seeds);
  std::printf("  all:      mean %.3f in, max %.3f in\n", mean(e.all), max_of(e.all));
  std::printf("  200 mm/s: mean %.3f in, max %.3f in, %.1f%% of runs <= 0.5 in (goal <= 0.5 in: %s)\n", mean(e.at_200),
              max_of(e.at_200), 100.0 * within(e.at_200, 0.5),
              max_of(e.at_200) <= 0.5 ? "met by every run" : (mean(e.at_200) <= 0.5 ? "met on average" : "NOT met"));
  std::printf("  100 mm/s: mean %.3f in, max %.3f in\n", mean(e.at_100), max_of(e.at_100));
  std::printf("  200 mm/s without the calibration (worn tyres, nominal odometry): mean %.3f in, max %.3f in\n",
              mean(e.uncalibrated_200), max_of(e.uncalibrated_200));
  std::printf(
      "  200 mm/s with nominal tyres (no wheel diameter / wheelbase error, which odometry\n"
      "  cannot see): mean %.3f in, max %.3f in\n",
      mean(e.nominal_tyres_200), max_of(e.nominal_tyres_200));
}

}  // namespace

int main(int argc, char** argv) {
  Args args;
  if (const std::optional<int> status = parse_args(argc, argv, args)) return *status;
  nlohmann::json out;
  out["open_loop"] = nlohmann::json::array();
  CorrectedErrors errors;
  print_header();
  for (const Row& row : kTable4) out["open_loop"].push_back(run_row(row, args.seeds, errors));
  out["corrected"] = corrected_json(errors);
  out["seeds_per_row_and_variant"] = args.seeds;
  out["variants"] = {"SCI", "OI", "OI stream"};
  print_summary(errors, args.seeds);
  if (!args.json_path.empty()) {
    std::ofstream f(args.json_path);
    if (!f) {
      std::cerr << "mint-bench-roomba: cannot write " << args.json_path << "\n";
      return 1;
    }
    f << out.dump(2) << "\n";
  }
  return 0;
}
