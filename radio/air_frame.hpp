#pragma once
// What radio daemons send each other over the air: one UDP datagram per
// frame, a fixed little-endian header and ns-2's packet as the payload.
//
//   offset  size  field
//        0     4  magic "MRF1" (format version 1)
//        4     1  kind: 1 data, 2 acknowledgement
//        5     3  zero
//        8     8  experiment id (frames of other experiments are dropped)
//       16     4  source MAC address (the ns node's), signed
//       20     4  destination MAC address, -1 for broadcast
//       24     4  sequence number (per sender; an acknowledgement echoes it)
//       28     4  payload length
//       32     n  payload (ns-2's packet headers; empty in an acknowledgement)
//
// Every datagram is broadcast on the interface: the medium is shared, as
// 802.11's is, and receivers filter by address.
#include <cstdint>
#include <optional>
#include <string>

namespace mint::radio {

constexpr int32_t kBroadcastMac = -1;
constexpr size_t kAirHeaderBytes = 32;
constexpr size_t kMaxAirPayloadBytes = 60000;  // below UDP's 65507

enum class AirFrameKind : uint8_t { Data = 1, Ack = 2 };

struct AirFrame {
  AirFrameKind kind = AirFrameKind::Data;
  uint64_t experiment_id = 0;
  int32_t src_mac = 0;
  int32_t dst_mac = kBroadcastMac;
  uint32_t seq = 0;
  std::string payload;
};

std::string encode_air_frame(const AirFrame& frame);

// The frame, or nullopt with *why saying what was wrong (short, for logs
// and counters): not a frame of ours, a truncated one, a bad kind...
std::optional<AirFrame> decode_air_frame(const void* data, size_t size, std::string* why);

}  // namespace mint::radio
