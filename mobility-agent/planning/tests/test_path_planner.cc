// Single-robot path planning: shortest detours, clear errors, drift escape.
#include <cppunit/extensions/HelperMacros.h>

#include <cmath>
#include <stdexcept>

#include "mobility-agent/planning/path_planner.hpp"
#include "mobility-agent/planning/tests/planning_test_support.hpp"

using namespace mint;
using namespace mint::agent::planning;
using namespace mint::agent::planning::testing;

namespace {

const Polygon kBox{{60, 50}, {84, 50}, {84, 70}, {60, 70}};

PlannerConfig config() {
  PlannerConfig c;
  c.robot_radius_in = 6.7;
  c.margin_in = 1.0;
  c.circle_segments = 32;
  return c;
}

// Exact shortest path from (30, 60) to (114, 60) around kBox inflated by c:
// tangent to the rounded corner, along the top, tangent down again.
double exact_detour_length(double c) {
  const double dx = 30.0, dy = 10.0;
  const double d = std::hypot(dx, dy);
  const double tangent = std::sqrt(d * d - c * c);
  const double turn = std::atan2(dy, dx) + std::asin(c / d);
  return 2.0 * (tangent + c * turn) + 24.0;
}

}  // namespace

class PathPlannerTest : public CppUnit::TestFixture {
  CPPUNIT_TEST_SUITE(PathPlannerTest);
  CPPUNIT_TEST(straight_line_when_nothing_is_in_the_way);
  CPPUNIT_TEST(detour_is_close_to_the_true_shortest_path);
  CPPUNIT_TEST(detour_around_non_convex_obstacle_keeps_clearance);
  CPPUNIT_TEST(target_outside_arena_is_reported);
  CPPUNIT_TEST(target_too_close_to_wall_is_reported);
  CPPUNIT_TEST(target_inside_obstacle_or_its_inflation_is_reported);
  CPPUNIT_TEST(unreachable_target_is_reported);
  CPPUNIT_TEST(drifted_start_escapes_by_the_shortest_way);
  CPPUNIT_TEST(start_inside_the_obstacle_itself_is_reported);
  CPPUNIT_TEST(extra_regions_block_like_obstacles);
  CPPUNIT_TEST(bad_obstacle_is_rejected_with_its_index);
  CPPUNIT_TEST_SUITE_END();

 public:
  void straight_line_when_nothing_is_in_the_way() {
    PathPlanner planner({144, 120}, {kBox}, config());
    const PathResult r = planner.plan({20, 20}, {120, 30});
    CPPUNIT_ASSERT_MESSAGE(r.reason, r.ok());
    CPPUNIT_ASSERT_EQUAL(size_t{2}, r.waypoints.size());
    CPPUNIT_ASSERT_DOUBLES_EQUAL(std::hypot(100.0, 10.0), r.length_in, 1e-9);
  }

  void detour_is_close_to_the_true_shortest_path() {
    PathPlanner planner({144, 120}, {kBox}, config());
    const PathResult r = planner.plan({30, 60}, {114, 60});
    CPPUNIT_ASSERT_MESSAGE(r.reason, r.ok());
    const double exact = exact_detour_length(7.7);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(r.length_in, path_length(r.waypoints), 1e-9);
    CPPUNIT_ASSERT(r.length_in >= exact - 1e-6);   // cannot beat the true shortest path
    CPPUNIT_ASSERT(r.length_in <= exact * 1.002);  // 32-gon: within 0.2 %
    CPPUNIT_ASSERT(path_clearance(r.waypoints, kBox) >= 7.7 - 1e-6);
    // Straight-line distance is 84 in; the detour is longer but not wildly.
    CPPUNIT_ASSERT(r.length_in > 84.0);
  }

  void detour_around_non_convex_obstacle_keeps_clearance() {
    // A C-shaped wall open to the right with the target inside the cup.
    const Polygon cup{{50, 30}, {100, 30}, {100, 40}, {62, 40}, {62, 80}, {100, 80}, {100, 90}, {50, 90}};
    PathPlanner planner({144, 120}, {cup}, config());
    const PathResult r = planner.plan({20, 60}, {85, 60});
    CPPUNIT_ASSERT_MESSAGE(r.reason, r.ok());
    CPPUNIT_ASSERT(r.waypoints.size() >= 4);  // around a corner of the cup and back in
    CPPUNIT_ASSERT(path_clearance(r.waypoints, cup) >= 7.7 - 1e-6);
    for (const Point2& p : r.waypoints)
      CPPUNIT_ASSERT(p.x >= 7.7 - 1e-6 && p.y >= 7.7 - 1e-6 && p.y <= 120 - 7.7 + 1e-6);
  }

  void target_outside_arena_is_reported() {
    PathPlanner planner({144, 120}, {kBox}, config());
    const PathResult r = planner.plan({20, 20}, {150, 60});
    CPPUNIT_ASSERT(r.status == PathStatus::target_outside_arena);
    CPPUNIT_ASSERT(r.reason.find("outside the arena") != std::string::npos);
    CPPUNIT_ASSERT(r.waypoints.empty());
  }

  void target_too_close_to_wall_is_reported() {
    PathPlanner planner({144, 120}, {kBox}, config());
    const PathResult r = planner.plan({20, 20}, {3, 60});
    CPPUNIT_ASSERT(r.status == PathStatus::target_too_close_to_wall);
    CPPUNIT_ASSERT(r.reason.find("wall") != std::string::npos);
  }

  void target_inside_obstacle_or_its_inflation_is_reported() {
    PathPlanner planner({144, 120}, {kBox}, config());
    PathResult r = planner.plan({20, 20}, {72, 60});
    CPPUNIT_ASSERT(r.status == PathStatus::target_in_obstacle);
    CPPUNIT_ASSERT_EQUAL(std::string("obstacle 0"), r.blocking);
    r = planner.plan({20, 20}, {55, 60});  // 5 in from the box: the robot does not fit
    CPPUNIT_ASSERT(r.status == PathStatus::target_in_obstacle);
    r = planner.plan({20, 20}, {52, 60});  // 8 in from the box: fits
    CPPUNIT_ASSERT_MESSAGE(r.reason, r.ok());
  }

  void unreachable_target_is_reported() {
    // A wall across the whole arena.
    const Polygon wall{{70, 0}, {74, 0}, {74, 120}, {70, 120}};
    PathPlanner planner({144, 120}, {wall}, config());
    const PathResult r = planner.plan({20, 60}, {120, 60});
    CPPUNIT_ASSERT(r.status == PathStatus::unreachable);
    CPPUNIT_ASSERT(r.reason.find("unreachable") != std::string::npos);
    // A gap narrower than the robot (10 in) is as good as a wall.
    const Polygon lower{{70, 0}, {74, 0}, {74, 55}, {70, 55}};
    const Polygon upper{{70, 65}, {74, 65}, {74, 120}, {70, 120}};
    PathPlanner gap({144, 120}, {lower, upper}, config());
    CPPUNIT_ASSERT(gap.plan({20, 60}, {120, 60}).status == PathStatus::unreachable);
  }

  void drifted_start_escapes_by_the_shortest_way() {
    PathPlanner planner({144, 120}, {kBox}, config());
    // 5 in left of the box, inside its 7.7 in inflation.
    const PathResult r = planner.plan({55, 60}, {20, 100});
    CPPUNIT_ASSERT_MESSAGE(r.reason, r.ok());
    CPPUNIT_ASSERT(r.escaped_start);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(55.0, r.waypoints[0].x, 1e-12);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(60.0 - 7.7, r.waypoints[1].x, 1e-6);  // straight out to the left
    CPPUNIT_ASSERT_DOUBLES_EQUAL(60.0, r.waypoints[1].y, 1e-6);
    // Drift through the wall band too: out towards the free space.
    const PathResult w = planner.plan({4, 60}, {30, 60});
    CPPUNIT_ASSERT_MESSAGE(w.reason, w.ok());
    CPPUNIT_ASSERT(w.escaped_start);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(7.7, w.waypoints[1].x, 1e-6);
  }

  void start_inside_the_obstacle_itself_is_reported() {
    PathPlanner planner({144, 120}, {kBox}, config());
    const PathResult r = planner.plan({70, 60}, {20, 20});
    CPPUNIT_ASSERT(r.status == PathStatus::start_in_obstacle);
    CPPUNIT_ASSERT(planner.plan({-1, 60}, {20, 20}).status == PathStatus::start_outside_arena);
    CPPUNIT_ASSERT(planner.plan({NAN, 60}, {20, 20}).status == PathStatus::invalid_input);
  }

  void extra_regions_block_like_obstacles() {
    PathPlanner planner({144, 120}, {}, config());
    const std::vector<ConvexRegion> parked{disc_region({72, 60}, 14.4, 32, "robot r9")};
    const PathResult r = planner.plan({30, 60}, {114, 60}, parked);
    CPPUNIT_ASSERT_MESSAGE(r.reason, r.ok());
    CPPUNIT_ASSERT(r.waypoints.size() > 2);
    for (size_t i = 1; i < r.waypoints.size(); ++i) {
      const Point2 c = closest_point_on_segment({72, 60}, r.waypoints[i - 1], r.waypoints[i]);
      CPPUNIT_ASSERT(distance(c, {72, 60}) >= 14.4 - 1e-6);
    }
    const PathResult blocked = planner.plan({30, 60}, {75, 60}, parked);
    CPPUNIT_ASSERT(blocked.status == PathStatus::target_in_obstacle);
    CPPUNIT_ASSERT_EQUAL(std::string("robot r9"), blocked.blocking);
  }

  void bad_obstacle_is_rejected_with_its_index() {
    const Polygon bowtie{{10, 10}, {20, 20}, {20, 10}, {10, 20}};
    try {
      PathPlanner planner({144, 120}, {kBox, bowtie}, config());
      CPPUNIT_FAIL("self-intersecting obstacle accepted");
    } catch (const std::invalid_argument& e) {
      CPPUNIT_ASSERT(std::string(e.what()).find("obstacle 1") != std::string::npos);
    }
    CPPUNIT_ASSERT_THROW(PathPlanner({0, 120}, {}, config()), std::invalid_argument);
  }
};

CPPUNIT_TEST_SUITE_REGISTRATION(PathPlannerTest);
