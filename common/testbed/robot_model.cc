#include "testbed/robot_model.hpp"

#include <algorithm>
#include <cctype>
#include <stdexcept>

namespace mint::testbed {

const char* protocol_name(Protocol p) { return p == Protocol::Sci ? "sci" : "oi"; }

Protocol parse_protocol(const std::string& text) {
  std::string lower = text;
  std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
  if (lower == "sci") return Protocol::Sci;
  if (lower == "oi") return Protocol::Oi;
  throw std::invalid_argument("unknown Roomba protocol '" + text + "' (expected sci or oi)");
}

}  // namespace mint::testbed
