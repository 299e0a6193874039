#include "roomba/sensors.hpp"

#include <cmath>
#include <stdexcept>

namespace mint::roomba {

bool SensorFrame::has(std::uint8_t id) const { return id <= kLastSinglePacket && present_[id]; }

std::optional<std::int32_t> SensorFrame::find(std::uint8_t id) const {
  if (!has(id)) return std::nullopt;
  return values_[id];
}

std::int32_t SensorFrame::get_or(std::uint8_t id, std::int32_t fallback) const {
  return has(id) ? values_[id] : fallback;
}

void SensorFrame::set(std::uint8_t id, std::int32_t value) {
  const FieldInfo* f = field_info(id);
  if (!f) throw std::out_of_range("sensor packet " + std::to_string(id) + " is not a single packet");
  if (value < f->min || value > f->max)
    throw std::out_of_range(std::string("sensor value ") + std::to_string(value) + " out of range for " + f->name);
  values_[id] = value;
  present_[id] = true;
}

void SensorFrame::clear() { present_.reset(); }

int reply_size(Protocol p, const std::vector<std::uint8_t>& ids) {
  int total = 0;
  for (std::uint8_t id : ids) {
    const int size = packet_size(p, id);
    if (size < 0) return -1;
    total += size;
  }
  return total;
}

DecodeResult decode_reply(Protocol p, const std::vector<std::uint8_t>& ids, const std::uint8_t* data, std::size_t n,
                          SensorFrame& out) {
  DecodeResult r;
  const int expected = reply_size(p, ids);
  if (expected < 0) {
    r.error = std::string("request names a packet that ") + to_string(p) + " does not have";
    return r;
  }
  if (n != static_cast<std::size_t>(expected)) {
    r.error = "reply has " + std::to_string(n) + " bytes, expected " + std::to_string(expected);
    return r;
  }
  SensorFrame decoded = out;
  std::size_t pos = 0;
  for (std::uint8_t id : ids) {
    for (std::uint8_t m : packet_members(p, id)) {
      const FieldInfo* f = field_info(m);
      std::int32_t v = data[pos];
      if (f->bytes == 2) v = (v << 8) | data[pos + 1];
      if (f->is_signed) v = f->bytes == 2 ? static_cast<std::int16_t>(v) : static_cast<std::int8_t>(v);
      pos += f->bytes;
      if (v < f->min || v > f->max) {
        r.error = std::string(f->name) + " (packet " + std::to_string(m) + ") = " + std::to_string(v) +
                  " is out of range [" + std::to_string(f->min) + ", " + std::to_string(f->max) + "]";
        return r;
      }
      decoded.set(m, v);
    }
  }
  out = decoded;
  r.ok = true;
  return r;
}

Bytes encode_reply(Protocol p, const std::vector<std::uint8_t>& ids, const SensorFrame& values) {
  Bytes out;
  for (std::uint8_t id : ids) {
    const auto members = packet_members(p, id);
    if (members.empty())
      throw std::invalid_argument(std::string(to_string(p)) + " has no sensor packet " + std::to_string(id));
    for (std::uint8_t m : members) {
      const FieldInfo* f = field_info(m);
      const auto raw = static_cast<std::uint16_t>(values.get_or(m, 0));
      if (f->bytes == 2) out.push_back(static_cast<std::uint8_t>(raw >> 8));
      out.push_back(static_cast<std::uint8_t>(raw & 0xff));
    }
  }
  return out;
}

std::int32_t saturate(std::uint8_t id, double value) {
  const FieldInfo* f = field_info(id);
  if (!f) throw std::out_of_range("sensor packet " + std::to_string(id) + " is not a single packet");
  if (!(value >= f->min)) return f->min;  // also catches NaN
  if (value > f->max) return f->max;
  return static_cast<std::int32_t>(value);
}

}  // namespace mint::roomba
