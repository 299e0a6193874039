#pragma once
// The sensor packet table: every single packet id with its size, signedness
// and valid range, and the group packets made of them. One table serves both
// directions (the driver decodes with it, the virtual Roomba encodes with it).
//
// SCI sensor codes 0-3 have exactly the layout of OI groups 0-3 (ids 7-26),
// so both protocols share one id space; what differs is which ids exist and
// what some values mean (SCI angle in mm of wheel difference, OI in degrees).
#include <cstdint>
#include <vector>

#include "roomba/types.hpp"

namespace mint::roomba {

constexpr std::uint8_t kFirstSinglePacket = 7;
constexpr std::uint8_t kLastSinglePacket = 58;

// Well-known single packet ids.
namespace pkt {
constexpr std::uint8_t kBumpsWheelDrops = 7;
constexpr std::uint8_t kWall = 8;
constexpr std::uint8_t kCliffLeft = 9;
constexpr std::uint8_t kCliffFrontLeft = 10;
constexpr std::uint8_t kCliffFrontRight = 11;
constexpr std::uint8_t kCliffRight = 12;
constexpr std::uint8_t kVirtualWall = 13;
constexpr std::uint8_t kOvercurrents = 14;
constexpr std::uint8_t kIrOpcode = 17;
constexpr std::uint8_t kButtons = 18;
constexpr std::uint8_t kDistance = 19;
constexpr std::uint8_t kAngle = 20;
constexpr std::uint8_t kChargingState = 21;
constexpr std::uint8_t kVoltage = 22;
constexpr std::uint8_t kCurrent = 23;
constexpr std::uint8_t kTemperature = 24;
constexpr std::uint8_t kCharge = 25;
constexpr std::uint8_t kCapacity = 26;
constexpr std::uint8_t kOiMode = 35;
constexpr std::uint8_t kStreamPackets = 38;
constexpr std::uint8_t kRequestedVelocity = 39;
constexpr std::uint8_t kRequestedRadius = 40;
constexpr std::uint8_t kRequestedRightVelocity = 41;
constexpr std::uint8_t kRequestedLeftVelocity = 42;
constexpr std::uint8_t kLeftEncoder = 43;
constexpr std::uint8_t kRightEncoder = 44;
}  // namespace pkt

// Bits of packet 7 (bumps and wheel drops).
constexpr std::uint8_t kBumpRight = 0x01;
constexpr std::uint8_t kBumpLeft = 0x02;
constexpr std::uint8_t kWheelDropRight = 0x04;
constexpr std::uint8_t kWheelDropLeft = 0x08;
constexpr std::uint8_t kWheelDropCaster = 0x10;  // SCI only

struct FieldInfo {
  std::uint8_t id;
  const char* name;
  std::uint8_t bytes;  // 1 or 2, big-endian
  bool is_signed;
  std::int32_t min;  // valid range of the decoded value
  std::int32_t max;
};

// The single packet `id` (7-58), or nullptr.
const FieldInfo* field_info(std::uint8_t id);

// True if `id` may be requested from a robot speaking `p` (SCI: 0-3; OI:
// groups 0-6, 100, 101, 106, 107 and single packets 7-58).
bool is_valid_packet(Protocol p, std::uint8_t id);

// The single packets a request for `id` returns, in wire order; empty when
// the protocol has no such packet.
std::vector<std::uint8_t> packet_members(Protocol p, std::uint8_t id);

// Bytes of the reply to `id`, or -1 when the protocol has no such packet.
int packet_size(Protocol p, std::uint8_t id);

}  // namespace mint::roomba
