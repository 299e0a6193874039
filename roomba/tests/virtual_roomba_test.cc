// The virtual Roomba on its own, driven by raw bytes over a socketpair in
// virtual time: mode rules, kinematics, sensor semantics, pacing, streams,
// determinism and independence of several robots.
#include <cppunit/extensions/HelperMacros.h>

#include <cmath>

#include "roomba/codec.hpp"
#include "roomba/fd_transport.hpp"
#include "roomba/virtual_roomba.hpp"

using namespace mint;
using namespace mint::roomba;

namespace {

struct Bench {
  explicit Bench(Protocol p, NoiseParams noise = NoiseParams::ideal(), unsigned seed = 1, Pose2 start = {},
                 Point2 walls = {0, 0}) {
    auto [robot_end, client_end] = FdTransport::socket_pair("test");
    client = std::move(client_end);
    VirtualRoombaConfig cfg;
    cfg.protocol = p;
    cfg.noise = noise;
    cfg.seed = seed;
    cfg.start = start;
    cfg.walls_in = walls;
    robot = std::make_unique<VirtualRoomba>(clock, std::move(robot_end), cfg);
  }
  void send(const Bytes& b) { client->write_some(b.data(), b.size()); }
  // Advances in 5 ms steps, collecting what the robot sends.
  void run_for(double s) {
    const double end = clock.now() + s;
    while (clock.now() < end - 1e-9) {
      clock.advance_to(std::min(end, clock.now() + 0.005));
      robot->service();
      std::uint8_t buf[512];
      for (std::size_t n; (n = client->read_some(buf, sizeof buf)) > 0;) received.insert(received.end(), buf, buf + n);
    }
  }
  Bytes take() {
    Bytes out;
    out.swap(received);
    return out;
  }
  VirtualClock clock;
  std::unique_ptr<Transport> client;
  std::unique_ptr<VirtualRoomba> robot;
  Bytes received;
};

std::int16_t s16_at(const Bytes& b, std::size_t i) {
  return static_cast<std::int16_t>(static_cast<std::uint16_t>((b[i] << 8) | b[i + 1]));
}

}  // namespace

class VirtualRoombaTest : public CppUnit::TestFixture {
  CPPUNIT_TEST_SUITE(VirtualRoombaTest);
  CPPUNIT_TEST(sci_mode_rules);
  CPPUNIT_TEST(oi_mode_rules);
  CPPUNIT_TEST(mode_changes_wait_20_ms);
  CPPUNIT_TEST(ideal_drive_straight_and_spin);
  CPPUNIT_TEST(sci_distance_angle_read_and_clear);
  CPPUNIT_TEST(oi_angle_degrees_and_encoders);
  CPPUNIT_TEST(replies_are_paced);
  CPPUNIT_TEST(oi_stream_frames);
  CPPUNIT_TEST(oi_refuses_stream_longer_than_a_period);
  CPPUNIT_TEST(safe_mode_wheel_drop_stops);
  CPPUNIT_TEST(a_wall_stops_the_body_and_presses_the_bumper);
  CPPUNIT_TEST(seeded_noise_is_deterministic_and_per_robot);
  CPPUNIT_TEST(hard_start_losses_have_table4_shape);
  CPPUNIT_TEST_SUITE_END();

 public:
  void sci_mode_rules() {
    Bench b(Protocol::Sci);
    CPPUNIT_ASSERT(b.robot->mode() == Mode::Off);
    b.send(cmd::control());  // off: listens only for START
    b.send(cmd::drive_straight(200));
    b.run_for(0.05);
    CPPUNIT_ASSERT(b.robot->mode() == Mode::Off);
    CPPUNIT_ASSERT_EQUAL(0.0, b.robot->commanded_left_mm_s());
    b.send(cmd::start());
    b.run_for(0.05);
    CPPUNIT_ASSERT(b.robot->mode() == Mode::Passive);
    b.send(cmd::drive_straight(200));  // passive ignores actuators
    b.send(cmd::full());               // FULL only from safe on SCI
    b.run_for(0.05);
    CPPUNIT_ASSERT(b.robot->mode() == Mode::Passive);
    CPPUNIT_ASSERT_EQUAL(0.0, b.robot->commanded_left_mm_s());
    b.send(cmd::control());
    b.run_for(0.05);
    CPPUNIT_ASSERT(b.robot->mode() == Mode::Safe);
    b.send(cmd::drive_straight(200));
    b.run_for(0.05);
    CPPUNIT_ASSERT_EQUAL(200.0, b.robot->commanded_left_mm_s());
    b.send(cmd::full());
    b.run_for(0.05);
    CPPUNIT_ASSERT(b.robot->mode() == Mode::Full);
    b.send(cmd::safe());
    b.run_for(0.05);
    CPPUNIT_ASSERT(b.robot->mode() == Mode::Safe);
    b.send(cmd::clean());  // virtual button: back to passive, wheels stop
    b.run_for(0.05);
    CPPUNIT_ASSERT(b.robot->mode() == Mode::Passive);
    CPPUNIT_ASSERT_EQUAL(0.0, b.robot->commanded_left_mm_s());
    b.send({145, 0, 100, 0, 100});  // DRIVE_DIRECT is no SCI opcode: 5 unknown bytes
    b.run_for(0.05);
    CPPUNIT_ASSERT(b.robot->stats().unknown_bytes >= 1);
    CPPUNIT_ASSERT(b.robot->stats().ignored_in_mode >= 3);
  }

  void oi_mode_rules() {
    Bench b(Protocol::Oi);
    b.send(cmd::start());
    b.run_for(0.05);
    b.send(cmd::full());  // OI: full from passive directly
    b.run_for(0.05);
    CPPUNIT_ASSERT(b.robot->mode() == Mode::Full);
    b.send(cmd::drive_direct(-100, 300));
    b.run_for(0.05);
    CPPUNIT_ASSERT_EQUAL(300.0, b.robot->commanded_left_mm_s());
    CPPUNIT_ASSERT_EQUAL(-100.0, b.robot->commanded_right_mm_s());
    b.send(cmd::safe());
    b.run_for(0.05);
    CPPUNIT_ASSERT(b.robot->mode() == Mode::Safe);
    b.send(cmd::stop());
    b.run_for(0.05);
    CPPUNIT_ASSERT(b.robot->mode() == Mode::Off);
    CPPUNIT_ASSERT_EQUAL(0.0, b.robot->commanded_right_mm_s());
    b.send(cmd::sensors(Protocol::Oi, 35));  // off: not even sensors
    b.run_for(0.05);
    CPPUNIT_ASSERT(b.take().empty());
    b.send(cmd::start());
    b.run_for(0.05);
    b.send(cmd::sensors(Protocol::Oi, 35));  // passive answers sensor requests
    b.run_for(0.05);
    CPPUNIT_ASSERT(b.take() == Bytes({1}));
  }

  void mode_changes_wait_20_ms() {
    Bench b(Protocol::Oi);
    Bytes burst = cmd::start();  // what many clients send back to back
    for (std::uint8_t x : cmd::safe()) burst.push_back(x);
    for (std::uint8_t x : cmd::drive_direct(100, 100)) burst.push_back(x);
    b.send(burst);
    b.run_for(0.005);
    CPPUNIT_ASSERT(b.robot->mode() == Mode::Passive);  // SAFE still waiting
    b.run_for(0.03);
    CPPUNIT_ASSERT(b.robot->mode() == Mode::Safe);
    CPPUNIT_ASSERT_EQUAL(100.0, b.robot->commanded_left_mm_s());  // nothing lost
    CPPUNIT_ASSERT(b.robot->stats().deferred_mode_changes >= 1);
  }

  void ideal_drive_straight_and_spin() {
    Bench b(Protocol::Sci, NoiseParams::ideal(), 1, {10, 20, 0});
    b.send(cmd::start());
    b.run_for(0.05);
    b.send(cmd::control());
    b.run_for(0.05);
    b.send(cmd::drive_straight(254));  // 10 in/s
    b.run_for(1.0);
    b.send(cmd::drive_straight(0));
    b.run_for(0.1);
    Pose2 p = b.robot->true_pose();
    CPPUNIT_ASSERT_DOUBLES_EQUAL(20.0, p.x, 0.06);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(20.0, p.y, 1e-9);
    // Spin CCW with wheel speed 129 mm/s on a 258 mm base: 1 rad/s.
    b.send(cmd::spin(129, true));
    b.run_for(1.0);
    b.send(cmd::drive_straight(0));
    b.run_for(0.1);
    p = b.robot->true_pose();
    CPPUNIT_ASSERT_DOUBLES_EQUAL(1.0, p.theta, 0.01);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(20.0, p.x, 0.06);
    // Radius 500 mm left: the centre moves on a circle, heading turns CCW.
    b.send(cmd::drive(200, 500));
    b.run_for(1.0);
    b.send(cmd::drive_straight(0));
    b.run_for(0.1);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(1.4, b.robot->true_pose().theta, 0.01);
  }

  void sci_distance_angle_read_and_clear() {
    Bench b(Protocol::Sci);
    b.send(cmd::start());
    b.run_for(0.05);
    b.send(cmd::control());
    b.run_for(0.05);
    b.take();
    b.send(cmd::drive(100, 1));  // spin CCW: R = +100, L = -100 mm/s
    b.run_for(0.5);
    b.send(cmd::drive_straight(0));
    b.run_for(0.05);
    b.send(cmd::sensors(Protocol::Sci, 2));
    b.run_for(0.05);
    Bytes r = b.take();
    CPPUNIT_ASSERT_EQUAL(std::size_t{6}, r.size());
    CPPUNIT_ASSERT_EQUAL(std::uint8_t{255}, r[0]);  // no remote
    CPPUNIT_ASSERT_EQUAL(std::uint8_t{0}, r[1]);    // no buttons
    CPPUNIT_ASSERT_EQUAL(std::int16_t{0}, s16_at(r, 2));
    CPPUNIT_ASSERT_EQUAL(std::int16_t{50}, s16_at(r, 4));  // (R - L) / 2 = 50 mm
    b.robot->set_buttons(0x02);                            // clean
    b.send(cmd::sensors(Protocol::Sci, 2));                // cleared by the read
    b.run_for(0.05);
    r = b.take();
    CPPUNIT_ASSERT_EQUAL(std::int16_t{0}, s16_at(r, 4));
    CPPUNIT_ASSERT_EQUAL(std::uint8_t{2}, r[1]);
    // Straight 500 mm/s for 70 s would be 35 m: distance saturates at 32767.
    b.send(cmd::drive_straight(500));
    b.run_for(70.0);
    b.take();
    b.send(cmd::sensors(Protocol::Sci, 2));
    b.run_for(0.05);
    r = b.take();
    CPPUNIT_ASSERT_EQUAL(std::int16_t{32767}, s16_at(r, 2));
  }

  void oi_angle_degrees_and_encoders() {
    Bench b(Protocol::Oi);
    b.send(cmd::start());
    b.run_for(0.05);
    b.send(cmd::safe());
    b.run_for(0.05);
    b.take();
    // Spin CCW with 117.5 mm/s wheels on 235 mm: 1 rad/s for 1 s = 57.3 deg.
    b.send(cmd::drive_direct(118, -118));
    b.run_for(1.0);
    b.send(cmd::drive_direct(0, 0));
    b.run_for(0.05);
    b.send(cmd::query_list({pkt::kAngle, pkt::kLeftEncoder, pkt::kRightEncoder}));
    b.run_for(0.05);
    const Bytes r = b.take();
    CPPUNIT_ASSERT_EQUAL(std::size_t{6}, r.size());
    CPPUNIT_ASSERT_DOUBLES_EQUAL(57.5, s16_at(r, 0), 1.0);
    const int left = static_cast<std::uint16_t>(s16_at(r, 2)), right = static_cast<std::uint16_t>(s16_at(r, 4));
    const double counts = 118.0 / geometry_of(Protocol::Oi).mm_per_count;
    CPPUNIT_ASSERT_DOUBLES_EQUAL(counts, right, 2.0);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(65536 - counts, left, 2.0);  // counted down, wrapped
  }

  void replies_are_paced() {
    Bench b(Protocol::Sci);
    b.send(cmd::start());
    b.run_for(0.05);
    for (int i = 0; i < 10; ++i) b.send(cmd::sensors(Protocol::Sci, 1));  // polled far too fast
    b.run_for(0.05);
    const std::size_t early = b.take().size();
    CPPUNIT_ASSERT(early >= 10 && early <= 40);  // at most one 10-byte reply per 15 ms
    b.run_for(0.2);
    CPPUNIT_ASSERT_EQUAL(std::size_t{100} - early, b.take().size());  // but every request answered
  }

  void oi_stream_frames() {
    Bench b(Protocol::Oi);
    b.send(cmd::start());
    b.run_for(0.05);
    b.send(cmd::stream({pkt::kOiMode, pkt::kDistance}));
    b.run_for(0.15);
    StreamParser parser;
    std::vector<StreamParser::Event> events;
    const Bytes wire = b.take();
    parser.feed(wire.data(), wire.size(), events);
    CPPUNIT_ASSERT(events.size() >= 9 && events.size() <= 11);  // every 15 ms
    for (const auto& e : events) {
      CPPUNIT_ASSERT_MESSAGE(e.error, e.ok);
      CPPUNIT_ASSERT_EQUAL(1, *e.frame.find(pkt::kOiMode));
    }
    b.send(cmd::pause_resume_stream(false));
    b.run_for(0.1);
    b.take();
    b.run_for(0.1);
    CPPUNIT_ASSERT(b.take().empty());
  }

  void oi_refuses_stream_longer_than_a_period() {
    Bench b(Protocol::Oi);
    b.send(cmd::start());
    b.run_for(0.05);
    b.send(cmd::stream({100, 100, 100}));  // 3 x 81 bytes > 172 bytes per 15 ms at 115200
    b.run_for(0.1);
    CPPUNIT_ASSERT(b.take().empty());
    CPPUNIT_ASSERT_EQUAL(1L, b.robot->stats().invalid_commands);
    b.send(cmd::stream({100, 100}));  // 162 bytes fit
    b.run_for(0.1);
    CPPUNIT_ASSERT(!b.take().empty());
  }

  void safe_mode_wheel_drop_stops() {
    Bench b(Protocol::Sci);
    b.send(cmd::start());
    b.run_for(0.05);
    b.send(cmd::control());
    b.run_for(0.05);
    b.send(cmd::drive_straight(100));
    b.run_for(0.1);
    b.robot->set_wheel_drop(true);
    b.run_for(0.05);
    CPPUNIT_ASSERT(b.robot->mode() == Mode::Passive);
    CPPUNIT_ASSERT_EQUAL(0.0, b.robot->commanded_left_mm_s());
    // Full mode ignores it.
    b.robot->set_wheel_drop(false);
    b.send(cmd::control());
    b.run_for(0.05);
    b.send(cmd::full());
    b.run_for(0.05);
    b.robot->set_wheel_drop(true);
    b.send(cmd::drive_straight(100));
    b.run_for(0.1);
    CPPUNIT_ASSERT(b.robot->mode() == Mode::Full);
    CPPUNIT_ASSERT_EQUAL(100.0, b.robot->commanded_left_mm_s());
  }

  // A runaway robot (nobody stops it) drives into the arena's wall: its body
  // stops there, the wheels keep turning, the bumper on the wall's side is
  // pressed; it backs off freely and the bumper releases.
  void a_wall_stops_the_body_and_presses_the_bumper() {
    const double kRadius = 6.7;
    Bench b(Protocol::Sci, NoiseParams::ideal(), 1, {30, 20, 0.6}, {48, 40});
    b.send(cmd::start());
    b.run_for(0.05);
    b.send(cmd::control());
    b.run_for(0.05);
    b.send(cmd::drive_straight(200));
    b.run_for(4.0);  // 31 in at 200 mm/s: far past the wall
    const Pose2 p = b.robot->true_pose();
    CPPUNIT_ASSERT(p.x <= 48 - kRadius + 1e-9);
    CPPUNIT_ASSERT(p.x > 48 - kRadius - 0.2);      // stopped at the wall, not before it
    CPPUNIT_ASSERT(p.y < 20 + (48 - kRadius - 30) * std::tan(0.6) + 0.2);  // and did not slide along it
    CPPUNIT_ASSERT(b.robot->at_wall());
    CPPUNIT_ASSERT_EQUAL(200.0, b.robot->commanded_left_mm_s());  // still pushing
    b.take();
    b.send(cmd::sensors(Protocol::Sci, 1));  // SCI group 1: its first byte is bumps and wheel drops
    b.run_for(0.05);
    Bytes r = b.take();
    CPPUNIT_ASSERT_EQUAL(std::size_t{10}, r.size());
    CPPUNIT_ASSERT_EQUAL(0x01, r[0] & 0x03);  // heading 0.6 rad, the wall's normal at 0: on its right
    b.send(cmd::drive_straight(-100));
    b.run_for(1.0);
    CPPUNIT_ASSERT(b.robot->true_pose().x < 48 - kRadius - 3);
    CPPUNIT_ASSERT(!b.robot->at_wall());
    b.send(cmd::sensors(Protocol::Sci, 1));
    b.run_for(0.05);
    r = b.take();
    CPPUNIT_ASSERT(r.size() == 10 && (r[0] & 0x03) == 0);
  }

  void hard_start_losses_have_table4_shape() {
    // Open loop, hard start and stop, as the thesis measured (Table 4).
    auto loss_in = [](int velocity, double seconds) {
      double total = 0;
      for (unsigned seed = 1; seed <= 4; ++seed) {
        Bench b(seed % 2 ? Protocol::Sci : Protocol::Oi, NoiseParams{}, seed);
        b.send(cmd::start());
        b.run_for(0.05);
        b.send(b.robot->protocol() == Protocol::Sci ? cmd::control() : cmd::safe());
        b.run_for(0.05);
        b.send(cmd::drive_straight(velocity));
        b.run_for(seconds);
        b.send(cmd::drive_straight(0));
        b.run_for(1.0);
        total += velocity * seconds / kMmPerInch - distance(Pose2{}, b.robot->true_pose());
      }
      return total / 4;
    };
    const double l100_2 = loss_in(100, 2.0), l100_5 = loss_in(100, 5.2);
    const double l200_2 = loss_in(200, 2.0), l200_5 = loss_in(200, 5.2);
    CPPUNIT_ASSERT(l100_2 > 0.2 && l100_2 < 1.0);   // thesis 0.4
    CPPUNIT_ASSERT(l100_5 > 0.8 && l100_5 < 3.5);   // thesis 3.0
    CPPUNIT_ASSERT(l200_2 > 2.5 && l200_2 < 6.0);   // thesis 3.8
    CPPUNIT_ASSERT(l200_5 > 8.0 && l200_5 < 14.0);  // thesis 11.9
    CPPUNIT_ASSERT(l200_2 > 3 * l100_2);            // slip grows with speed
  }

  void seeded_noise_is_deterministic_and_per_robot() {
    auto run = [](unsigned seed) {
      Bench b(Protocol::Sci, NoiseParams{}, seed);
      b.send(cmd::start());
      b.run_for(0.05);
      b.send(cmd::control());
      b.run_for(0.05);
      b.send(cmd::drive_straight(200));
      b.run_for(3.0);
      b.send(cmd::drive_straight(0));
      b.run_for(0.5);
      return b.robot->true_pose();
    };
    const Pose2 a = run(7), a2 = run(7), c = run(8);
    CPPUNIT_ASSERT_EQUAL(a.x, a2.x);
    CPPUNIT_ASSERT_EQUAL(a.theta, a2.theta);
    CPPUNIT_ASSERT(a.x != c.x);
    // A hard start at 200 mm/s loses distance to slip (Table 4's shape).
    CPPUNIT_ASSERT(a.x < 0.9 * 600 / kMmPerInch);
    CPPUNIT_ASSERT(a.x > 0.6 * 600 / kMmPerInch);
  }
};
CPPUNIT_TEST_SUITE_REGISTRATION(VirtualRoombaTest);
