#include "roomba/codec.hpp"

#include <string>

namespace mint::roomba {
namespace {

void put_s16(Bytes& out, int v) {
  const auto raw = static_cast<std::uint16_t>(static_cast<std::int16_t>(v));
  out.push_back(static_cast<std::uint8_t>(raw >> 8));
  out.push_back(static_cast<std::uint8_t>(raw & 0xff));
}

void check_range(const char* what, int v, int lo, int hi) {
  if (v < lo || v > hi)
    throw CommandError(std::string(what) + " " + std::to_string(v) + " is outside [" + std::to_string(lo) + ", " +
                       std::to_string(hi) + "]");
}

Bytes packet_list(std::uint8_t opcode, const std::vector<std::uint8_t>& packets) {
  if (packets.size() > 255) throw CommandError("packet list of " + std::to_string(packets.size()) + " ids is too long");
  Bytes out{opcode, static_cast<std::uint8_t>(packets.size())};
  for (std::uint8_t id : packets) {
    if (!is_valid_packet(Protocol::Oi, id)) throw CommandError("OI has no sensor packet " + std::to_string(id));
    out.push_back(id);
  }
  return out;
}

constexpr int kSongMaxNotes = 16;
constexpr int kSongMaxNumber = 15;

}  // namespace

namespace cmd {
Bytes start() { return {op::kStart}; }
Bytes baud(int code) {
  check_range("baud code", code, 0, 11);
  return {op::kBaud, static_cast<std::uint8_t>(code)};
}
Bytes control() { return {op::kControl}; }
Bytes safe() { return {op::kSafe}; }
Bytes full() { return {op::kFull}; }
Bytes power() { return {op::kPower}; }
Bytes spot() { return {op::kSpot}; }
Bytes clean() { return {op::kClean}; }
Bytes max() { return {op::kMax}; }

Bytes drive(int velocity_mm_s, int radius_mm) {
  check_range("drive velocity (mm/s)", velocity_mm_s, -kMaxVelocityMmS, kMaxVelocityMmS);
  if (radius_mm != kRadiusStraight && radius_mm != 0x8000)
    check_range("drive radius (mm)", radius_mm, -kMaxRadiusMm, kMaxRadiusMm);
  if (radius_mm == 0) throw CommandError("drive radius 0 is undefined (use kRadiusStraight or a spin)");
  Bytes out{op::kDrive};
  put_s16(out, velocity_mm_s);
  put_s16(out, radius_mm == 0x8000 ? kRadiusStraight : radius_mm);
  return out;
}
Bytes drive_straight(int velocity_mm_s) { return drive(velocity_mm_s, kRadiusStraight); }
Bytes spin(int velocity_mm_s, bool ccw) { return drive(velocity_mm_s, ccw ? kRadiusSpinCcw : kRadiusSpinCw); }

Bytes motors(bool main_brush, bool vacuum, bool side_brush) {
  return {op::kMotors, static_cast<std::uint8_t>((main_brush ? 4 : 0) | (vacuum ? 2 : 0) | (side_brush ? 1 : 0))};
}
Bytes leds(std::uint8_t led_bits, std::uint8_t power_color, std::uint8_t power_intensity) {
  return {op::kLeds, led_bits, power_color, power_intensity};
}
Bytes song(int number, const std::vector<Note>& notes) {
  check_range("song number", number, 0, kSongMaxNumber);
  check_range("song length (notes)", static_cast<int>(notes.size()), 1, kSongMaxNotes);
  Bytes out{op::kSong, static_cast<std::uint8_t>(number), static_cast<std::uint8_t>(notes.size())};
  for (const Note& n : notes) {
    check_range("song note", n.pitch, 31, 127);
    out.push_back(n.pitch);
    out.push_back(n.duration);
  }
  return out;
}
Bytes play(int number) {
  check_range("song number", number, 0, kSongMaxNumber);
  return {op::kPlay, static_cast<std::uint8_t>(number)};
}
Bytes sensors(Protocol p, int packet) {
  check_range("sensor packet", packet, 0, 255);
  if (!is_valid_packet(p, static_cast<std::uint8_t>(packet)))
    throw CommandError(std::string(to_string(p)) + " has no sensor packet " + std::to_string(packet));
  return {op::kSensors, static_cast<std::uint8_t>(packet)};
}
Bytes force_seeking_dock() { return {op::kForceSeekingDock}; }

Bytes reset() { return {op::kReset}; }
Bytes stop() { return {op::kStop}; }
Bytes drive_direct(int right_mm_s, int left_mm_s) {
  check_range("right wheel velocity (mm/s)", right_mm_s, -kMaxVelocityMmS, kMaxVelocityMmS);
  check_range("left wheel velocity (mm/s)", left_mm_s, -kMaxVelocityMmS, kMaxVelocityMmS);
  Bytes out{op::kDriveDirect};
  put_s16(out, right_mm_s);
  put_s16(out, left_mm_s);
  return out;
}
Bytes stream(const std::vector<std::uint8_t>& packets) { return packet_list(op::kStream, packets); }
Bytes query_list(const std::vector<std::uint8_t>& packets) { return packet_list(op::kQueryList, packets); }
Bytes pause_resume_stream(bool resume) { return {op::kPauseResumeStream, static_cast<std::uint8_t>(resume ? 1 : 0)}; }
}  // namespace cmd

int fixed_data_length(Protocol p, std::uint8_t opcode) {
  switch (opcode) {  // common to SCI and OI [SCI pp.3-6; OI600 pp.8-22]
    case op::kStart:
    case op::kControl:
    case op::kSafe:
    case op::kFull:
    case op::kPower:
    case op::kSpot:
    case op::kClean:
    case op::kMax:
    case op::kForceSeekingDock:
      return 0;
    case op::kBaud:
    case op::kMotors:
    case op::kPlay:
    case op::kSensors:
      return 1;
    case op::kSong:
      return 2;  // + 2 per note
    case op::kLeds:
      return 3;
    case op::kDrive:
      return 4;
    default:
      break;
  }
  if (p == Protocol::Sci) return -1;
  switch (opcode) {  // OI only
    case op::kReset:
    case op::kStop:
      return 0;
    case op::kStream:
    case op::kQueryList:
      return 1;  // + 1 per packet id
    case op::kPauseResumeStream:
      return 1;
    case 165:
      return 1;  // buttons
    case 162:
      return 2;  // scheduling LEDs
    case 168:
      return 3;  // set day/time
    case op::kPwmMotors:
      return 3;
    case 163:
    case 164:
      return 4;  // digit LEDs raw / ASCII
    case op::kDriveDirect:
    case op::kDrivePwm:
      return 4;
    case 167:
      return 15;  // schedule
    default:
      return -1;
  }
}

void CommandParser::reset() {
  in_command_ = false;
  data_.clear();
  needed_ = 0;
}

void CommandParser::feed(const std::uint8_t* data, std::size_t n, std::vector<ParsedCommand>& out) {
  for (std::size_t i = 0; i < n; ++i) feed_byte(data[i], out);
}

void CommandParser::feed_byte(std::uint8_t b, std::vector<ParsedCommand>& out) {
  if (!in_command_) {
    const int len = fixed_data_length(protocol_, b);
    if (len < 0) {
      out.push_back({ParsedCommand::Kind::Unknown,
                     b,
                     {},
                     "byte " + std::to_string(b) + " is no " + to_string(protocol_) + " opcode"});
      return;
    }
    opcode_ = b;
    data_.clear();
    needed_ = static_cast<std::size_t>(len);
    in_command_ = true;
  } else {
    data_.push_back(b);
    // The header of a variable-length command tells how much more follows.
    if (opcode_ == op::kSong && data_.size() == 2) {
      if (data_[0] > kSongMaxNumber || data_[1] < 1 || data_[1] > kSongMaxNotes) {
        out.push_back({ParsedCommand::Kind::Invalid, opcode_, data_,
                       "song " + std::to_string(data_[0]) + " with " + std::to_string(data_[1]) + " notes"});
        reset();
        return;
      }
      needed_ = 2 + 2 * static_cast<std::size_t>(data_[1]);
    } else if ((opcode_ == op::kStream || opcode_ == op::kQueryList) && data_.size() == 1) {
      needed_ = 1 + static_cast<std::size_t>(data_[0]);
    }
  }
  if (data_.size() >= needed_) {
    out.push_back({ParsedCommand::Kind::Complete, opcode_, data_, {}});
    reset();
  }
}

Bytes encode_stream_frame(const std::vector<std::uint8_t>& packets, const SensorFrame& values) {
  Bytes body;
  for (std::uint8_t id : packets) {
    body.push_back(id);
    const Bytes data = encode_reply(Protocol::Oi, {id}, values);
    body.insert(body.end(), data.begin(), data.end());
  }
  if (body.size() > 255) throw CommandError("stream frame of " + std::to_string(body.size()) + " bytes is too long");
  Bytes frame;
  frame.reserve(body.size() + 3);
  frame.push_back(kStreamHeader);
  frame.push_back(static_cast<std::uint8_t>(body.size()));
  for (std::uint8_t b : body) frame.push_back(b);
  unsigned sum = 0;
  for (std::uint8_t b : frame) sum += b;
  frame.push_back(static_cast<std::uint8_t>((256 - (sum & 0xff)) & 0xff));  // header included [OI600 p.22]
  return frame;
}

void StreamParser::feed(const std::uint8_t* data, std::size_t n, std::vector<Event>& out) {
  buf_.insert(buf_.end(), data, data + n);
  parse_buffer(out);
}

void StreamParser::parse_buffer(std::vector<Event>& out) {
  std::size_t pos = 0;
  while (true) {
    while (pos < buf_.size() && buf_[pos] != kStreamHeader) {
      ++pos;
      ++skipped_;
    }
    if (buf_.size() - pos < 2) break;
    const std::size_t n = buf_[pos + 1];
    if (buf_.size() - pos < n + 3) break;  // wait for the rest of the frame
    const std::uint8_t* frame = &buf_[pos];
    unsigned sum = 0;
    for (std::size_t i = 0; i < n + 3; ++i) sum += frame[i];
    Event ev;
    if ((sum & 0xff) != 0) {
      ev.error = "stream frame checksum mismatch (sum " + std::to_string(sum & 0xff) + ")";
    } else {
      // Body: id, data, id, data, ... exactly n bytes.
      std::size_t i = 0;
      SensorFrame values;
      while (i < n) {
        const std::uint8_t id = frame[2 + i];
        const int size = packet_size(Protocol::Oi, id);
        if (size < 0) {
          ev.error = "stream frame names unknown packet " + std::to_string(id);
          break;
        }
        if (i + 1 + static_cast<std::size_t>(size) > n) {
          ev.error = "stream frame packet " + std::to_string(id) + " overruns the frame";
          break;
        }
        const DecodeResult r =
            decode_reply(Protocol::Oi, {id}, frame + 2 + i + 1, static_cast<std::size_t>(size), values);
        if (!r) {
          ev.error = "stream frame: " + r.error;
          break;
        }
        i += 1 + static_cast<std::size_t>(size);
      }
      if (ev.error.empty()) {
        ev.ok = true;
        ev.frame = values;
      }
    }
    if (ev.ok) {
      pos += n + 3;
    } else {
      ++pos;  // a false header: resynchronise on the next 19
      ++skipped_;
    }
    out.push_back(std::move(ev));
  }
  buf_.erase(buf_.begin(), buf_.begin() + static_cast<std::ptrdiff_t>(pos));
}

}  // namespace mint::roomba
