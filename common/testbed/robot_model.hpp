#pragma once
// What the testbed file says about a robot that roomba/ also needs: its
// protocol family, its nominal wheelbase and its odometry calibration.
// Defined here, below roomba/, so that reading and checking the file needs
// neither the driver nor the codec; roomba/ uses these same types.
#include <string>

namespace mint::testbed {

// SCI: Roomba 400 / Discovery. OI: Roomba 500/600 and Create 2.
enum class Protocol { Sci, Oi };

// "sci" / "oi": the testbed file's (and mint.jsonl's) spelling.
const char* protocol_name(Protocol p);
// Parses "sci" / "oi" (case-insensitive); throws std::invalid_argument
// naming the text and the accepted spellings.
Protocol parse_protocol(const std::string& text);

// The distance between the wheels of each family [reference §4]: the one
// place it is stated (the driver, the virtual Roomba, the planner's turn
// timing, the controller's speed limit and the kinematic model read it).
constexpr double nominal_wheelbase_mm(Protocol p) { return p == Protocol::Sci ? 258.0 : 235.0; }

// Tyre wear measured against the camera (roomba/odometry_calibration.hpp
// measures it): what the encoders cannot see.
struct OdometryCalibration {
  double left_scale = 1.0;  // true travel of the left wheel per encoder-measured mm
  double right_scale = 1.0;
  double wheelbase_mm = 0.0;  // effective wheelbase (0: the protocol's nominal one)

  bool is_nominal() const { return left_scale == 1.0 && right_scale == 1.0 && wheelbase_mm == 0.0; }
};

}  // namespace mint::testbed
