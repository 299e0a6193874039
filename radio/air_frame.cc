#include "radio/air_frame.hpp"

#include <cstring>
#include <stdexcept>

namespace mint::radio {
namespace {

constexpr char kMagic[4] = {'M', 'R', 'F', '1'};

void put_u32(std::string& out, uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}
void put_u64(std::string& out, uint64_t v) {
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}
uint32_t get_u32(const unsigned char* p) {
  uint32_t v = 0;
  for (int i = 3; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}
uint64_t get_u64(const unsigned char* p) {
  uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}
// Signed addresses travel as their bit pattern (memcpy: no
// implementation-defined conversions).
uint32_t to_wire(int32_t v) {
  uint32_t u;
  std::memcpy(&u, &v, sizeof u);
  return u;
}
int32_t from_wire(uint32_t u) {
  int32_t v;
  std::memcpy(&v, &u, sizeof v);
  return v;
}

}  // namespace

std::string encode_air_frame(const AirFrame& frame) {
  if (frame.payload.size() > kMaxAirPayloadBytes)
    throw std::invalid_argument("radio frame payload of " + std::to_string(frame.payload.size()) + " bytes exceeds " +
                                std::to_string(kMaxAirPayloadBytes));
  std::string out(kMagic, sizeof kMagic);
  out.push_back(static_cast<char>(frame.kind));
  out.append(3, '\0');
  put_u64(out, frame.experiment_id);
  put_u32(out, to_wire(frame.src_mac));
  put_u32(out, to_wire(frame.dst_mac));
  put_u32(out, frame.seq);
  put_u32(out, static_cast<uint32_t>(frame.payload.size()));
  out += frame.payload;
  return out;
}

std::optional<AirFrame> decode_air_frame(const void* data, size_t size, std::string* why) {
  auto reject = [&](const char* reason) -> std::optional<AirFrame> {
    if (why) *why = reason;
    return std::nullopt;
  };
  const auto* p = static_cast<const unsigned char*>(data);
  if (size < kAirHeaderBytes) return reject("shorter than a frame header");
  if (std::memcmp(p, kMagic, sizeof kMagic) != 0) return reject("not a MiNT radio frame (magic)");
  AirFrame f;
  if (p[4] != static_cast<uint8_t>(AirFrameKind::Data) && p[4] != static_cast<uint8_t>(AirFrameKind::Ack))
    return reject("unknown frame kind");
  f.kind = static_cast<AirFrameKind>(p[4]);
  if (p[5] || p[6] || p[7]) return reject("reserved bytes not zero");
  f.experiment_id = get_u64(p + 8);
  f.src_mac = from_wire(get_u32(p + 16));
  f.dst_mac = from_wire(get_u32(p + 20));
  f.seq = get_u32(p + 24);
  const uint32_t length = get_u32(p + 28);
  if (length != size - kAirHeaderBytes) return reject("payload length does not match the datagram");
  if (f.kind == AirFrameKind::Ack && length != 0) return reject("acknowledgement with a payload");
  if (f.src_mac < 0) return reject("negative source address");
  f.payload.assign(reinterpret_cast<const char*>(p + kAirHeaderBytes), length);
  return f;
}

}  // namespace mint::radio
