// mint-move's argument checking: every bad value is rejected with a message
// naming the argument and why; nothing is clamped.
#include <cppunit/extensions/HelperMacros.h>

#include <string>
#include <vector>

#include "ns2-mint/move_arguments.hpp"

using namespace mint;
using namespace mint::ns2;

namespace {

agent::TestbedConfig example_testbed() {
  agent::TestbedConfig tb;
  tb.width_in = 144;
  tb.height_in = 120;
  tb.default_speed_mm_s = 200;
  tb.obstacles.push_back({{60, 50}, {84, 50}, {84, 70}, {60, 70}});
  agent::RobotConfig r;
  r.id = "r0";
  r.radius_in = 6.7;
  r.max_speed_mm_s = 500;
  tb.robots.push_back(r);
  return tb;
}

std::string rejection(const std::vector<std::string>& args) {
  const auto tb = example_testbed();
  CoordinateMap map(tb.scale);
  try {
    check_move(args, tb, tb.robots[0], map);
  } catch (const ArgumentError& e) {
    return e.what();
  }
  return "(accepted)";
}

bool starts_with(const std::string& s, const std::string& prefix) { return s.rfind(prefix, 0) == 0; }

}  // namespace

class MoveArgumentsTest : public CppUnit::TestFixture {
  CPPUNIT_TEST_SUITE(MoveArgumentsTest);
  CPPUNIT_TEST(numbers);
  CPPUNIT_TEST(accepts_and_converts);
  CPPUNIT_TEST(not_a_number);
  CPPUNIT_TEST(outside_arena);
  CPPUNIT_TEST(obstacles);
  CPPUNIT_TEST(speeds);
  CPPUNIT_TEST(arity);
  CPPUNIT_TEST_SUITE_END();

 public:
  void numbers() {
    CPPUNIT_ASSERT_DOUBLES_EQUAL(1.5, parse_number("1.5", "x"), 0);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(-2e3, parse_number("-2e3", "x"), 0);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(7.0, parse_number(" 7 ", "x"), 0);
    CPPUNIT_ASSERT_THROW(parse_number("", "x"), ArgumentError);
    CPPUNIT_ASSERT_THROW(parse_number("12abc", "x"), ArgumentError);
    CPPUNIT_ASSERT_THROW(parse_number("inf", "x"), ArgumentError);
    CPPUNIT_ASSERT_THROW(parse_number("1e999", "x"), ArgumentError);
  }

  void accepts_and_converts() {
    const auto tb = example_testbed();
    CoordinateMap map(tb.scale);
    const auto m = check_move({"800", "160", "63"}, tb, tb.robots[0], map);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(100.0, m.target_in.x, 1e-9);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(20.0, m.target_in.y, 1e-9);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(63.0 / 8.0 * 25.4, m.speed_mm_s, 1e-9);
    const auto d = check_move({"800", "160"}, tb, tb.robots[0], map);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(200.0, d.speed_mm_s, 1e-9);  // the testbed's default
  }

  void not_a_number() {
    CPPUNIT_ASSERT_EQUAL(std::string("x must be a number, not \"abc\""), rejection({"abc", "100"}));
    CPPUNIT_ASSERT_EQUAL(std::string("y must be a finite number, not \"nan\""), rejection({"100", "nan"}));
    CPPUNIT_ASSERT_EQUAL(std::string("speed must be a finite number, not \"-inf\""), rejection({"100", "100", "-inf"}));
  }

  void outside_arena() {
    // The robot's body must stay inside: x in [6.7, 137.3] in = [53.6, 1098.4] m.
    CPPUNIT_ASSERT_EQUAL(std::string("x 50 is outside the arena: robot r0 can reach x in [53.6, 1098.4] m"),
                         rejection({"50", "100"}));
    CPPUNIT_ASSERT(starts_with(rejection({"100", "1e6"}), "y 1e6 is outside the arena"));
    CPPUNIT_ASSERT(starts_with(rejection({"-1", "100"}), "x -1 is outside the arena"));
    CPPUNIT_ASSERT_EQUAL(std::string("(accepted)"), rejection({"53.6", "53.6"}));  // exactly at the limit
  }

  void obstacles() {
    CPPUNIT_ASSERT_EQUAL(std::string("destination (576, 480) is inside obstacle 0 of the testbed"),
                         rejection({"576", "480"}));
    CPPUNIT_ASSERT(starts_with(rejection({"456", "480"}), "destination (456, 480) is too close to obstacle 0"));
    CPPUNIT_ASSERT_EQUAL(std::string("(accepted)"), rejection({"420", "480"}));
  }

  void speeds() {
    CPPUNIT_ASSERT_EQUAL(std::string("speed must be positive, not 0"), rejection({"100", "100", "0"}));
    CPPUNIT_ASSERT_EQUAL(std::string("speed must be positive, not -3"), rejection({"100", "100", "-3"}));
    CPPUNIT_ASSERT_EQUAL(std::string("speed 158 m/s exceeds robot r0's limit of 157.48 m/s (500 mm/s on the arena)"),
                         rejection({"100", "100", "158"}));
    CPPUNIT_ASSERT_EQUAL(std::string("(accepted)"), rejection({"100", "100", "157.48"}));
    // Slower than a Roomba drives (20 mm/s = 6.3 m/s at 8 m per inch): it would never arrive.
    CPPUNIT_ASSERT_EQUAL(std::string("speed 2 m/s is below the slowest a Roomba drives, 6.29921 m/s (20 mm/s on "
                                     "the arena): the move would never end"),
                         rejection({"100", "100", "2"}));
    CPPUNIT_ASSERT_EQUAL(std::string("(accepted)"), rejection({"100", "100", "6.3"}));
  }

  void arity() {
    CPPUNIT_ASSERT_EQUAL(std::string("wrong # args: should be \"mint-move x y ?speed? ?-strict?\""),
                         rejection({"100"}));
    CPPUNIT_ASSERT_EQUAL(std::string("wrong # args: should be \"mint-move x y ?speed? ?-strict?\""),
                         rejection({"1", "2", "3", "4"}));
    CPPUNIT_ASSERT_EQUAL(std::string("(accepted)"), rejection({"100", "100", "-strict"}));
    CPPUNIT_ASSERT_EQUAL(std::string("(accepted)"), rejection({"100", "100", "50", "-strict"}));
  }
};
CPPUNIT_TEST_SUITE_REGISTRATION(MoveArgumentsTest);
