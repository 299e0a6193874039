// Command encoders: the exact bytes of known commands, argument validation,
// and round trips through the robot-side CommandParser.
#include <cppunit/extensions/HelperMacros.h>

#include "roomba/codec.hpp"

using namespace mint::roomba;

namespace {
std::vector<ParsedCommand> parse(Protocol p, const Bytes& bytes) {
  CommandParser parser(p);
  std::vector<ParsedCommand> out;
  parser.feed(bytes.data(), bytes.size(), out);
  CPPUNIT_ASSERT(parser.idle());
  return out;
}
}  // namespace

class CodecTest : public CppUnit::TestFixture {
  CPPUNIT_TEST_SUITE(CodecTest);
  CPPUNIT_TEST(exact_bytes_of_known_commands);
  CPPUNIT_TEST(drive_validates_arguments);
  CPPUNIT_TEST(packet_requests_validate_ids);
  CPPUNIT_TEST(round_trip_through_parser);
  CPPUNIT_TEST(parser_waits_for_split_commands);
  CPPUNIT_TEST(parser_reports_unknown_and_invalid);
  CPPUNIT_TEST(sci_and_oi_differ_where_they_should);
  CPPUNIT_TEST_SUITE_END();

 public:
  void exact_bytes_of_known_commands() {
    CPPUNIT_ASSERT(cmd::start() == Bytes({128}));
    CPPUNIT_ASSERT(cmd::control() == Bytes({130}));
    CPPUNIT_ASSERT(cmd::full() == Bytes({132}));
    CPPUNIT_ASSERT(cmd::baud(10) == Bytes({129, 10}));
    // [SCI p.4] example: drive -200 mm/s, radius 500 mm = 137 255 56 1 244.
    CPPUNIT_ASSERT(cmd::drive(-200, 500) == Bytes({137, 0xFF, 0x38, 0x01, 0xF4}));
    CPPUNIT_ASSERT(cmd::drive_straight(200) == Bytes({137, 0x00, 0xC8, 0x80, 0x00}));
    CPPUNIT_ASSERT(cmd::spin(100, true) == Bytes({137, 0x00, 0x64, 0x00, 0x01}));
    CPPUNIT_ASSERT(cmd::spin(100, false) == Bytes({137, 0x00, 0x64, 0xFF, 0xFF}));
    // DRIVE_DIRECT: right first, then left.
    CPPUNIT_ASSERT(cmd::drive_direct(-1, 500) == Bytes({145, 0xFF, 0xFF, 0x01, 0xF4}));
    CPPUNIT_ASSERT(cmd::sensors(Protocol::Sci, 2) == Bytes({142, 2}));
    CPPUNIT_ASSERT(cmd::query_list({19, 20, 43}) == Bytes({149, 3, 19, 20, 43}));
    CPPUNIT_ASSERT(cmd::stream({}) == Bytes({148, 0}));
    CPPUNIT_ASSERT(cmd::pause_resume_stream(false) == Bytes({150, 0}));
    CPPUNIT_ASSERT(cmd::motors(true, false, true) == Bytes({138, 5}));
    CPPUNIT_ASSERT(cmd::leds(0x0A, 128, 255) == Bytes({139, 0x0A, 128, 255}));
    CPPUNIT_ASSERT(cmd::song(1, {{60, 32}, {62, 16}}) == Bytes({140, 1, 2, 60, 32, 62, 16}));
    CPPUNIT_ASSERT(cmd::play(1) == Bytes({141, 1}));
    CPPUNIT_ASSERT(cmd::force_seeking_dock() == Bytes({143}));
    CPPUNIT_ASSERT(cmd::stop() == Bytes({173}));
  }

  void drive_validates_arguments() {
    CPPUNIT_ASSERT_THROW(cmd::drive(501, 100), CommandError);
    CPPUNIT_ASSERT_THROW(cmd::drive(-501, 100), CommandError);
    CPPUNIT_ASSERT_THROW(cmd::drive(100, 2001), CommandError);
    CPPUNIT_ASSERT_THROW(cmd::drive(100, 0), CommandError);
    CPPUNIT_ASSERT_THROW(cmd::drive_direct(0, -600), CommandError);
    CPPUNIT_ASSERT_THROW(cmd::baud(12), CommandError);
    CPPUNIT_ASSERT_THROW(cmd::song(0, {}), CommandError);
    CPPUNIT_ASSERT_THROW(cmd::song(16, {{60, 1}}), CommandError);
    CPPUNIT_ASSERT_NO_THROW(cmd::drive(500, -2000));
    try {
      cmd::drive(700, 100);
      CPPUNIT_FAIL("expected CommandError");
    } catch (const CommandError& e) {
      CPPUNIT_ASSERT(std::string(e.what()).find("velocity") != std::string::npos);
    }
  }

  void packet_requests_validate_ids() {
    CPPUNIT_ASSERT_THROW(cmd::sensors(Protocol::Sci, 4), CommandError);
    CPPUNIT_ASSERT_THROW(cmd::sensors(Protocol::Sci, 19), CommandError);
    CPPUNIT_ASSERT_NO_THROW(cmd::sensors(Protocol::Oi, 100));
    CPPUNIT_ASSERT_THROW(cmd::sensors(Protocol::Oi, 59), CommandError);
    CPPUNIT_ASSERT_THROW(cmd::query_list({19, 99}), CommandError);
  }

  void round_trip_through_parser() {
    Bytes all;
    const std::vector<Bytes> cmds = {cmd::start(),
                                     cmd::safe(),
                                     cmd::drive(123, -456),
                                     cmd::drive_direct(-300, 250),
                                     cmd::song(3, {{31, 1}, {127, 255}, {64, 8}}),
                                     cmd::query_list({7, 35, 43, 44}),
                                     cmd::stream({19, 20}),
                                     cmd::sensors(Protocol::Oi, 100),
                                     cmd::stop()};
    for (const Bytes& c : cmds) all.insert(all.end(), c.begin(), c.end());
    const auto parsed = parse(Protocol::Oi, all);
    CPPUNIT_ASSERT_EQUAL(cmds.size(), parsed.size());
    for (std::size_t i = 0; i < cmds.size(); ++i) {
      CPPUNIT_ASSERT(parsed[i].kind == ParsedCommand::Kind::Complete);
      CPPUNIT_ASSERT_EQUAL(cmds[i][0], parsed[i].opcode);
      CPPUNIT_ASSERT(Bytes(cmds[i].begin() + 1, cmds[i].end()) == parsed[i].data);
    }
  }

  void parser_waits_for_split_commands() {
    CommandParser parser(Protocol::Sci);
    std::vector<ParsedCommand> out;
    const Bytes drive = cmd::drive(-200, 500);
    for (std::size_t i = 0; i + 1 < drive.size(); ++i) {
      parser.feed(&drive[i], 1, out);
      CPPUNIT_ASSERT(out.empty());
      CPPUNIT_ASSERT(!parser.idle());
    }
    parser.feed(&drive.back(), 1, out);
    CPPUNIT_ASSERT_EQUAL(std::size_t{1}, out.size());
    CPPUNIT_ASSERT(out[0].data == Bytes({0xFF, 0x38, 0x01, 0xF4}));
  }

  void parser_reports_unknown_and_invalid() {
    // 173 is no SCI opcode; a song of 0 notes is invalid and its header dropped.
    const auto parsed = parse(Protocol::Sci, {173, 140, 2, 0, 128});
    CPPUNIT_ASSERT_EQUAL(std::size_t{3}, parsed.size());
    CPPUNIT_ASSERT(parsed[0].kind == ParsedCommand::Kind::Unknown);
    CPPUNIT_ASSERT(parsed[1].kind == ParsedCommand::Kind::Invalid);
    CPPUNIT_ASSERT(parsed[2].kind == ParsedCommand::Kind::Complete && parsed[2].opcode == 128);
  }

  void sci_and_oi_differ_where_they_should() {
    CPPUNIT_ASSERT_EQUAL(-1, fixed_data_length(Protocol::Sci, op::kDriveDirect));
    CPPUNIT_ASSERT_EQUAL(4, fixed_data_length(Protocol::Oi, op::kDriveDirect));
    CPPUNIT_ASSERT_EQUAL(0, fixed_data_length(Protocol::Oi, op::kMax));  // 500/600: MAX, not Create's DEMO
    CPPUNIT_ASSERT_EQUAL(26, packet_size(Protocol::Sci, 0));
    CPPUNIT_ASSERT_EQUAL(10, packet_size(Protocol::Sci, 1));
    CPPUNIT_ASSERT_EQUAL(6, packet_size(Protocol::Sci, 2));
    CPPUNIT_ASSERT_EQUAL(10, packet_size(Protocol::Sci, 3));
    CPPUNIT_ASSERT_EQUAL(-1, packet_size(Protocol::Sci, 6));
    CPPUNIT_ASSERT_EQUAL(14, packet_size(Protocol::Oi, 4));
    CPPUNIT_ASSERT_EQUAL(12, packet_size(Protocol::Oi, 5));
    CPPUNIT_ASSERT_EQUAL(52, packet_size(Protocol::Oi, 6));
    CPPUNIT_ASSERT_EQUAL(80, packet_size(Protocol::Oi, 100));
    CPPUNIT_ASSERT_EQUAL(28, packet_size(Protocol::Oi, 101));
    CPPUNIT_ASSERT_EQUAL(12, packet_size(Protocol::Oi, 106));
    CPPUNIT_ASSERT_EQUAL(9, packet_size(Protocol::Oi, 107));
    CPPUNIT_ASSERT_EQUAL(2, packet_size(Protocol::Oi, 43));
  }
};
CPPUNIT_TEST_SUITE_REGISTRATION(CodecTest);
