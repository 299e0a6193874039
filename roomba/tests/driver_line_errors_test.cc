// The driver against a scripted SCI robot on a socketpair: lost bytes and
// corrupt replies are survived by resynchronising, persistent ones fail the
// driver with a reason.
#include <cppunit/extensions/HelperMacros.h>

#include "roomba/codec.hpp"
#include "roomba/driver.hpp"
#include "roomba/fd_transport.hpp"

using namespace mint;
using namespace mint::roomba;

namespace {

// Answers every SENSORS 0 request; `damage(n)` may alter the n-th reply.
template <typename Damage>
void run_scripted(VirtualClock& clock, Driver& driver, Transport& robot, int polls, Damage damage) {
  CommandParser parser(Protocol::Sci);
  int replies = 0;
  for (int i = 0; i < polls; ++i) {
    clock.advance_to(clock.now() + 0.025);
    std::uint8_t buf[256];
    std::vector<ParsedCommand> cmds;
    for (std::size_t n; (n = robot.read_some(buf, sizeof buf)) > 0;) parser.feed(buf, n, cmds);
    for (const auto& c : cmds) {
      if (c.opcode != op::kSensors) continue;
      Bytes reply(26, 0);
      reply[10] = 255;  // no remote
      reply[13] = 3;    // 3 mm forward
      damage(++replies, reply);
      robot.write_some(reply.data(), reply.size());
    }
    driver.poll();
  }
}

}  // namespace

class DriverLineErrorsTest : public CppUnit::TestFixture {
  CPPUNIT_TEST_SUITE(DriverLineErrorsTest);
  CPPUNIT_TEST(single_lost_byte_and_bad_value_are_survived);
  CPPUNIT_TEST(persistent_short_replies_fail);
  CPPUNIT_TEST_SUITE_END();

 public:
  void single_lost_byte_and_bad_value_are_survived() {
    VirtualClock clock;
    auto [robot, link] = FdTransport::socket_pair("scripted");
    Driver driver(clock, std::move(link), DriverConfig{});
    run_scripted(clock, driver, *robot, 100, [](int n, Bytes& r) {
      if (n == 5) r.pop_back();  // a byte lost on the line
      if (n == 9) r[16] = 9;     // charging state 9: corrupt
    });
    CPPUNIT_ASSERT_MESSAGE(driver.failure_reason(), driver.state() == DriverState::Idle);
    CPPUNIT_ASSERT_EQUAL(2L, driver.counters().corrupt_replies);
    CPPUNIT_ASSERT(driver.counters().replies > 20);
    // Every good reply's 3 mm counted, none of a bad one, nothing misaligned.
    CPPUNIT_ASSERT_DOUBLES_EQUAL((driver.counters().replies - 1) * 3 / kMmPerInch, driver.pose().x, 1e-9);
  }

  void persistent_short_replies_fail() {
    VirtualClock clock;
    auto [robot, link] = FdTransport::socket_pair("scripted");
    Driver driver(clock, std::move(link), DriverConfig{});
    run_scripted(clock, driver, *robot, 100, [](int n, Bytes& r) {
      if (n > 3) r.resize(20);
    });
    CPPUNIT_ASSERT(driver.state() == DriverState::Failed);
    const std::string& why = driver.failure_reason();
    CPPUNIT_ASSERT_MESSAGE(why, why.find("short reply (20 of 26 bytes)") != std::string::npos);
  }
};
CPPUNIT_TEST_SUITE_REGISTRATION(DriverLineErrorsTest);
