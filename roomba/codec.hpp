#pragma once
// Wire form of SCI and OI commands: encoders (what the driver sends), the
// command parser (what the virtual Roomba reads) and the OI stream frame
// codec. All multi-byte fields are big-endian.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "roomba/sensors.hpp"
#include "roomba/types.hpp"

namespace mint::roomba {

// Command encoders. Each validates its arguments and throws CommandError
// with a message naming the bad one; the "OI only" ones exist only on
// OI robots (a SCI robot would read their bytes as other commands).
namespace cmd {
Bytes start();
Bytes baud(int code);  // 0-11
Bytes control();       // SCI: passive -> safe
Bytes safe();
Bytes full();
Bytes power();
Bytes spot();
Bytes clean();
Bytes max();
// velocity -500..500 mm/s; radius -2000..2000 mm or kRadiusStraight.
Bytes drive(int velocity_mm_s, int radius_mm);
Bytes drive_straight(int velocity_mm_s);
// Turn in place; positive velocity with ccw=true turns counter-clockwise.
Bytes spin(int velocity_mm_s, bool ccw);
Bytes motors(bool main_brush, bool vacuum, bool side_brush);
Bytes leds(std::uint8_t led_bits, std::uint8_t power_color, std::uint8_t power_intensity);
struct Note {
  std::uint8_t pitch;     // MIDI note 31-127
  std::uint8_t duration;  // 1/64 s
};
Bytes song(int number, const std::vector<Note>& notes);  // number 0-15, 1-16 notes
Bytes play(int number);
Bytes sensors(Protocol p, int packet);  // packet valid for the protocol
Bytes force_seeking_dock();
// OI only.
Bytes reset();
Bytes stop();
Bytes drive_direct(int right_mm_s, int left_mm_s);       // each -500..500
Bytes stream(const std::vector<std::uint8_t>& packets);  // empty list stops the stream
Bytes query_list(const std::vector<std::uint8_t>& packets);
Bytes pause_resume_stream(bool resume);
}  // namespace cmd

// Number of data bytes that follow `opcode` before any variable part, or -1
// when the protocol has no such opcode.
int fixed_data_length(Protocol p, std::uint8_t opcode);

// One command read from the byte stream.
struct ParsedCommand {
  enum class Kind {
    Complete,  // opcode + all its data bytes
    Unknown,   // a byte that is no opcode of the protocol (dropped)
    Invalid,   // a command whose header makes no sense (e.g. song of 0 notes); its bytes are dropped
  };
  Kind kind = Kind::Complete;
  std::uint8_t opcode = 0;
  Bytes data;
  std::string error;  // why, for Unknown / Invalid
};

// Incremental parser of the command stream a robot receives. An incomplete
// command waits for its bytes, as the real interface does [OI600 p.21].
class CommandParser {
 public:
  explicit CommandParser(Protocol p) : protocol_(p) {}
  void feed(const std::uint8_t* data, std::size_t n, std::vector<ParsedCommand>& out);
  bool idle() const { return !in_command_; }  // no partial command pending
  void reset();

 private:
  void feed_byte(std::uint8_t b, std::vector<ParsedCommand>& out);
  Protocol protocol_;
  bool in_command_ = false;
  std::uint8_t opcode_ = 0;
  Bytes data_;
  std::size_t needed_ = 0;  // data bytes the command needs in total (known so far)
};

// Encodes an OI stream frame: [19][n][id][data]...[checksum].
Bytes encode_stream_frame(const std::vector<std::uint8_t>& packets, const SensorFrame& values);

// Incremental decoder of OI stream frames. Resynchronises on the header
// byte: a bad checksum, an unknown packet id or a frame whose contents do not
// add up to n is reported and skipped, never trusted.
class StreamParser {
 public:
  struct Event {
    bool ok = false;
    SensorFrame frame;  // values of a good frame
    std::string error;  // why a frame was rejected
  };
  void feed(const std::uint8_t* data, std::size_t n, std::vector<Event>& out);
  std::size_t skipped_bytes() const { return skipped_; }  // garbage between frames

 private:
  void parse_buffer(std::vector<Event>& out);
  Bytes buf_;
  std::size_t skipped_ = 0;
};

}  // namespace mint::roomba
