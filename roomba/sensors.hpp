#pragma once
// Sensor values and their wire form. The decoder never trusts its input: a
// reply of the wrong length, an unknown packet or a value outside its field's
// range is reported (DecodeResult::error names what was wrong) and nothing is
// written to the frame.
#include <array>
#include <bitset>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "roomba/packets.hpp"
#include "roomba/types.hpp"

namespace mint::roomba {

// Values of single packets (ids 7-58), each present or not.
class SensorFrame {
 public:
  bool has(std::uint8_t id) const;
  // The value, or std::nullopt when absent (or not a single packet id).
  std::optional<std::int32_t> find(std::uint8_t id) const;
  // The value, or `fallback` when absent.
  std::int32_t get_or(std::uint8_t id, std::int32_t fallback) const;
  // Stores a value; throws std::out_of_range for an id that is not a single
  // packet or a value outside the field's range.
  void set(std::uint8_t id, std::int32_t value);
  void clear();

 private:
  std::array<std::int32_t, kLastSinglePacket + 1> values_{};
  std::bitset<kLastSinglePacket + 1> present_;
};

struct DecodeResult {
  bool ok = false;
  std::string error;  // empty when ok
  explicit operator bool() const { return ok; }
};

// Bytes of the reply to a SENSORS (one id) or QUERY_LIST (several ids)
// request, or -1 when any id is invalid for the protocol.
int reply_size(Protocol p, const std::vector<std::uint8_t>& ids);

// Decodes a reply to `ids` from exactly `n` bytes into `out` (members are
// added; other values stay). On error `out` is untouched.
DecodeResult decode_reply(Protocol p, const std::vector<std::uint8_t>& ids, const std::uint8_t* data, std::size_t n,
                          SensorFrame& out);

// The reply a robot sends for `ids`; absent values are sent as 0. Throws
// std::invalid_argument for an id the protocol lacks.
Bytes encode_reply(Protocol p, const std::vector<std::uint8_t>& ids, const SensorFrame& values);

// Clamps a value into the range of single packet `id` (the robot saturates
// its counters rather than wrapping them).
std::int32_t saturate(std::uint8_t id, double value);

}  // namespace mint::roomba
