// Decoding hand-made sensor replies and OI stream frames, corrupt ones included.
#include <cppunit/extensions/HelperMacros.h>

#include "roomba/codec.hpp"
#include "roomba/sensors.hpp"

using namespace mint::roomba;

class SensorsTest : public CppUnit::TestFixture {
  CPPUNIT_TEST_SUITE(SensorsTest);
  CPPUNIT_TEST(decodes_sci_packet_2);
  CPPUNIT_TEST(decodes_sci_packet_0_fields_big_endian);
  CPPUNIT_TEST(rejects_short_and_long_replies);
  CPPUNIT_TEST(rejects_out_of_range_values);
  CPPUNIT_TEST(decodes_oi_query_list);
  CPPUNIT_TEST(encode_decode_round_trip);
  CPPUNIT_TEST(stream_frame_reference_example);
  CPPUNIT_TEST(stream_rejects_bad_checksum_and_resyncs);
  CPPUNIT_TEST(stream_rejects_unknown_id_and_overrun);
  CPPUNIT_TEST(stream_frame_split_across_reads);
  CPPUNIT_TEST_SUITE_END();

 public:
  void decodes_sci_packet_2() {
    // remote none, buttons clean, distance -2 mm, angle 300 (mm of wheel difference).
    const Bytes reply = {255, 0x02, 0xFF, 0xFE, 0x01, 0x2C};
    SensorFrame f;
    CPPUNIT_ASSERT(decode_reply(Protocol::Sci, {2}, reply.data(), reply.size(), f).ok);
    CPPUNIT_ASSERT_EQUAL(255, *f.find(pkt::kIrOpcode));
    CPPUNIT_ASSERT_EQUAL(2, *f.find(pkt::kButtons));
    CPPUNIT_ASSERT_EQUAL(-2, *f.find(pkt::kDistance));
    CPPUNIT_ASSERT_EQUAL(300, *f.find(pkt::kAngle));
    CPPUNIT_ASSERT(!f.has(pkt::kVoltage));
  }

  void decodes_sci_packet_0_fields_big_endian() {
    Bytes reply(26, 0);
    reply[0] = kBumpLeft | kWheelDropCaster;
    reply[10] = 255;
    reply[12] = 0x01;
    reply[13] = 0x00;  // distance 256
    reply[16] = 2;     // charging
    reply[17] = 0x3A;
    reply[18] = 0x98;  // 15000 mV
    reply[19] = 0xFC;
    reply[20] = 0x18;  // -1000 mA
    reply[21] = 0xEC;  // -20 C
    reply[24] = 0x0B;
    reply[25] = 0xB8;  // capacity 3000 mAh
    SensorFrame f;
    const DecodeResult r = decode_reply(Protocol::Sci, {0}, reply.data(), reply.size(), f);
    CPPUNIT_ASSERT_MESSAGE(r.error, r.ok);
    CPPUNIT_ASSERT_EQUAL(0x12, *f.find(pkt::kBumpsWheelDrops));
    CPPUNIT_ASSERT_EQUAL(256, *f.find(pkt::kDistance));
    CPPUNIT_ASSERT_EQUAL(15000, *f.find(pkt::kVoltage));
    CPPUNIT_ASSERT_EQUAL(-1000, *f.find(pkt::kCurrent));
    CPPUNIT_ASSERT_EQUAL(-20, *f.find(pkt::kTemperature));
    CPPUNIT_ASSERT_EQUAL(3000, *f.find(pkt::kCapacity));
  }

  void rejects_short_and_long_replies() {
    const Bytes reply = {255, 0, 0, 0, 0, 0, 0};
    SensorFrame f;
    f.set(pkt::kDistance, 7);
    DecodeResult r = decode_reply(Protocol::Sci, {2}, reply.data(), 5, f);
    CPPUNIT_ASSERT(!r.ok);
    CPPUNIT_ASSERT(r.error.find("5 bytes") != std::string::npos);
    r = decode_reply(Protocol::Sci, {2}, reply.data(), 7, f);
    CPPUNIT_ASSERT(!r.ok);
    CPPUNIT_ASSERT_EQUAL(7, *f.find(pkt::kDistance));           // untouched on error
    r = decode_reply(Protocol::Sci, {19}, reply.data(), 2, f);  // SCI has no packet 19
    CPPUNIT_ASSERT(!r.ok);
  }

  void rejects_out_of_range_values() {
    Bytes reply(10, 0);
    reply[0] = 9;  // charging state 9 does not exist
    SensorFrame f;
    DecodeResult r = decode_reply(Protocol::Sci, {3}, reply.data(), reply.size(), f);
    CPPUNIT_ASSERT(!r.ok);
    CPPUNIT_ASSERT(r.error.find("charging state") != std::string::npos);
    const Bytes mode = {7};  // OI mode 0-3 only
    r = decode_reply(Protocol::Oi, {35}, mode.data(), mode.size(), f);
    CPPUNIT_ASSERT(!r.ok);
    CPPUNIT_ASSERT(!f.has(pkt::kOiMode));
  }

  void decodes_oi_query_list() {
    const Bytes reply = {0x01, 3, 0xFF, 0xFF, 0x12, 0x34};  // bump right, full mode, encoders
    SensorFrame f;
    const DecodeResult r = decode_reply(Protocol::Oi, {7, 35, 43, 44}, reply.data(), reply.size(), f);
    CPPUNIT_ASSERT_MESSAGE(r.error, r.ok);
    CPPUNIT_ASSERT_EQUAL(1, *f.find(pkt::kBumpsWheelDrops));
    CPPUNIT_ASSERT_EQUAL(3, *f.find(pkt::kOiMode));
    CPPUNIT_ASSERT_EQUAL(65535, *f.find(pkt::kLeftEncoder));
    CPPUNIT_ASSERT_EQUAL(0x1234, *f.find(pkt::kRightEncoder));
  }

  void encode_decode_round_trip() {
    SensorFrame in;
    in.set(pkt::kDistance, -32768);
    in.set(pkt::kAngle, 32767);
    in.set(pkt::kVoltage, 65535);
    in.set(pkt::kTemperature, -128);
    in.set(pkt::kRequestedVelocity, -500);
    in.set(58, 3);
    const Bytes wire = encode_reply(Protocol::Oi, {100}, in);
    CPPUNIT_ASSERT_EQUAL(std::size_t{80}, wire.size());
    SensorFrame out;
    CPPUNIT_ASSERT(decode_reply(Protocol::Oi, {100}, wire.data(), wire.size(), out).ok);
    for (int id = kFirstSinglePacket; id <= kLastSinglePacket; ++id)
      CPPUNIT_ASSERT_EQUAL(in.get_or(static_cast<std::uint8_t>(id), 0), *out.find(static_cast<std::uint8_t>(id)));
    CPPUNIT_ASSERT_THROW(in.set(pkt::kOiMode, 4), std::out_of_range);
    CPPUNIT_ASSERT_EQUAL(-32768, saturate(pkt::kDistance, -1e9));
    CPPUNIT_ASSERT_EQUAL(32767, saturate(pkt::kDistance, 40000.0));
  }

  void stream_frame_reference_example() {
    // [OI600 p.22]: 19 5 29 2 25 13 0 163 (cliff front left signal 537, battery charge 0... header included).
    SensorFrame v;
    v.set(29, 0x0219);
    v.set(13, 0);
    const Bytes frame = encode_stream_frame({29, 13}, v);
    CPPUNIT_ASSERT(frame == Bytes({19, 5, 29, 2, 25, 13, 0, 163}));
    StreamParser parser;
    std::vector<StreamParser::Event> events;
    parser.feed(frame.data(), frame.size(), events);
    CPPUNIT_ASSERT_EQUAL(std::size_t{1}, events.size());
    CPPUNIT_ASSERT(events[0].ok);
    CPPUNIT_ASSERT_EQUAL(537, *events[0].frame.find(29));
  }

  void stream_rejects_bad_checksum_and_resyncs() {
    SensorFrame v;
    v.set(pkt::kDistance, 12);
    Bytes good = encode_stream_frame({pkt::kDistance}, v);
    Bytes bad = good;
    bad.back() ^= 0x55;
    Bytes wire = {0x00, 0xAA};  // leading garbage
    wire.insert(wire.end(), bad.begin(), bad.end());
    wire.insert(wire.end(), good.begin(), good.end());
    StreamParser parser;
    std::vector<StreamParser::Event> events;
    parser.feed(wire.data(), wire.size(), events);
    int good_frames = 0, errors = 0;
    for (const auto& e : events) {
      if (e.ok) {
        ++good_frames;
        CPPUNIT_ASSERT_EQUAL(12, *e.frame.find(pkt::kDistance));
      } else {
        ++errors;
      }
    }
    CPPUNIT_ASSERT_EQUAL(1, good_frames);
    CPPUNIT_ASSERT(errors >= 1);
    CPPUNIT_ASSERT(events[0].error.find("checksum") != std::string::npos);
  }

  void stream_rejects_unknown_id_and_overrun() {
    auto with_checksum = [](Bytes f) {
      unsigned sum = 0;
      for (auto b : f) sum += b;
      f.push_back(static_cast<std::uint8_t>((256 - (sum & 0xff)) & 0xff));
      return f;
    };
    StreamParser parser;
    std::vector<StreamParser::Event> events;
    const Bytes unknown = with_checksum({19, 2, 99, 0});
    parser.feed(unknown.data(), unknown.size(), events);
    CPPUNIT_ASSERT(!events.empty() && !events[0].ok);
    CPPUNIT_ASSERT(events[0].error.find("unknown packet 99") != std::string::npos);
    events.clear();
    const Bytes overrun = with_checksum({19, 2, 19, 0});  // distance needs 2 bytes
    parser.feed(overrun.data(), overrun.size(), events);
    CPPUNIT_ASSERT(!events.empty() && !events[0].ok);
    CPPUNIT_ASSERT(events[0].error.find("overruns") != std::string::npos);
    events.clear();
    const Bytes range = with_checksum({19, 2, 35, 9});  // OI mode 9
    parser.feed(range.data(), range.size(), events);
    CPPUNIT_ASSERT(!events.empty() && !events[0].ok);
    CPPUNIT_ASSERT(events[0].error.find("OI mode") != std::string::npos);
  }

  void stream_frame_split_across_reads() {
    SensorFrame v;
    v.set(pkt::kAngle, -90);
    v.set(pkt::kOiMode, 2);
    const Bytes frame = encode_stream_frame({pkt::kAngle, pkt::kOiMode}, v);
    StreamParser parser;
    std::vector<StreamParser::Event> events;
    for (std::uint8_t b : frame) parser.feed(&b, 1, events);
    CPPUNIT_ASSERT_EQUAL(std::size_t{1}, events.size());
    CPPUNIT_ASSERT(events[0].ok);
    CPPUNIT_ASSERT_EQUAL(-90, *events[0].frame.find(pkt::kAngle));
    CPPUNIT_ASSERT_EQUAL(2, *events[0].frame.find(pkt::kOiMode));
  }
};
CPPUNIT_TEST_SUITE_REGISTRATION(SensorsTest);
