// Bounded, seeded fuzzing: the sensor decoder, the stream parser, the
// virtual Roomba's command parser and the driver's reply path get random
// and mutated bytes. Nothing may crash, and the state must stay consistent.
#include <cppunit/extensions/HelperMacros.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "roomba/codec.hpp"
#include "roomba/driver.hpp"
#include "roomba/fd_transport.hpp"
#include "roomba/virtual_roomba.hpp"

using namespace mint;
using namespace mint::roomba;

namespace {

Bytes random_bytes(std::mt19937& rng, std::size_t max_len) {
  std::uniform_int_distribution<std::size_t> len(0, max_len);
  std::uniform_int_distribution<int> byte(0, 255);
  Bytes b(len(rng));
  for (auto& x : b) x = static_cast<std::uint8_t>(byte(rng));
  return b;
}

void mutate(std::mt19937& rng, Bytes& b) {
  if (b.empty()) return;
  std::uniform_int_distribution<std::size_t> pos(0, b.size() - 1);
  std::uniform_int_distribution<int> kind(0, 3), byte(0, 255);
  switch (kind(rng)) {
    case 0:
      b[pos(rng)] = static_cast<std::uint8_t>(byte(rng));
      break;
    case 1:
      b[pos(rng)] ^= static_cast<std::uint8_t>(1u << (byte(rng) % 8));
      break;
    case 2:
      b.erase(b.begin() + static_cast<std::ptrdiff_t>(pos(rng)));
      break;
    default:
      b.insert(b.begin() + static_cast<std::ptrdiff_t>(pos(rng)), static_cast<std::uint8_t>(byte(rng)));
      break;
  }
}

std::vector<std::uint8_t> random_ids(std::mt19937& rng, Protocol p) {
  std::vector<std::uint8_t> valid;
  for (int id = 0; id < 256; ++id)
    if (is_valid_packet(p, static_cast<std::uint8_t>(id))) valid.push_back(static_cast<std::uint8_t>(id));
  std::uniform_int_distribution<std::size_t> n(1, 4), pick(0, valid.size() - 1);
  std::vector<std::uint8_t> ids(n(rng));
  for (auto& id : ids) id = valid[pick(rng)];
  return ids;
}

}  // namespace

class FuzzTest : public CppUnit::TestFixture {
  CPPUNIT_TEST_SUITE(FuzzTest);
  CPPUNIT_TEST(decoder_accepts_only_what_re_encodes_identically);
  CPPUNIT_TEST(stream_parser_survives_garbage_and_recovers);
  CPPUNIT_TEST(virtual_roomba_survives_random_commands);
  CPPUNIT_TEST(driver_survives_garbage_replies);
  CPPUNIT_TEST_SUITE_END();

 public:
  void decoder_accepts_only_what_re_encodes_identically() {
    std::mt19937 rng(1234);
    int accepted = 0;
    for (int i = 0; i < 20000; ++i) {
      const Protocol p = i % 2 ? Protocol::Oi : Protocol::Sci;
      const auto ids = random_ids(rng, p);
      Bytes data;
      if (i % 3 == 0) {
        data = random_bytes(rng, 120);
      } else {  // a plausible reply, then damaged
        const int size = reply_size(p, ids);
        std::uniform_int_distribution<int> byte(0, 255);
        data.resize(static_cast<std::size_t>(size));
        for (auto& x : data) x = static_cast<std::uint8_t>(byte(rng) % 4);
        if (i % 3 == 2) mutate(rng, data);
      }
      SensorFrame f;
      const DecodeResult r = decode_reply(p, ids, data.data(), data.size(), f);
      std::vector<std::uint8_t> members;
      for (std::uint8_t id : ids)
        for (std::uint8_t m : packet_members(p, id)) members.push_back(m);
      std::sort(members.begin(), members.end());
      const bool unique = std::adjacent_find(members.begin(), members.end()) == members.end();
      if (r.ok) {
        ++accepted;
        if (unique) CPPUNIT_ASSERT(encode_reply(p, ids, f) == data);  // (a repeated packet keeps its last value)
      } else {
        CPPUNIT_ASSERT(!r.error.empty());
      }
    }
    CPPUNIT_ASSERT(accepted > 1000);  // the fuzzer did reach the decoding paths
  }

  void stream_parser_survives_garbage_and_recovers() {
    std::mt19937 rng(99);
    StreamParser parser;
    std::vector<StreamParser::Event> events;
    SensorFrame v;
    v.set(pkt::kDistance, 5);
    v.set(pkt::kOiMode, 2);
    const Bytes good = encode_stream_frame({pkt::kDistance, pkt::kOiMode}, v);
    for (int i = 0; i < 3000; ++i) {
      Bytes chunk = i % 2 ? random_bytes(rng, 64) : good;
      if (i % 4 == 0) mutate(rng, chunk);
      parser.feed(chunk.data(), chunk.size(), events);
    }
    for (const auto& e : events) CPPUNIT_ASSERT(e.ok || !e.error.empty());
    // After the noise stops, clean frames come through (a false header may
    // swallow at most the next few).
    events.clear();
    for (int i = 0; i < 40; ++i) parser.feed(good.data(), good.size(), events);
    int ok = 0;
    for (const auto& e : events)
      if (e.ok) {
        ++ok;
        CPPUNIT_ASSERT_EQUAL(5, *e.frame.find(pkt::kDistance));
      }
    CPPUNIT_ASSERT(ok >= 30);
  }

  void virtual_roomba_survives_random_commands() {
    for (Protocol p : {Protocol::Sci, Protocol::Oi}) {
      std::mt19937 rng(p == Protocol::Sci ? 7 : 8);
      VirtualClock clock;
      auto [robot_end, client] = FdTransport::socket_pair("fuzz");
      VirtualRoombaConfig cfg;
      cfg.protocol = p;
      VirtualRoomba robot(clock, std::move(robot_end), cfg);
      const std::vector<Bytes> valid = {cmd::start(),         cmd::control(),        cmd::safe(),
                                        cmd::full(),          cmd::drive(300, -200), cmd::drive_straight(-500),
                                        cmd::spin(100, true), cmd::sensors(p, 0),    cmd::song(2, {{60, 10}, {70, 20}}),
                                        cmd::play(2),         cmd::leds(1, 2, 3),    cmd::motors(true, true, true)};
      const std::vector<Bytes> oi = {cmd::drive_direct(-400, 400), cmd::stream({19, 20, 35}),
                                     cmd::query_list({7, 43, 44}), cmd::pause_resume_stream(true)};
      std::uint8_t sink[4096];
      for (int i = 0; i < 3000; ++i) {
        Bytes b;
        if (i % 3 == 0) {
          b = random_bytes(rng, 40);
        } else {
          const auto& pool = (p == Protocol::Oi && i % 2) ? oi : valid;
          b = pool[static_cast<std::size_t>(rng() % pool.size())];
          if (i % 3 == 2) mutate(rng, b);
        }
        client->write_some(b.data(), b.size());
        clock.advance_to(clock.now() + 0.01);
        robot.service();
        while (client->read_some(sink, sizeof sink) > 0) {}
        const Pose2 t = robot.true_pose();
        CPPUNIT_ASSERT(std::isfinite(t.x) && std::isfinite(t.y) && std::isfinite(t.theta));
        CPPUNIT_ASSERT(std::abs(robot.commanded_left_mm_s()) <= 500);
        CPPUNIT_ASSERT(std::abs(robot.commanded_right_mm_s()) <= 500);
        const int mode = static_cast<int>(robot.mode());
        CPPUNIT_ASSERT(mode >= 0 && mode <= 3);
      }
      // Still a working robot: complete whatever command is pending with
      // harmless bytes, then the normal start-up sequence drives it.
      const Bytes filler(600, op::kStart);
      client->write_some(filler.data(), filler.size());
      for (const Bytes& b : {cmd::stream({}), cmd::start(), p == Protocol::Sci ? cmd::control() : cmd::safe(),
                             cmd::drive_straight(123)}) {
        client->write_some(b.data(), b.size());
        for (int k = 0; k < 5; ++k) {
          clock.advance_to(clock.now() + 0.01);
          robot.service();
        }
      }
      CPPUNIT_ASSERT(robot.mode() == Mode::Safe);
      CPPUNIT_ASSERT_EQUAL(123.0, robot.commanded_left_mm_s());
      CPPUNIT_ASSERT(robot.stats().unknown_bytes > 0);
    }
  }

  void driver_survives_garbage_replies() {
    for (Protocol p : {Protocol::Sci, Protocol::Oi}) {
      std::mt19937 rng(p == Protocol::Sci ? 21 : 22);
      VirtualClock clock;
      auto [robot_end, driver_end] = FdTransport::socket_pair("fuzz");
      DriverConfig cfg;
      cfg.protocol = p;
      cfg.max_corrupt_replies = 1000000;  // keep it running on garbage
      Driver driver(clock, std::move(driver_end), cfg);
      driver.enqueue_translate(10, 200);
      driver.enqueue_rotate(-2, 200);
      std::uint8_t sink[4096];
      for (int i = 0; i < 2000 && driver.state() != DriverState::Failed; ++i) {
        clock.advance_to(clock.now() + 0.025);
        while (robot_end->read_some(sink, sizeof sink) > 0) {}
        Bytes reply = random_bytes(rng, 40);
        robot_end->write_some(reply.data(), reply.size());
        driver.poll();
        const Pose2 e = driver.pose();
        CPPUNIT_ASSERT(std::isfinite(e.x) && std::isfinite(e.y) && std::isfinite(e.theta));
      }
      // Garbage is either rejected or taken as a (wild) odometry sample; the
      // driver never crashes and either keeps going or fails with a reason.
      CPPUNIT_ASSERT(driver.counters().corrupt_replies + driver.counters().replies > 0);
      if (driver.state() == DriverState::Failed) CPPUNIT_ASSERT(!driver.failure_reason().empty());
    }
  }
};
CPPUNIT_TEST_SUITE_REGISTRATION(FuzzTest);
