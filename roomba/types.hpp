#pragma once
// Roomba protocol vocabulary shared by the codec, the driver and the virtual
// Roomba: which protocol, which mode, the opcodes and the physical constants
// of the two robot families (see shared/reference/roomba-sci-oi.md).
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "testbed/robot_model.hpp"

namespace mint::roomba {

using Bytes = std::vector<std::uint8_t>;

// SCI: Roomba 400 / Discovery. OI: Roomba 500/600 and Create 2 (opcode 136 is
// MAX with no data byte, IR "none" is 0, angle packet in degrees). The enum
// is the testbed file's (testbed/robot_model.hpp), so one type names it.
using testbed::Protocol;

// The interface's mode. SCI powers up Off and listens only for START.
enum class Mode { Off = 0, Passive = 1, Safe = 2, Full = 3 };

// "SCI" / "OI", as the noded's hello and the codec's messages spell it.
const char* to_string(Protocol p);
const char* to_string(Mode m);
// Parses "sci" / "oi" (case-insensitive); throws std::invalid_argument naming the text.
using testbed::parse_protocol;

namespace op {
constexpr std::uint8_t kReset = 7;  // OI only
constexpr std::uint8_t kStart = 128;
constexpr std::uint8_t kBaud = 129;
constexpr std::uint8_t kControl = 130;  // SCI: passive -> safe; OI: alias of SAFE
constexpr std::uint8_t kSafe = 131;
constexpr std::uint8_t kFull = 132;
constexpr std::uint8_t kPower = 133;
constexpr std::uint8_t kSpot = 134;
constexpr std::uint8_t kClean = 135;
constexpr std::uint8_t kMax = 136;
constexpr std::uint8_t kDrive = 137;
constexpr std::uint8_t kMotors = 138;
constexpr std::uint8_t kLeds = 139;
constexpr std::uint8_t kSong = 140;
constexpr std::uint8_t kPlay = 141;
constexpr std::uint8_t kSensors = 142;
constexpr std::uint8_t kForceSeekingDock = 143;   // SCI name; OI calls 143 SEEK DOCK
constexpr std::uint8_t kPwmMotors = 144;          // OI
constexpr std::uint8_t kDriveDirect = 145;        // OI: right, then left
constexpr std::uint8_t kDrivePwm = 146;           // OI
constexpr std::uint8_t kStream = 148;             // OI
constexpr std::uint8_t kQueryList = 149;          // OI
constexpr std::uint8_t kPauseResumeStream = 150;  // OI
constexpr std::uint8_t kStop = 173;               // OI: back to Off
}  // namespace op

// DRIVE special radii [SCI p.4].
constexpr std::int16_t kRadiusStraight = static_cast<std::int16_t>(-32768);  // 0x8000
constexpr std::int16_t kRadiusSpinCw = -1;
constexpr std::int16_t kRadiusSpinCcw = 1;
constexpr int kMaxVelocityMmS = 500;
constexpr int kMaxRadiusMm = 2000;

// The sensor id of an OI stream frame's header byte.
constexpr std::uint8_t kStreamHeader = 19;

// Physical constants per family [reference §4].
struct RobotGeometry {
  double wheelbase_mm;  // distance between the wheels
  double mm_per_count;  // encoder resolution (OI only; 0 when the robot has none)
  int default_baud;
};
RobotGeometry geometry_of(Protocol p);

// Baud code (BAUD command) <-> bits per second; code_of returns -1 for a rate
// that has no code.
int baud_of_code(int code);
int code_of_baud(int baud);

// Raised by command encoders for arguments the robot cannot accept
// (out-of-range velocity, a command the protocol lacks, ...).
class CommandError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

}  // namespace mint::roomba
