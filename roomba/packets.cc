#include "roomba/packets.hpp"

#include <array>

namespace mint::roomba {
namespace {

constexpr std::int32_t kS16Min = -32768, kS16Max = 32767, kU16Max = 65535;

// [OI600 pp.23-32; SCI pp.7-10; COI pp.17-21]. Ranges: what a robot can
// report; a value outside is a corrupted reply.
constexpr std::array<FieldInfo, 52> kFields = {{
    {7, "bumps and wheel drops", 1, false, 0, 31},
    {8, "wall", 1, false, 0, 1},
    {9, "cliff left", 1, false, 0, 1},
    {10, "cliff front left", 1, false, 0, 1},
    {11, "cliff front right", 1, false, 0, 1},
    {12, "cliff right", 1, false, 0, 1},
    {13, "virtual wall", 1, false, 0, 1},
    {14, "overcurrents", 1, false, 0, 31},
    {15, "dirt detect", 1, false, 0, 255},
    {16, "unused / dirt right", 1, false, 0, 255},
    {17, "infrared opcode", 1, false, 0, 255},
    {18, "buttons", 1, false, 0, 255},
    {19, "distance", 2, true, kS16Min, kS16Max},
    {20, "angle", 2, true, kS16Min, kS16Max},
    {21, "charging state", 1, false, 0, 5},
    {22, "voltage", 2, false, 0, kU16Max},
    {23, "current", 2, true, kS16Min, kS16Max},
    {24, "temperature", 1, true, -128, 127},
    {25, "battery charge", 2, false, 0, kU16Max},
    {26, "battery capacity", 2, false, 0, kU16Max},
    {27, "wall signal", 2, false, 0, 4095},
    {28, "cliff left signal", 2, false, 0, 4095},
    {29, "cliff front left signal", 2, false, 0, 4095},
    {30, "cliff front right signal", 2, false, 0, 4095},
    {31, "cliff right signal", 2, false, 0, 4095},
    {32, "cargo bay digital inputs", 1, false, 0, 255},
    {33, "cargo bay analog signal", 2, false, 0, 1023},
    {34, "charging sources available", 1, false, 0, 3},
    {35, "OI mode", 1, false, 0, 3},
    {36, "song number", 1, false, 0, 15},
    {37, "song playing", 1, false, 0, 1},
    {38, "number of stream packets", 1, false, 0, 108},
    {39, "requested velocity", 2, true, -500, 500},
    {40, "requested radius", 2, true, kS16Min, kS16Max},
    {41, "requested right velocity", 2, true, -500, 500},
    {42, "requested left velocity", 2, true, -500, 500},
    {43, "left encoder counts", 2, false, 0, kU16Max},
    {44, "right encoder counts", 2, false, 0, kU16Max},
    {45, "light bumper", 1, false, 0, 63},
    {46, "light bump left signal", 2, false, 0, 4095},
    {47, "light bump front left signal", 2, false, 0, 4095},
    {48, "light bump center left signal", 2, false, 0, 4095},
    {49, "light bump center right signal", 2, false, 0, 4095},
    {50, "light bump front right signal", 2, false, 0, 4095},
    {51, "light bump right signal", 2, false, 0, 4095},
    {52, "infrared opcode left", 1, false, 0, 255},
    {53, "infrared opcode right", 1, false, 0, 255},
    {54, "left motor current", 2, true, kS16Min, kS16Max},
    {55, "right motor current", 2, true, kS16Min, kS16Max},
    {56, "main brush motor current", 2, true, kS16Min, kS16Max},
    {57, "side brush motor current", 2, true, kS16Min, kS16Max},
    {58, "stasis", 1, false, 0, 3},
}};

struct Group {
  std::uint8_t id, first, last;
};
// [OI600 p.37]; SCI codes 0-3 are the first four.
constexpr std::array<Group, 11> kGroups = {{
    {0, 7, 26},
    {1, 7, 16},
    {2, 17, 20},
    {3, 21, 26},
    {4, 27, 34},
    {5, 35, 42},
    {6, 7, 42},
    {100, 7, 58},
    {101, 43, 58},
    {106, 46, 51},
    {107, 54, 58},
}};

const Group* find_group(Protocol p, std::uint8_t id) {
  if (p == Protocol::Sci && id > 3) return nullptr;
  for (const Group& g : kGroups)
    if (g.id == id) return &g;
  return nullptr;
}

}  // namespace

const FieldInfo* field_info(std::uint8_t id) {
  if (id < kFirstSinglePacket || id > kLastSinglePacket) return nullptr;
  return &kFields[id - kFirstSinglePacket];
}

bool is_valid_packet(Protocol p, std::uint8_t id) {
  if (find_group(p, id)) return true;
  return p == Protocol::Oi && field_info(id) != nullptr;
}

std::vector<std::uint8_t> packet_members(Protocol p, std::uint8_t id) {
  if (const Group* g = find_group(p, id)) {
    std::vector<std::uint8_t> ids;
    for (int i = g->first; i <= g->last; ++i) ids.push_back(static_cast<std::uint8_t>(i));
    return ids;
  }
  if (p == Protocol::Oi && field_info(id)) return {id};
  return {};
}

int packet_size(Protocol p, std::uint8_t id) {
  const auto members = packet_members(p, id);
  if (members.empty()) return -1;
  int size = 0;
  for (std::uint8_t m : members) size += field_info(m)->bytes;
  return size;
}

}  // namespace mint::roomba
