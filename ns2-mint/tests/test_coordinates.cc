// Simulation metres <-> arena inches by the testbed's scale and offset.
#include <cppunit/extensions/HelperMacros.h>

#include "ns2-mint/coordinates.hpp"

using mint::Point2;
using mint::ns2::CoordinateMap;

class CoordinatesTest : public CppUnit::TestFixture {
  CPPUNIT_TEST_SUITE(CoordinatesTest);
  CPPUNIT_TEST(scale_and_offset);
  CPPUNIT_TEST(round_trip);
  CPPUNIT_TEST(speeds);
  CPPUNIT_TEST_SUITE_END();

 public:
  void scale_and_offset() {
    CoordinateMap map({8.0, {100.0, -50.0}, std::nullopt});
    const Point2 a = map.to_arena({100.0, -50.0});
    CPPUNIT_ASSERT_DOUBLES_EQUAL(0.0, a.x, 1e-12);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(0.0, a.y, 1e-12);
    const Point2 s = map.to_sim({144.0, 120.0});
    CPPUNIT_ASSERT_DOUBLES_EQUAL(100.0 + 1152.0, s.x, 1e-9);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(-50.0 + 960.0, s.y, 1e-9);
  }
  void round_trip() {
    CoordinateMap map({2.5, {3.0, 4.0}, std::nullopt});
    const Point2 p = map.to_arena(map.to_sim({12.345, 67.89}));
    CPPUNIT_ASSERT_DOUBLES_EQUAL(12.345, p.x, 1e-12);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(67.89, p.y, 1e-12);
  }
  void speeds() {
    CoordinateMap map({8.0, {0, 0}, std::nullopt});
    // 500 mm/s on the floor = 19.685 in/s = 157.48 m/s at 8 m per inch.
    CPPUNIT_ASSERT_DOUBLES_EQUAL(157.480315, map.speed_to_sim_m_s(500.0), 1e-6);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(500.0, map.speed_to_arena_mm_s(map.speed_to_sim_m_s(500.0)), 1e-9);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(80.0, map.length_to_sim(10.0), 1e-12);
  }
};
CPPUNIT_TEST_SUITE_REGISTRATION(CoordinatesTest);
