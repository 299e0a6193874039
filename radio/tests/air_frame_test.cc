// The over-the-air frame: round trips, and every malformed datagram is
// rejected with a reason (never a crash, never a frame made up).
#include <cppunit/extensions/HelperMacros.h>

#include <random>

#include "radio/air_frame.hpp"

using namespace mint::radio;

class AirFrameTest : public CppUnit::TestFixture {
  CPPUNIT_TEST_SUITE(AirFrameTest);
  CPPUNIT_TEST(data_and_ack_round_trip);
  CPPUNIT_TEST(negative_addresses_keep_their_value);
  CPPUNIT_TEST(malformed_datagrams_are_rejected_with_a_reason);
  CPPUNIT_TEST(random_bytes_never_decode);
  CPPUNIT_TEST(oversized_payload_is_refused);
  CPPUNIT_TEST_SUITE_END();

 public:
  void data_and_ack_round_trip() {
    AirFrame f;
    f.kind = AirFrameKind::Data;
    f.experiment_id = 0x0123456789abcdefULL;
    f.src_mac = 3;
    f.dst_mac = 7;
    f.seq = 4000000000u;
    f.payload = std::string("\0\1\2ns-packet", 13);
    const std::string bytes = encode_air_frame(f);
    CPPUNIT_ASSERT_EQUAL(kAirHeaderBytes + f.payload.size(), bytes.size());
    std::string why;
    auto back = decode_air_frame(bytes.data(), bytes.size(), &why);
    CPPUNIT_ASSERT(back);
    CPPUNIT_ASSERT(back->kind == AirFrameKind::Data);
    CPPUNIT_ASSERT_EQUAL(f.experiment_id, back->experiment_id);
    CPPUNIT_ASSERT_EQUAL(3, back->src_mac);
    CPPUNIT_ASSERT_EQUAL(7, back->dst_mac);
    CPPUNIT_ASSERT_EQUAL(f.seq, back->seq);
    CPPUNIT_ASSERT(f.payload == back->payload);

    AirFrame ack;
    ack.kind = AirFrameKind::Ack;
    ack.src_mac = 7;
    ack.dst_mac = 3;
    ack.seq = 12;
    const std::string ack_bytes = encode_air_frame(ack);
    auto ack_back = decode_air_frame(ack_bytes.data(), ack_bytes.size(), &why);
    CPPUNIT_ASSERT(ack_back && ack_back->kind == AirFrameKind::Ack && ack_back->payload.empty());
  }

  void negative_addresses_keep_their_value() {
    AirFrame f;
    f.src_mac = 0;
    f.dst_mac = kBroadcastMac;
    const std::string bytes = encode_air_frame(f);
    auto back = decode_air_frame(bytes.data(), bytes.size(), nullptr);
    CPPUNIT_ASSERT(back);
    CPPUNIT_ASSERT_EQUAL(kBroadcastMac, back->dst_mac);
  }

  void malformed_datagrams_are_rejected_with_a_reason() {
    AirFrame f;
    f.src_mac = 1;
    f.payload = "abc";
    const std::string good = encode_air_frame(f);
    auto rejected = [](std::string bytes, const std::string& expect) {
      std::string why;
      const bool decoded = decode_air_frame(bytes.data(), bytes.size(), &why).has_value();
      CPPUNIT_ASSERT_MESSAGE(expect, !decoded);
      CPPUNIT_ASSERT_MESSAGE(why, why.find(expect) != std::string::npos);
    };
    rejected(good.substr(0, 10), "shorter");
    std::string bad_magic = good;
    bad_magic[0] = 'X';
    rejected(bad_magic, "magic");
    std::string bad_kind = good;
    bad_kind[4] = 9;
    rejected(bad_kind, "kind");
    rejected(good + "trailing", "length");
    rejected(good.substr(0, good.size() - 1), "length");
    std::string reserved = good;
    reserved[6] = 1;
    rejected(reserved, "reserved");
    AirFrame ack;
    ack.kind = AirFrameKind::Ack;
    std::string ack_with_payload = encode_air_frame(ack) + "x";
    ack_with_payload[28] = 1;  // claims the byte
    rejected(ack_with_payload, "acknowledgement with a payload");
    AirFrame negative;
    negative.src_mac = -5;
    rejected(encode_air_frame(negative), "negative source");
  }

  void random_bytes_never_decode() {
    std::mt19937 rng(7);
    for (int i = 0; i < 2000; ++i) {
      std::string bytes(rng() % 80, '\0');
      for (auto& c : bytes) c = static_cast<char>(rng());
      CPPUNIT_ASSERT(!decode_air_frame(bytes.data(), bytes.size(), nullptr));
    }
  }

  void oversized_payload_is_refused() {
    AirFrame f;
    f.payload.assign(kMaxAirPayloadBytes + 1, 'x');
    CPPUNIT_ASSERT_THROW(encode_air_frame(f), std::invalid_argument);
  }
};

CPPUNIT_TEST_SUITE_REGISTRATION(AirFrameTest);
