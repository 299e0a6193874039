#pragma once
// Time parameterization for a differential-drive Roomba: each path segment
// becomes "turn in place, then drive straight", each with the driver's
// trapezoidal wheel-speed profile (ramp up at `accel`, cruise, ramp down),
// plus wait steps where the multi-robot planner inserted pauses.
// Trajectory::pose_at(t) gives the planned pose at any time.
#include <string>
#include <vector>

#include "mint/geometry.hpp"
#include "testbed/robot_model.hpp"

namespace mint::agent::planning {

struct MotionLimits {
  // Defaults follow roomba::DriverConfig: gentle start against wheel slip.
  double accel_mm_s2 = 150.0;        // wheel acceleration (ramp up)
  double decel_mm_s2 = 250.0;        // wheel deceleration (ramp down)
  double max_speed_mm_s = 200.0;     // cruise speed while driving straight
  double rotate_speed_mm_s = 100.0;  // wheel speed while turning in place
  double wheelbase_mm = testbed::nominal_wheelbase_mm(testbed::Protocol::Sci);  // Roomba wheel separation
  // Throws std::invalid_argument naming the offending field.
  void validate() const;
};

// Trapezoidal (or triangular, for short moves) profile of a distance:
// linear ramp up at `accel`, cruise at `peak`, linear ramp down at `decel`.
struct SpeedProfile {
  double distance = 0.0;  // > 0, in the unit of the speeds
  double peak = 0.0;      // highest speed reached
  double accel = 0.0;
  double decel = 0.0;
  double up_s = 0.0;      // duration of the ramp up
  double cruise_s = 0.0;  // duration at peak speed
  double down_s = 0.0;    // duration of the ramp down
  double duration() const { return up_s + cruise_s + down_s; }
  double position_at(double t) const;  // clamped to [0, duration]
  double speed_at(double t) const;
  static SpeedProfile make(double distance, double max_speed, double accel, double decel);
};

enum class StepKind { rotate, translate, wait };
const char* to_string(StepKind kind);

struct Step {
  StepKind kind = StepKind::wait;
  double t_start_s = 0.0;
  double duration_s = 0.0;
  Pose2 from;
  Pose2 to;
  double amount = 0.0;   // rotate: signed radians (CCW > 0); translate: inches; wait: 0
  SpeedProfile profile;  // rotate: wheel travel in inches; translate: inches
  std::string reason;    // wait: why the planner paused here
  std::string yield_to;  // wait: the robot it waits for (see Pause)
  double until_other_arc_in = 0.0;
  int pause_index = -1;  // wait: index into Route::pauses
  double t_end_s() const { return t_start_s + duration_s; }
};

// Where along the route (arc length from its start) to stop, and for how long.
// A pause that yields to another robot also says when it may end in terms of
// that robot's progress, so execution can resume on what the tracker sees
// rather than on the clock: resume once `yield_to` has driven
// `until_other_arc_in` along its route (or has arrived).
struct Pause {
  double at_arc_in = 0.0;
  double duration_s = 0.0;
  std::string reason;
  std::string yield_to;  // robot id, empty if not waiting for anyone
  double until_other_arc_in = 0.0;
};

struct Route {
  std::vector<Point2> waypoints;  // first = where the robot stands
  std::vector<Pause> pauses;
  double length_in() const;
  Point2 point_at_arc(double s) const;
};

struct Velocity {
  double v_in_s = 0.0;       // forward speed
  double omega_rad_s = 0.0;  // CCW turn rate
};

class Trajectory {
 public:
  Trajectory() = default;
  // Builds the timed steps; throws std::invalid_argument on bad limits or an
  // empty route. The robot starts at `start` (its heading matters for the first turn).
  static Trajectory from_route(const Pose2& start, const Route& route, const MotionLimits& limits, double t_start_s);
  // A robot that stays where it is.
  static Trajectory stationary(const Pose2& pose, double t_start_s);

  Pose2 pose_at(double t_s) const;        // start pose before, final pose after
  Velocity command_at(double t_s) const;  // what the driver should be doing at t
  double arc_at(double t_s) const;        // distance driven so far along the route
  double time_at_arc(double s_in) const;  // first time the robot reaches arc s
  double start_s() const { return t_start_; }
  double end_s() const { return t_end_; }
  const Pose2& final_pose() const { return final_; }
  const std::vector<Step>& steps() const { return steps_; }
  double max_speed_in_s() const { return max_speed_in_s_; }
  // Box around every pose pose_at can return (the conflict checks reject
  // pairs whose boxes stay apart without sampling them).
  struct Bounds {
    double min_x, min_y, max_x, max_y;
  };
  const Bounds& bounds() const { return bounds_; }

  // pose_at for times that never decrease (a conflict check's samples): walks
  // forward from the last step instead of searching, same poses as pose_at.
  class Cursor {
   public:
    explicit Cursor(const Trajectory& traj) : traj_(traj) {}
    Pose2 pose_at(double t_s);
    // pose_at's position only (no heading to compute), and until when
    // (exclusive) it stays exactly that: -inf while the robot drives.
    Point2 position_at(double t_s);
    double fixed_until() const { return fixed_until_; }

   private:
    const Step* step_for(double t_s);  // nullptr: before the start or after the end
    const Trajectory& traj_;
    size_t step_ = 0;
    double fixed_until_ = 0.0;
  };

 private:
  const Step* step_at(double t_s) const;
  static Pose2 pose_in(const Step& s, double t_s);
  void compute_bounds();
  std::vector<Step> steps_;
  std::vector<double> step_start_;  // steps_[i].t_start_s, packed for the search
  std::vector<double> arc_before_;  // route arc length at each step's start
  Pose2 start_;
  Pose2 final_;
  double t_start_ = 0.0;
  double t_end_ = 0.0;
  double max_speed_in_s_ = 0.0;
  Bounds bounds_{0.0, 0.0, 0.0, 0.0};
};

}  // namespace mint::agent::planning
