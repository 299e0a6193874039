// The pairwise conflict checks against a plain reference (every sample from
// Trajectory::pose_at, no shortcuts, as the checks were written first): on
// seeded random trajectory pairs (routes with pauses, different start times,
// parked robots) the fast checks must return exactly the same values; the
// forward cursor gives exactly pose_at's poses; every pose lies in the
// trajectory's bounds.
#include <cppunit/extensions/HelperMacros.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "mobility-agent/planning/multi_robot.hpp"
#include "mobility-agent/planning/trajectory.hpp"

using namespace mint;
using namespace mint::agent::planning;

namespace {

double centre_distance(const Pose2& a, const Pose2& b) {
  const double dx = a.x - b.x, dy = a.y - b.y;
  return std::sqrt(dx * dx + dy * dy);
}

std::optional<double> reference_conflict_time(const Trajectory& a, const Trajectory& b, double t0, double t1,
                                              double threshold, double dt) {
  const double closing = a.max_speed_in_s() + b.max_speed_in_s();
  const double limit = threshold + 0.5 * dt * closing;
  const double stop = std::min(t1, std::max(a.end_s(), b.end_s()) + dt);
  for (double t = t0;;) {
    const double tt = std::min(t, stop);
    const double d = centre_distance(a.pose_at(tt), b.pose_at(tt));
    if (d < limit) return tt;
    if (tt >= stop) break;
    t = tt + std::max(dt, closing > 0.0 ? (d - limit) / closing : stop - tt);
  }
  return std::nullopt;
}

double reference_min_separation(const Trajectory& a, const Trajectory& b, double t0, double t1, double dt) {
  const double closing = a.max_speed_in_s() + b.max_speed_in_s();
  double best = std::numeric_limits<double>::infinity();
  const double stop = std::min(t1, std::max(a.end_s(), b.end_s()) + dt);
  for (double t = t0;;) {
    const double tt = std::min(t, stop);
    const double d = centre_distance(a.pose_at(tt), b.pose_at(tt));
    best = std::min(best, d);
    if (tt >= stop) break;
    const double slack = d - best + 0.5 * dt * closing;
    t = tt + std::max(dt, closing > 0.0 ? (slack - 0.5 * dt * closing) / closing : stop - tt);
  }
  return best;
}

// A random robot in a 70 x 70 in square: parked (one in five), or a route
// of 1-4 legs with up to two pauses, starting within the first 3 s.
Trajectory random_trajectory(std::mt19937& rng) {
  std::uniform_real_distribution<double> coord(0.0, 70.0), heading(-kPi, kPi), unit(0.0, 1.0);
  const Pose2 start{coord(rng), coord(rng), heading(rng)};
  const double t_start = 3.0 * unit(rng);
  if (unit(rng) < 0.2) return Trajectory::stationary(start, t_start);
  Route r;
  r.waypoints = {{start.x, start.y}};
  const int legs = 1 + static_cast<int>(4.0 * unit(rng)) % 4;
  for (int i = 0; i < legs; ++i) r.waypoints.push_back({coord(rng), coord(rng)});
  const double length = r.length_in();
  for (int i = 0, n = static_cast<int>(3.0 * unit(rng)); i < n; ++i)
    r.pauses.push_back({length * unit(rng), 0.25 * std::floor(1.0 + 40.0 * unit(rng)), "test", "", 0.0});
  MotionLimits m;
  m.max_speed_mm_s = 100.0 + 300.0 * unit(rng);
  return Trajectory::from_route(start, r, m, t_start);
}

bool same_pose(const Pose2& a, const Pose2& b) { return a.x == b.x && a.y == b.y && a.theta == b.theta; }

}  // namespace

class ConflictChecksTest : public CppUnit::TestFixture {
  CPPUNIT_TEST_SUITE(ConflictChecksTest);
  CPPUNIT_TEST(cursor_gives_pose_at_poses_and_bounds_hold_them);
  CPPUNIT_TEST(conflict_times_equal_the_reference);
  CPPUNIT_TEST(min_separation_equals_the_reference);
  CPPUNIT_TEST(bounds_distance_is_a_lower_bound);
  CPPUNIT_TEST_SUITE_END();

 public:
  void cursor_gives_pose_at_poses_and_bounds_hold_them() {
    std::mt19937 rng(7);
    for (int n = 0; n < 300; ++n) {
      const Trajectory t = random_trajectory(rng);
      Trajectory::Cursor c(t), positions(t);
      const Trajectory::Bounds& b = t.bounds();
      const std::string what = "trajectory " + std::to_string(n);
      // Samples before the start, at every step's ends, in between and after the end.
      std::vector<double> times{t.start_s() - 1.0, t.start_s()};
      for (const Step& s : t.steps()) {
        times.push_back(s.t_start_s);
        times.push_back(s.t_start_s + 0.37 * s.duration_s);
        times.push_back(s.t_end_s());
      }
      times.push_back(t.end_s() + 5.0);
      for (double tt : times) {
        const Pose2 want = t.pose_at(tt), got = c.pose_at(tt);
        CPPUNIT_ASSERT_MESSAGE(what + " at t=" + std::to_string(tt), same_pose(want, got));
        const Point2 at = positions.position_at(tt);
        CPPUNIT_ASSERT_MESSAGE(what + " position at t=" + std::to_string(tt), at.x == want.x && at.y == want.y);
        // Where the cursor says the robot stays put, pose_at agrees.
        const double until = std::min(positions.fixed_until(), tt + 100.0);
        for (double later = tt; later < until; later += std::max(0.01, 0.1 * (until - tt))) {
          const Pose2 p = t.pose_at(later);
          CPPUNIT_ASSERT_MESSAGE(what + " moved at t=" + std::to_string(later), p.x == at.x && p.y == at.y);
        }
        CPPUNIT_ASSERT_MESSAGE(what + " outside its bounds at t=" + std::to_string(tt),
                               want.x >= b.min_x - kBoundsRounding && want.x <= b.max_x + kBoundsRounding &&
                                   want.y >= b.min_y - kBoundsRounding && want.y <= b.max_y + kBoundsRounding);
      }
    }
  }

  void conflict_times_equal_the_reference() {
    std::mt19937 rng(11);
    int conflicts = 0, clear = 0;
    for (int n = 0; n < 2000; ++n) {
      const Trajectory a = random_trajectory(rng), b = random_trajectory(rng);
      for (double threshold : {5.0, 15.4}) {
        const double t0 = (n % 3) * 0.7, t1 = n % 5 == 0 ? t0 + 4.0 : t0 + 300.0;
        const auto want = reference_conflict_time(a, b, t0, t1, threshold, 0.05);
        const auto got = first_conflict_time(a, b, t0, t1, threshold, 0.05);
        const std::string what = "pair " + std::to_string(n) + " threshold " + std::to_string(threshold);
        CPPUNIT_ASSERT_EQUAL_MESSAGE(what, want.has_value(), got.has_value());
        if (want) CPPUNIT_ASSERT_EQUAL_MESSAGE(what, *want, *got);
        ++(want ? conflicts : clear);
      }
    }
    // Both outcomes well represented, or the comparison proves little.
    CPPUNIT_ASSERT_MESSAGE(std::to_string(conflicts) + " conflicts", conflicts > 500);
    CPPUNIT_ASSERT_MESSAGE(std::to_string(clear) + " clear pairs", clear > 500);
  }

  void min_separation_equals_the_reference() {
    std::mt19937 rng(13);
    for (int n = 0; n < 1000; ++n) {
      const Trajectory a = random_trajectory(rng), b = random_trajectory(rng);
      const double t0 = (n % 4) * 0.5;
      CPPUNIT_ASSERT_EQUAL_MESSAGE("pair " + std::to_string(n), reference_min_separation(a, b, t0, t0 + 300.0, 0.05),
                                   min_separation(a, b, t0, t0 + 300.0, 0.05));
    }
  }

  void bounds_distance_is_a_lower_bound() {
    std::mt19937 rng(17);
    int apart = 0;
    for (int n = 0; n < 500; ++n) {
      const Trajectory a = random_trajectory(rng), b = random_trajectory(rng);
      const double lower = bounds_distance(a, b);
      if (lower > 0.0) ++apart;
      CPPUNIT_ASSERT_MESSAGE("pair " + std::to_string(n),
                             reference_min_separation(a, b, 0.0, 300.0, 0.05) >= lower - kBoundsRounding);
    }
    CPPUNIT_ASSERT_MESSAGE(std::to_string(apart) + " pairs with boxes apart", apart > 20);
  }
};

CPPUNIT_TEST_SUITE_REGISTRATION(ConflictChecksTest);
