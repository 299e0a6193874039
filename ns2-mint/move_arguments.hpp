#pragma once
// Checking of the values a script passes to the mint-* commands. Every
// rejection is an ArgumentError whose message names the argument and why;
// nothing is clamped silently.
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "mint/geometry.hpp"
#include "testbed/testbed_config.hpp"
#include "ns2-mint/coordinates.hpp"

namespace mint::ns2 {

class ArgumentError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// A finite number written in full (no trailing garbage, no NaN/inf).
double parse_number(const std::string& text, const std::string& what);

struct MoveTarget {
  Point2 target_in;
  double speed_mm_s = 0.0;
  bool strict = false;  // -strict: refuse a target other robots block for now
};

// The slowest speed the robot's driver commands (roomba::DriverConfig).
double min_drive_speed_mm_s(const agent::RobotConfig& robot);

// `mint-move x y ?speed? ?-strict?` (simulation metres, m/s) for the given
// robot. What no other robot could change is checked here: the arena, the
// obstacles, the speed range (the slowest a Roomba drives to its limit).
MoveTarget check_move(std::vector<std::string> args, const agent::TestbedConfig& testbed,
                      const agent::RobotConfig& robot, const CoordinateMap& map);

}  // namespace mint::ns2
