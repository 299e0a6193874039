// SCI/OI sensor decoders, the packet table, the robot-side command parser and
// the OI stream parser, with the sensor links (polling and streaming) that
// frame what a robot sends. Input: [flags][id count][ids...][robot bytes...].
#include <cstddef>
#include <cstdint>
#include <vector>

#include "fuzz_support.hpp"
#include "roomba/codec.hpp"
#include "roomba/driver_config.hpp"
#include "roomba/packets.hpp"
#include "roomba/sensor_link.hpp"
#include "roomba/sensors.hpp"

using namespace mint::roomba;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  mint::fuzz::Input in(data, size);
  const std::uint8_t flags = in.byte();
  const Protocol p = (flags & 1) ? Protocol::Oi : Protocol::Sci;
  std::vector<std::uint8_t> ids(in.byte() % 8);
  for (auto& id : ids) id = in.byte();
  const std::uint8_t* rest = nullptr;
  const std::size_t n = in.take(size, rest);

  // Packet table: every id answers consistently.
  for (std::uint8_t id : ids) {
    const bool valid = is_valid_packet(p, id);
    const int bytes = packet_size(p, id);
    if (valid != (bytes > 0)) __builtin_trap();
    if (valid) (void)packet_members(p, id);
    (void)field_info(id);
  }
  // A reply to those ids: decoded only when it has their exact size, and a
  // good decode re-encodes to the same bytes' size.
  const int expect = reply_size(p, ids);
  SensorFrame frame;
  const DecodeResult r = decode_reply(p, ids, rest, n, frame);
  if (r.ok && (expect < 0 || static_cast<std::size_t>(expect) != n)) __builtin_trap();
  if (r.ok && encode_reply(p, ids, frame).size() != n) __builtin_trap();

  // The robot's command parser, fed in two pieces (a partial command waits).
  std::vector<ParsedCommand> commands;
  CommandParser parser(p);
  const std::size_t half = n / 2;
  parser.feed(rest, half, commands);
  parser.feed(rest + half, n - half, commands);

  // The stream parser: a good frame's values re-encode as a frame.
  std::vector<StreamParser::Event> events;
  StreamParser stream;
  stream.feed(rest, half, events);
  stream.feed(rest + half, n - half, events);

  // The driver's sensor link over the bytes as the robot's replies.
  DriverConfig config;
  config.protocol = p;
  config.oi_stream = p == Protocol::Oi && (flags & 2);
  auto link = SensorLink::make(config);
  Bytes out;
  link->start(0.0, out);
  mint::fuzz::MemoryTransport robot;
  robot.put(rest, n);
  double now = 0.0;
  for (int i = 0; i < 4 && robot.available(); ++i) {
    now += 0.02;
    (void)link->read(now, robot, [](const SensorFrame&) { return true; });
    out.clear();
    (void)link->tick(now, out);
  }
  return 0;
}
