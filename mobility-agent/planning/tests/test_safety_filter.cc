// Safety filter: robots on collision courses are kept apart in closed loop,
// free robots are left alone, walls hold, infeasible states stop everyone.
#include <cppunit/extensions/HelperMacros.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

#include "mobility-agent/planning/safety_filter.hpp"

using namespace mint;
using namespace mint::agent::planning;

namespace {

SafetyFilterConfig config() {
  SafetyFilterConfig c;
  c.min_separation_in = 14.4;
  c.arena = {144, 120};
  c.wall_clearance_in = 7.7;
  c.dt_s = 0.05;
  return c;
}

double min_pair_distance(const std::vector<Point2>& p) {
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < p.size(); ++i)
    for (size_t j = i + 1; j < p.size(); ++j) best = std::min(best, distance(p[i], p[j]));
  return best;
}

// Closed loop: every dt the filter sees the true positions and the robots
// then move with the filtered velocities (checked at 10 sub-steps).
double run_planar(const SafetyFilter& f, std::vector<Point2> pos, const std::vector<Point2>& desired, double seconds,
                  std::vector<Point2>* final_pos = nullptr) {
  double best = min_pair_distance(pos);
  const double dt = f.config().dt_s;
  for (double t = 0; t < seconds; t += dt) {
    const PlanarFilterResult r = f.filter_planar(pos, desired);
    CPPUNIT_ASSERT(!r.stopped);
    for (int k = 0; k < 10; ++k) {
      for (size_t i = 0; i < pos.size(); ++i) {
        pos[i].x += 0.1 * dt * r.velocities[i].x;
        pos[i].y += 0.1 * dt * r.velocities[i].y;
      }
      best = std::min(best, min_pair_distance(pos));
    }
  }
  if (final_pos) *final_pos = pos;
  return best;
}

}  // namespace

class SafetyFilterTest : public CppUnit::TestFixture {
  CPPUNIT_TEST_SUITE(SafetyFilterTest);
  CPPUNIT_TEST(head_on_planar_robots_never_get_too_close);
  CPPUNIT_TEST(offset_robots_slide_past_each_other);
  CPPUNIT_TEST(four_robots_converging_keep_apart);
  CPPUNIT_TEST(differential_drive_robots_on_collision_course_keep_apart);
  CPPUNIT_TEST(safe_commands_are_left_alone);
  CPPUNIT_TEST(robot_is_kept_inside_the_arena);
  CPPUNIT_TEST(infeasible_state_stops_everyone);
  CPPUNIT_TEST(latency_is_compensated_with_current_velocities);
  CPPUNIT_TEST(bad_input_is_rejected);
  CPPUNIT_TEST(proven_infeasible_states_give_the_swept_result);
  CPPUNIT_TEST_SUITE_END();

 public:
  void head_on_planar_robots_never_get_too_close() {
    SafetyFilter f(config());
    const double best = run_planar(f, {{40, 60}, {100, 60}}, {{15, 0}, {-15, 0}}, 8.0);
    CPPUNIT_ASSERT(best >= 14.4 - 1e-9);
    CPPUNIT_ASSERT(best < 15.0);  // minimally invasive: they do get close
  }

  void offset_robots_slide_past_each_other() {
    SafetyFilter f(config());
    std::vector<Point2> end;
    const double best = run_planar(f, {{30, 62}, {110, 58}}, {{12, 0}, {-12, 0}}, 12.0, &end);
    CPPUNIT_ASSERT(best >= 14.4 - 1e-9);
    CPPUNIT_ASSERT(end[0].x > end[1].x);  // they got past each other, no deadlock
  }

  void four_robots_converging_keep_apart() {
    SafetyFilter f(config());
    const double best =
        run_planar(f, {{72, 20}, {72, 100}, {22, 60}, {122, 60}}, {{0, 10}, {0, -10}, {10, 0}, {-10, 0}}, 8.0);
    CPPUNIT_ASSERT(best >= 14.4 - 1e-9);
  }

  void differential_drive_robots_on_collision_course_keep_apart() {
    SafetyFilter f(config());
    std::vector<Pose2> pose{{40, 60, 0.0}, {100, 61, kPi}};
    const std::vector<Velocity> desired{{12.0, 0.0}, {12.0, 0.0}};
    const double dt = f.config().dt_s;
    double best = std::numeric_limits<double>::infinity();
    bool modified = false;
    for (double t = 0; t < 8.0; t += dt) {
      const UnicycleFilterResult r = f.filter_unicycle(pose, desired);
      CPPUNIT_ASSERT(!r.stopped);
      modified = modified || r.modified[0] || r.modified[1];
      for (int k = 0; k < 20; ++k) {
        for (size_t i = 0; i < pose.size(); ++i) {
          const double h = 0.05 * dt;
          const double mid = pose[i].theta + 0.5 * h * r.commands[i].omega_rad_s;
          pose[i].x += h * r.commands[i].v_in_s * std::cos(mid);
          pose[i].y += h * r.commands[i].v_in_s * std::sin(mid);
          pose[i].theta = wrap_angle(pose[i].theta + h * r.commands[i].omega_rad_s);
          CPPUNIT_ASSERT(std::abs(r.commands[i].v_in_s) <= f.config().max_speed_in_s + 1e-6);
          CPPUNIT_ASSERT(std::abs(r.commands[i].omega_rad_s) <= f.config().max_turn_rate_rad_s + 1e-6);
        }
        best = std::min(best, distance(pose[0], pose[1]));
      }
    }
    CPPUNIT_ASSERT(modified);
    // Centres: the control-point model leaves a small error from turning within a period.
    CPPUNIT_ASSERT(best >= 14.4 - 0.05);
  }

  void safe_commands_are_left_alone() {
    SafetyFilter f(config());
    const PlanarFilterResult r = f.filter_planar({{30, 30}, {110, 90}}, {{5, 3}, {-4, 2}});
    CPPUNIT_ASSERT(!r.modified[0] && !r.modified[1]);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(5.0, r.velocities[0].x, 1e-9);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(2.0, r.velocities[1].y, 1e-9);
    const UnicycleFilterResult u = f.filter_unicycle({{30, 30, 0.3}, {110, 90, 2.0}}, {{8, 0.2}, {0, -1.0}});
    CPPUNIT_ASSERT(!u.modified[0] && !u.modified[1]);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(8.0, u.commands[0].v_in_s, 1e-6);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(-1.0, u.commands[1].omega_rad_s, 1e-6);
  }

  void robot_is_kept_inside_the_arena() {
    SafetyFilter f(config());
    std::vector<Point2> pos{{20, 60}};
    for (double t = 0; t < 5.0; t += f.config().dt_s) {
      const PlanarFilterResult r = f.filter_planar(pos, {{-15, 0}});
      pos[0].x += f.config().dt_s * r.velocities[0].x;
      CPPUNIT_ASSERT(pos[0].x >= 7.7 - 1e-9);
    }
    CPPUNIT_ASSERT(pos[0].x < 7.8);  // it did drive up to the limit
  }

  void infeasible_state_stops_everyone() {
    SafetyFilter f(config());
    // Already overlapping far more than one period at full speed can repair.
    const PlanarFilterResult r = f.filter_planar({{60, 60}, {62, 60}, {100, 100}}, {{1, 0}, {-1, 0}, {3, 0}});
    CPPUNIT_ASSERT(r.stopped);
    CPPUNIT_ASSERT(!r.reason.empty());
    for (const Point2& v : r.velocities) CPPUNIT_ASSERT(v.x == 0.0 && v.y == 0.0);
  }

  void latency_is_compensated_with_current_velocities() {
    // Commands take effect one period after the poses were captured.
    SafetyFilterConfig c = config();
    c.latency_s = c.dt_s;
    c.kappa = 1.0;  // let the gap close as fast as allowed: latency would then bite
    SafetyFilter f(c);
    std::vector<Point2> pos{{40, 60}, {100, 60}};
    const std::vector<Point2> desired{{18, 0}, {-18, 0}};
    std::vector<Point2> applying{{0, 0}, {0, 0}};  // what the robots do during this period
    double best = distance(pos[0], pos[1]);
    for (double t = 0; t < 6.0; t += c.dt_s) {
      const PlanarFilterResult r = f.filter_planar(pos, desired, applying);
      CPPUNIT_ASSERT(!r.stopped);
      for (int k = 0; k < 10; ++k) {
        for (size_t i = 0; i < pos.size(); ++i) {
          pos[i].x += 0.1 * c.dt_s * applying[i].x;
          pos[i].y += 0.1 * c.dt_s * applying[i].y;
        }
        best = std::min(best, distance(pos[0], pos[1]));
      }
      applying = r.velocities;  // takes effect from the next period
    }
    CPPUNIT_ASSERT(best >= 14.4 - 1e-9);
    CPPUNIT_ASSERT(best < 15.0);
  }

  // The shortcut for problems proven infeasible must not change a result:
  // seeded crowded states (robots against walls and each other, unicycles
  // and point robots) filtered with and without it agree exactly, apart from
  // the sweeps it saves; both outcomes occur.
  void proven_infeasible_states_give_the_swept_result() {
    SafetyFilterConfig fast_cfg = config(), swept_cfg = config();
    fast_cfg.lookahead_in = swept_cfg.lookahead_in = 0.3;  // the controller's small lateral limit
    fast_cfg.max_sweeps = swept_cfg.max_sweeps = 300;
    swept_cfg.skip_proven_infeasible = false;
    const SafetyFilter fast(fast_cfg), swept(swept_cfg);
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> x(4.0, 70.0), y(4.0, 70.0), heading(-kPi, kPi), speed(-15.0, 15.0);
    int shortcut = 0, feasible = 0;
    for (int n = 0; n < 300; ++n) {
      std::vector<Pose2> poses;
      std::vector<Velocity> wanted;
      std::vector<Point2> points, planar;
      for (int i = 0; i < 3; ++i) {
        poses.push_back({x(rng), y(rng), heading(rng)});
        wanted.push_back({speed(rng), 0.0});
        points.push_back({poses.back().x, poses.back().y});
        planar.push_back({speed(rng), speed(rng)});
      }
      const std::string what = "state " + std::to_string(n);
      const UnicycleFilterResult a = fast.filter_unicycle(poses, wanted), b = swept.filter_unicycle(poses, wanted);
      CPPUNIT_ASSERT_EQUAL_MESSAGE(what, b.stopped, a.stopped);
      CPPUNIT_ASSERT_EQUAL_MESSAGE(what, b.reason, a.reason);
      CPPUNIT_ASSERT_MESSAGE(what, a.modified == b.modified);
      for (size_t i = 0; i < a.commands.size(); ++i) {
        CPPUNIT_ASSERT_EQUAL_MESSAGE(what, b.commands[i].v_in_s, a.commands[i].v_in_s);
        CPPUNIT_ASSERT_EQUAL_MESSAGE(what, b.commands[i].omega_rad_s, a.commands[i].omega_rad_s);
      }
      if (a.sweeps != b.sweeps) {
        CPPUNIT_ASSERT_MESSAGE(what + ": sweeps differ on a feasible state", a.stopped && a.sweeps == 0);
        ++shortcut;
      }
      if (!b.stopped) ++feasible;
      const PlanarFilterResult p = fast.filter_planar(points, planar), q = swept.filter_planar(points, planar);
      CPPUNIT_ASSERT_EQUAL_MESSAGE(what + " planar", q.stopped, p.stopped);
      CPPUNIT_ASSERT_MESSAGE(what + " planar", p.modified == q.modified);
      for (size_t i = 0; i < p.velocities.size(); ++i) {
        CPPUNIT_ASSERT_EQUAL_MESSAGE(what + " planar", q.velocities[i].x, p.velocities[i].x);
        CPPUNIT_ASSERT_EQUAL_MESSAGE(what + " planar", q.velocities[i].y, p.velocities[i].y);
      }
    }
    CPPUNIT_ASSERT_MESSAGE(std::to_string(shortcut) + " states proven infeasible", shortcut > 20);
    CPPUNIT_ASSERT_MESSAGE(std::to_string(feasible) + " feasible states", feasible > 20);
  }

  void bad_input_is_rejected() {
    SafetyFilter f(config());
    CPPUNIT_ASSERT_THROW(f.filter_planar({{1, 1}}, {}), std::invalid_argument);
    CPPUNIT_ASSERT_THROW(f.filter_planar({{NAN, 1}}, {{0, 0}}), std::invalid_argument);
    CPPUNIT_ASSERT_THROW(f.filter_planar({{1, 1}}, {{0, 0}}, {{0, 0}, {1, 1}}), std::invalid_argument);
    SafetyFilterConfig c = config();
    c.kappa = 2.0;
    CPPUNIT_ASSERT_THROW(SafetyFilter{c}, std::invalid_argument);
  }
};

CPPUNIT_TEST_SUITE_REGISTRATION(SafetyFilterTest);
