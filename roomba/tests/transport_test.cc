// Transports: bytes through a real pty, a socketpair and the in-process
// pipe, raw mode, and a
// vanished peer or device reported as TransportError.
#include <cppunit/extensions/HelperMacros.h>

#include "roomba/fd_transport.hpp"
#include "roomba/memory_transport.hpp"
#include "roomba/serial_transport.hpp"
#include "roomba/types.hpp"

using namespace mint::roomba;

namespace {
// Reads until `n` bytes arrived or 2 s of wall time passed (kernel delivery).
Bytes read_exactly(Transport& t, std::size_t n) {
  Bytes out;
  for (int i = 0; i < 200 && out.size() < n; ++i) {
    if (!t.wait_readable(0.01)) continue;
    std::uint8_t buf[256];
    const std::size_t got = t.read_some(buf, sizeof buf);
    out.insert(out.end(), buf, buf + got);
  }
  return out;
}
}  // namespace

class TransportTest : public CppUnit::TestFixture {
  CPPUNIT_TEST_SUITE(TransportTest);
  CPPUNIT_TEST(pty_carries_all_byte_values_raw);
  CPPUNIT_TEST(nothing_waiting_reads_zero);
  CPPUNIT_TEST(pty_master_closed_is_an_error);
  CPPUNIT_TEST(socket_pair_is_synchronous_and_reports_close);
  CPPUNIT_TEST(memory_pipe_is_a_socket_pair_without_the_kernel);
  CPPUNIT_TEST(memory_pipe_fills_up_like_a_socket);
  CPPUNIT_TEST(missing_device_names_it);
  CPPUNIT_TEST_SUITE_END();

 public:
  void pty_carries_all_byte_values_raw() {
    std::string slave;
    auto master = FdTransport::open_pty_master(slave);
    CPPUNIT_ASSERT(is_pty_slave(slave));
    auto client = open_serial(slave, 57600);
    Bytes all(256);
    for (int i = 0; i < 256; ++i) all[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(i);
    CPPUNIT_ASSERT_EQUAL(all.size(), client->write_some(all.data(), all.size()));
    CPPUNIT_ASSERT(read_exactly(*master, 256) == all);  // no CR/LF mangling, no XON/XOFF
    CPPUNIT_ASSERT_EQUAL(all.size(), master->write_some(all.data(), all.size()));
    CPPUNIT_ASSERT(read_exactly(*client, 256) == all);
    std::uint8_t b;
    CPPUNIT_ASSERT_EQUAL(std::size_t{0}, master->read_some(&b, 1));  // no echo came back
  }

  void nothing_waiting_reads_zero() {
    std::string slave;
    auto master = FdTransport::open_pty_master(slave);
    std::uint8_t b;
    CPPUNIT_ASSERT_EQUAL(std::size_t{0}, master->read_some(&b, 1));  // no client yet: no hang-up either
    auto client = open_serial(slave, 115200);
    CPPUNIT_ASSERT_EQUAL(std::size_t{0}, client->read_some(&b, 1));
    CPPUNIT_ASSERT(!client->wait_readable(0.0));
  }

  void pty_master_closed_is_an_error() {
    std::string slave;
    auto master = FdTransport::open_pty_master(slave);
    auto client = open_serial(slave, 57600);
    master.reset();  // the robot side vanishes (cable pulled)
    std::uint8_t b;
    CPPUNIT_ASSERT_THROW(client->read_some(&b, 1), TransportError);
  }

  void socket_pair_is_synchronous_and_reports_close() {
    auto [robot, controller] = FdTransport::socket_pair("test");
    const Bytes msg = {128, 131, 137, 0, 100, 0x80, 0};
    CPPUNIT_ASSERT_EQUAL(msg.size(), controller->write_some(msg.data(), msg.size()));
    CPPUNIT_ASSERT_EQUAL(msg.size(), robot->available());  // no wait needed
    std::uint8_t buf[16];
    CPPUNIT_ASSERT_EQUAL(msg.size(), robot->read_some(buf, sizeof buf));
    CPPUNIT_ASSERT(Bytes(buf, buf + msg.size()) == msg);
    robot.reset();
    CPPUNIT_ASSERT_THROW(controller->read_some(buf, 1), TransportError);
    CPPUNIT_ASSERT_THROW(controller->write_some(msg.data(), msg.size()), TransportError);
  }

  void memory_pipe_is_a_socket_pair_without_the_kernel() {
    auto [robot, controller] = memory_pipe("test");
    const Bytes msg = {128, 131, 137, 0, 100, 0x80, 0};
    std::uint8_t buf[16];
    CPPUNIT_ASSERT_EQUAL(std::size_t{0}, robot->read_some(buf, sizeof buf));  // nothing yet
    CPPUNIT_ASSERT(!robot->wait_readable(0.5));
    CPPUNIT_ASSERT_EQUAL(msg.size(), controller->write_some(msg.data(), msg.size()));
    CPPUNIT_ASSERT_EQUAL(msg.size(), robot->available());
    CPPUNIT_ASSERT(robot->wait_readable(0));
    CPPUNIT_ASSERT_EQUAL(std::size_t{3}, robot->read_some(buf, 3));  // in order, in pieces
    CPPUNIT_ASSERT_EQUAL(std::size_t{4}, robot->read_some(buf + 3, sizeof buf - 3));
    CPPUNIT_ASSERT(Bytes(buf, buf + msg.size()) == msg);
    CPPUNIT_ASSERT_EQUAL(std::size_t{0}, controller->available());  // directions are separate
    // A closed end: the other reads what was left, then the link is gone.
    CPPUNIT_ASSERT_EQUAL(std::size_t{2}, robot->write_some(msg.data(), 2));
    robot.reset();
    CPPUNIT_ASSERT_EQUAL(std::size_t{2}, controller->read_some(buf, sizeof buf));
    CPPUNIT_ASSERT_THROW(controller->read_some(buf, 1), TransportError);
    CPPUNIT_ASSERT_THROW(controller->write_some(msg.data(), msg.size()), TransportError);
  }

  void memory_pipe_fills_up_like_a_socket() {
    auto [robot, controller] = memory_pipe("test", 10);
    const Bytes msg(8, 0x55);
    CPPUNIT_ASSERT_EQUAL(std::size_t{8}, controller->write_some(msg.data(), msg.size()));
    CPPUNIT_ASSERT_EQUAL(std::size_t{2}, controller->write_some(msg.data(), msg.size()));  // full at 10
    CPPUNIT_ASSERT_EQUAL(std::size_t{0}, controller->write_some(msg.data(), msg.size()));
    std::uint8_t buf[16];
    CPPUNIT_ASSERT_EQUAL(std::size_t{10}, robot->read_some(buf, sizeof buf));
    CPPUNIT_ASSERT_EQUAL(std::size_t{8}, controller->write_some(msg.data(), msg.size()));  // room again
  }

  void missing_device_names_it() {
    try {
      open_serial("/dev/ttyNoSuchRoomba0", 57600);
      CPPUNIT_FAIL("expected TransportError");
    } catch (const TransportError& e) {
      CPPUNIT_ASSERT(std::string(e.what()).find("/dev/ttyNoSuchRoomba0") != std::string::npos);
    }
    std::string slave;
    auto master = FdTransport::open_pty_master(slave);
    CPPUNIT_ASSERT_THROW(open_serial(slave, 14400), TransportError);  // termios has no 14400
    // Why ptys go through termios: libserialport looks ports up in /sys and refuses them.
    CPPUNIT_ASSERT_THROW(SerialTransport(slave, 57600), TransportError);
  }
};
CPPUNIT_TEST_SUITE_REGISTRATION(TransportTest);
