// Fitting a scenario's field onto the reachable arena, placing staged
// robots, and the replay's fidelity figures.
#include <cppunit/extensions/HelperMacros.h>

#include <stdexcept>

#include "ns2-mint/coordinates.hpp"
#include "ns2-mint/fidelity.hpp"
#include "ns2-mint/fit.hpp"

using namespace mint;
using namespace mint::ns2;

namespace {

agent::TestbedConfig arena(bool obstacle) {
  agent::TestbedConfig tb;
  tb.width_in = 144;
  tb.height_in = 120;
  for (int i = 0; i < 3; ++i) {
    agent::RobotConfig r;
    r.id = "r" + std::to_string(i);
    r.start = {20.0 + 30 * i, 20, 0};
    tb.robots.push_back(r);
  }
  if (obstacle) tb.obstacles.push_back({{60, 50}, {84, 50}, {84, 70}, {60, 70}});
  return tb;
}

}  // namespace

class FitTest : public CppUnit::TestFixture {
  CPPUNIT_TEST_SUITE(FitTest);
  CPPUNIT_TEST(setdest_field_fills_the_reachable_arena);
  CPPUNIT_TEST(offset_field_is_centred);
  CPPUNIT_TEST(empty_field_is_an_error);
  CPPUNIT_TEST(close_starts_are_kept_apart);
  CPPUNIT_TEST(placement_avoids_obstacles);
  CPPUNIT_TEST(nearest_reachable_leaves_the_obstacle);
  CPPUNIT_TEST(fidelity_follows_setdest_semantics);
  CPPUNIT_TEST(fidelity_lateness_and_blocking);
  CPPUNIT_TEST_SUITE_END();

 public:
  void setdest_field_fills_the_reachable_arena() {
    const auto tb = arena(false);
    const ArenaRect reach = reachable_rect(tb);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(7.7, reach.lo.x, 1e-12);  // radius 6.7 + margin 1
    CPPUNIT_ASSERT_DOUBLES_EQUAL(144 - 7.7, reach.hi.x, 1e-12);
    const agent::ScaleConfig s = fit_scale(tb, {0, 0}, {1150, 950});
    // y is the tighter axis: 950 m over 104.6 in.
    CPPUNIT_ASSERT_DOUBLES_EQUAL(950.0 / 104.6, s.sim_m_per_arena_in, 1e-9);
    const CoordinateMap map(s);
    const Point2 lo = map.to_arena({0, 0}), hi = map.to_arena({1150, 950});
    CPPUNIT_ASSERT_DOUBLES_EQUAL(reach.lo.y, lo.y, 1e-9);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(reach.hi.y, hi.y, 1e-9);
    CPPUNIT_ASSERT(lo.x >= reach.lo.x && hi.x <= reach.hi.x);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(72.0, (lo.x + hi.x) / 2, 1e-9);  // centred
    // 1 m/s in the scenario is about 3 mm/s on the floor.
    CPPUNIT_ASSERT_DOUBLES_EQUAL(2.8, map.speed_to_arena_mm_s(1.0), 0.05);
  }
  void offset_field_is_centred() {
    const auto tb = arena(false);
    const CoordinateMap map(fit_scale(tb, {-500, 1000}, {-300, 1100}));
    const Point2 c = map.to_arena({-400, 1050});
    CPPUNIT_ASSERT_DOUBLES_EQUAL(72.0, c.x, 1e-9);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(60.0, c.y, 1e-9);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(reachable_rect(tb).lo.x, map.to_arena({-500, 1000}).x, 1e-9);
  }
  void empty_field_is_an_error() {
    const auto tb = arena(false);
    CPPUNIT_ASSERT_THROW(fit_scale(tb, {5, 5}, {5, 5}), std::invalid_argument);
    CPPUNIT_ASSERT_THROW(fit_scale(tb, {5, 5}, {1, 9}), std::invalid_argument);
    CPPUNIT_ASSERT_THROW(fit_scale(tb, {0, 0}, {NAN, 9}), std::invalid_argument);
    // A line of positions (every node on one x) still fits by its length.
    CPPUNIT_ASSERT(fit_scale(tb, {5, 0}, {5, 100}).sim_m_per_arena_in > 0);
  }
  void close_starts_are_kept_apart() {
    const auto tb = arena(false);
    const double sep = staging_separation_in();
    const auto placed = place_robots(tb, {{"r0", {50, 50}}, {"r1", {55, 50}}, {"r2", {1, 1}}}, {}, sep);
    CPPUNIT_ASSERT_EQUAL(size_t(3), placed.size());
    CPPUNIT_ASSERT_DOUBLES_EQUAL(0.0, placed[0].moved_in(), 1e-12);  // the first keeps its place
    CPPUNIT_ASSERT(distance(placed[0].placed_in, placed[1].placed_in) >= sep - 1e-9);
    CPPUNIT_ASSERT(distance(placed[0].placed_in, placed[1].placed_in) < sep + 0.6);  // as near as it can
    CPPUNIT_ASSERT_DOUBLES_EQUAL(7.7, placed[2].placed_in.x, 1e-9);                  // corner: into reach
    CPPUNIT_ASSERT_DOUBLES_EQUAL(7.7, placed[2].placed_in.y, 1e-9);
  }
  void nearest_reachable_leaves_the_obstacle() {
    const auto tb = arena(true);
    const double clearance = reachable_rect(tb).lo.x;  // radius + margin
    // The box's middle (72, 60): the nearest free points are a clearance
    // beyond its long sides, 10 + clearance away.
    const Point2 p = nearest_reachable(tb, {72, 60});
    CPPUNIT_ASSERT(p.y <= 50 - clearance + 1e-9 || p.y >= 70 + clearance - 1e-9);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(10.0 + clearance, distance(p, {72, 60}), 0.6);  // the search's 0.5 in rings
    // Near a corner it goes round the corner, not across the box.
    const Point2 q = nearest_reachable(tb, {83, 69});
    CPPUNIT_ASSERT(distance(q, {83, 69}) < clearance + 2.0);
    // A free point is kept.
    const Point2 free = nearest_reachable(tb, {20, 20});
    CPPUNIT_ASSERT_DOUBLES_EQUAL(0.0, distance(free, {20, 20}), 1e-12);
  }

  void placement_avoids_obstacles() {
    const auto tb = arena(true);
    const auto placed = place_robots(tb, {{"r0", {72, 60}}}, {{72, 85}}, staging_separation_in());
    const Point2 p = placed[0].placed_in;
    const bool clear =
        p.x <= 60 - 7.7 + 1e-9 || p.x >= 84 + 7.7 - 1e-9 || p.y <= 50 - 7.7 + 1e-9 || p.y >= 70 + 7.7 - 1e-9;
    CPPUNIT_ASSERT(clear);
    CPPUNIT_ASSERT(distance(p, {72, 85}) >= staging_separation_in() - 1e-9);
  }
  void fidelity_follows_setdest_semantics() {
    Fidelity f(10.0);
    f.set_initial(0, 0.0, {0, 0});
    f.add_leg(0, 10.0, {100, 0}, 10.0, false);                       // 10..20 s
    CPPUNIT_ASSERT_DOUBLES_EQUAL(0.0, f.intended(0, 5.0).x, 1e-12);  // rests until its time
    CPPUNIT_ASSERT_DOUBLES_EQUAL(50.0, f.intended(0, 15.0).x, 1e-12);
    // A new leg at 15 s starts where the node is meant to be then.
    f.add_leg(0, 15.0, {50, 50}, 5.0, false);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(50.0, f.intended(0, 16.0).x, 1e-12);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(5.0, f.intended(0, 16.0).y, 1e-12);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(50.0, f.intended(0, 100.0).y, 1e-12);
    // A robot that stays at the origin: its distance grows along the plan.
    f.observe(0, 0.0, {0, 0});
    const auto s = f.summary(10.0);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(0.0, s[0].max_m, 1e-12);
    const auto later = f.summary(25.0);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(std::hypot(50.0, 50.0), later[0].max_m, 0.5);
    CPPUNIT_ASSERT(later[0].mean_m > 10 && later[0].mean_m < later[0].max_m);
    CPPUNIT_ASSERT(later[0].late_share > 0.3 && later[0].late_share < 0.7);
  }
  void fidelity_lateness_and_blocking() {
    Fidelity f(10.0);
    f.set_initial(1, 0.0, {0, 0});
    f.add_leg(1, 0.0, {10, 0}, 1.0, true);
    f.expect(7, 1, 10.0);
    f.observe(1, 0.0, {0, 0});
    CPPUNIT_ASSERT(!f.outcome(99, 1.0, agent::MoveEnd::Arrived));  // not a replayed leg
    CPPUNIT_ASSERT_DOUBLES_EQUAL(10.0, *f.outcome(7, 12.5, agent::MoveEnd::Arrived), 1e-12);
    f.expect(8, 1, 20.0);
    f.outcome(8, 20.0, agent::MoveEnd::Blocked);
    f.request(1, 30.0);
    const auto s = f.summary(40.0);
    CPPUNIT_ASSERT_EQUAL(1, s[0].waypoints);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(2.5, s[0].max_late_s, 1e-12);
    CPPUNIT_ASSERT_EQUAL(1, s[0].slow_legs);
    CPPUNIT_ASSERT_EQUAL(1, s[0].blocked_legs);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(0.25, s[0].blocked_share, 1e-9);  // 20..30 of 40 s
  }
};

CPPUNIT_TEST_SUITE_REGISTRATION(FitTest);
