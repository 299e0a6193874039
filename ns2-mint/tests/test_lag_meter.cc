// The real-time lag histogram: percentiles, bins and the count over ns-2's
// 10 ms slop, from known samples.
#include <cppunit/extensions/HelperMacros.h>

#include "ns2-mint/lag_meter.hpp"

using mint::ns2::LagMeter;

class LagMeterTest : public CppUnit::TestFixture {
  CPPUNIT_TEST_SUITE(LagMeterTest);
  CPPUNIT_TEST(summarises_known_samples);
  CPPUNIT_TEST(empty_has_only_a_count);
  CPPUNIT_TEST_SUITE_END();

 public:
  void summarises_known_samples() {
    LagMeter m;
    for (int i = 1; i <= 100; ++i) m.record(0.25 * i);  // 0.25 .. 25 ms
    const auto s = m.summary();
    CPPUNIT_ASSERT_EQUAL(100, s["n"].get<int>());
    CPPUNIT_ASSERT_DOUBLES_EQUAL(12.625, s["mean_ms"].get<double>(), 1e-9);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(12.5, s["p50_ms"].get<double>(), 1e-9);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(23.75, s["p95_ms"].get<double>(), 1e-9);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(25.0, s["max_ms"].get<double>(), 1e-9);
    CPPUNIT_ASSERT_EQUAL(60, s["over_slop"].get<int>());  // 10.25 .. 25
    const auto& h = s["histogram_ms"];
    CPPUNIT_ASSERT_EQUAL(size_t(9), h.size());
    CPPUNIT_ASSERT_EQUAL(4, h[0]["count"].get<int>());   // <= 1: 0.25 .. 1.0
    CPPUNIT_ASSERT_EQUAL(4, h[1]["count"].get<int>());   // <= 2
    CPPUNIT_ASSERT_EQUAL(12, h[2]["count"].get<int>());  // <= 5
    CPPUNIT_ASSERT_EQUAL(20, h[3]["count"].get<int>());  // <= 10
    CPPUNIT_ASSERT_EQUAL(40, h[4]["count"].get<int>());  // <= 20
    CPPUNIT_ASSERT_EQUAL(20, h[5]["count"].get<int>());  // <= 50
    CPPUNIT_ASSERT_EQUAL(0, h[8]["count"].get<int>());   // > 200
  }

  void empty_has_only_a_count() {
    const auto s = LagMeter().summary();
    CPPUNIT_ASSERT_EQUAL(0, s["n"].get<int>());
    CPPUNIT_ASSERT(!s.contains("p95_ms"));
  }
};

CPPUNIT_TEST_SUITE_REGISTRATION(LagMeterTest);
