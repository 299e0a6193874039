// The real-time lag histogram: percentiles, bins and the count over ns-2's
// 10 ms slop, from known samples.
#include <cppunit/extensions/HelperMacros.h>

#include "ns2-mint/lag_meter.hpp"

#include <cstdlib>

using mint::ns2::LagMeter;

class LagMeterTest : public CppUnit::TestFixture {
  CPPUNIT_TEST_SUITE(LagMeterTest);
  CPPUNIT_TEST(summarises_known_samples);
  CPPUNIT_TEST(empty_has_only_a_count);
  CPPUNIT_TEST(memory_is_bounded_over_a_long_run);
  CPPUNIT_TEST_SUITE_END();

 public:
  void summarises_known_samples() {
    LagMeter m;
    for (int i = 1; i <= 100; ++i) m.record(0.25 * i);  // 0.25 .. 25 ms
    const auto s = m.summary();
    CPPUNIT_ASSERT_EQUAL(100, s["n"].get<int>());
    CPPUNIT_ASSERT_DOUBLES_EQUAL(12.625, s["mean_ms"].get<double>(), 1e-9);
    // Percentiles from the fine bins: within 1 % of the exact nearest rank.
    CPPUNIT_ASSERT_DOUBLES_EQUAL(12.5, s["p50_ms"].get<double>(), 0.125);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(23.75, s["p95_ms"].get<double>(), 0.2375);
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

  // A day of 20 Hz poses for 10 robots: the meter does not grow, and its
  // figures stay right (exact count, mean, max; percentiles within 1 %).
  void memory_is_bounded_over_a_long_run() {
    static_assert(sizeof(LagMeter) < 16 * 1024, "a fixed-size meter");
    LagMeter m;
    const long n = 2'000'000;  // lags 0.001 .. 100 ms, cycling
    for (long i = 0; i < n; ++i) m.record(0.001 + 100.0 * static_cast<double>(i % 100000) / 100000.0);
    const auto s = m.summary();
    CPPUNIT_ASSERT_EQUAL(n, s["n"].get<long>());
    CPPUNIT_ASSERT_DOUBLES_EQUAL(50.0, s["mean_ms"].get<double>(), 0.01);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(99.999, s["max_ms"].get<double>(), 0.01);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(50.0, s["p50_ms"].get<double>(), 0.5);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(95.0, s["p95_ms"].get<double>(), 0.95);
    CPPUNIT_ASSERT(std::labs(s["over_slop"].get<long>() - long(0.9 * n)) <= 20);  // above 10 ms: 90 %
    m.record(1e9);                                                      // far off the fine bins: still counted
    CPPUNIT_ASSERT_DOUBLES_EQUAL(1e9, m.summary()["max_ms"].get<double>(), 1e-3);
  }

  void empty_has_only_a_count() {
    const auto s = LagMeter().summary();
    CPPUNIT_ASSERT_EQUAL(0, s["n"].get<int>());
    CPPUNIT_ASSERT(!s.contains("p95_ms"));
  }
};

CPPUNIT_TEST_SUITE_REGISTRATION(LagMeterTest);
