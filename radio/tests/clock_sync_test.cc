// The daemon clock offset, as NTP measures it: recovered within half the
// shortest round trip, and not fooled by probes that queued on one leg.
#include <cppunit/extensions/HelperMacros.h>

#include <cmath>
#include <random>

#include "radio/clock_sync.hpp"

using namespace mint::radio;

class ClockSyncTest : public CppUnit::TestFixture {
  CPPUNIT_TEST_SUITE(ClockSyncTest);
  CPPUNIT_TEST(offset_recovered_from_symmetric_probes);
  CPPUNIT_TEST(the_shortest_round_trip_wins_over_queued_probes);
  CPPUNIT_TEST(clock_steps_backwards_are_ignored);
  CPPUNIT_TEST(unknown_until_a_sample_arrives);
  CPPUNIT_TEST_SUITE_END();

 public:
  void offset_recovered_from_symmetric_probes() {
    ClockOffsetEstimator c;
    const double offset = 3.25;  // the daemon runs 3.25 s ahead
    for (int i = 0; i < 5; ++i) {
      const double t0 = 100.0 + i, leg = 0.002;
      c.add(t0, t0 + leg + offset, t0 + 2 * leg);
    }
    CPPUNIT_ASSERT_DOUBLES_EQUAL(offset, c.offset_s(), 1e-9);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(10.0, c.to_local(10.0 + offset), 1e-9);
  }

  void the_shortest_round_trip_wins_over_queued_probes() {
    ClockOffsetEstimator c;
    const double offset = -1.5;
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> queue(0.0, 0.050);
    for (int i = 0; i < 16; ++i) {
      const double t0 = 10.0 * i, up = 0.001 + queue(rng), down = 0.001 + (i == 7 ? 0.0 : queue(rng));
      c.add(t0, t0 + up + offset, t0 + up + down);
    }
    // Error bound: half the round trip of the sample used.
    CPPUNIT_ASSERT(std::abs(c.offset_s() - offset) <= c.uncertainty_s() + 1e-12);
    CPPUNIT_ASSERT(c.uncertainty_s() < 0.03);
  }

  void clock_steps_backwards_are_ignored() {
    ClockOffsetEstimator c;
    c.add(5.0, 7.0, 4.0);  // answered before it was asked: our clock stepped
    CPPUNIT_ASSERT(!c.known());
    c.add(5.0, 7.0, 5.002);
    CPPUNIT_ASSERT(c.known());
  }

  void unknown_until_a_sample_arrives() {
    ClockOffsetEstimator c;
    CPPUNIT_ASSERT(!c.known());
    CPPUNIT_ASSERT_DOUBLES_EQUAL(0.0, c.offset_s(), 0.0);
  }
};

CPPUNIT_TEST_SUITE_REGISTRATION(ClockSyncTest);
