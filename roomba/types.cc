#include "roomba/types.hpp"

#include <algorithm>
#include <array>
#include <cctype>

namespace mint::roomba {

const char* to_string(Protocol p) { return p == Protocol::Sci ? "SCI" : "OI"; }

const char* to_string(Mode m) {
  switch (m) {
    case Mode::Off:
      return "off";
    case Mode::Passive:
      return "passive";
    case Mode::Safe:
      return "safe";
    case Mode::Full:
      return "full";
  }
  return "unknown";
}

RobotGeometry geometry_of(Protocol p) {
  if (p == Protocol::Sci) return {testbed::nominal_wheelbase_mm(p), 0.0, 57600};
  return {testbed::nominal_wheelbase_mm(p), 3.14159265358979323846 * 72.0 / 508.8, 115200};
}

namespace {
constexpr std::array<int, 12> kBaudRates = {300,   600,   1200,  2400,  4800,  9600,
                                            14400, 19200, 28800, 38400, 57600, 115200};
}

int baud_of_code(int code) {
  if (code < 0 || code >= static_cast<int>(kBaudRates.size())) return -1;
  return kBaudRates[static_cast<std::size_t>(code)];
}

int code_of_baud(int baud) {
  for (std::size_t i = 0; i < kBaudRates.size(); ++i)
    if (kBaudRates[i] == baud) return static_cast<int>(i);
  return -1;
}

}  // namespace mint::roomba
