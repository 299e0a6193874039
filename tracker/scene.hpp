#pragma once
// What the virtual cameras look at: the arena floor, static obstacles, the
// robots at their TRUE poses and velocities, occluders and the lighting.
// Owned by the virtual testbed, which alone knows ground truth; the tracker
// never sees it. Cameras only read it: do not modify a Scene while a
// Tracker::track() call that captures from its cameras is running.
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "mint/geometry.hpp"

namespace mint::tracker {

struct SceneRobot {
  std::string id;
  Pose2 pose;            // at the capture time
  Point2 velocity_in_s;  // arena frame, for motion blur
  double omega_rad_s = 0.0;
  bool present = true;    // false: taken off the arena
  int palette_index = 0;  // colour patches / fiducial id (robot_top.hpp)
  double tag_edge_in = 8.0;
  cv::Mat top_bgra;  // robot_top::render() at kRobotTexturePxPerIn
};

// Something between the cameras and the floor (a cable, an arm): drawn over
// everything, in arena inches (projected as if lying on the floor).
struct Occluder {
  Polygon polygon_in;
  cv::Scalar bgr{40, 40, 40};
};

// Lighting: a global gain that can change over time, an uneven pool of
// light in the arena, and per-camera vignetting (in the camera options).
struct Lighting {
  double gain = 1.0;
  double flicker_amplitude = 0.06;  // relative, sinusoidal (mains/daylight drift)
  double flicker_period_s = 7.0;
  Point2 spot_in{72, 60};
  double spot_gain = 0.25;       // relative brightening at the spot centre
  double spot_radius_in = 45.0;  // 1-sigma
  double gain_at(double t_s) const;
};

class Scene {
 public:
  static constexpr double kFloorPxPerIn = 16.0;
  static constexpr double kRobotTexturePxPerIn = 40.0;

  // Throws std::invalid_argument for a non-positive arena.
  Scene(double width_in, double height_in, std::vector<Polygon> obstacles, unsigned seed);

  // Adds a robot carrying `tag_gray` (edge in inches); returns its index.
  // Throws std::invalid_argument on a duplicate id or a tag that does not fit.
  size_t add_robot(const std::string& id, const cv::Mat& tag_gray, double tag_edge_in, int palette_index,
                   const Pose2& pose);
  // Sets a robot's true state (throws std::out_of_range naming an unknown id).
  void set_robot_state(const std::string& id, const Pose2& pose, Point2 velocity_in_s = {}, double omega_rad_s = 0.0);
  void set_robot_present(const std::string& id, bool present);
  const SceneRobot& robot(const std::string& id) const;
  const std::vector<SceneRobot>& robots() const { return robots_; }

  double width_in() const { return width_in_; }
  double height_in() const { return height_in_; }
  const std::vector<Polygon>& obstacles() const { return obstacles_; }
  // Floor texture (BGR, obstacles painted in): pixel (i, j) centre is arena
  // ((i + 0.5) / kFloorPxPerIn, height_in - (j + 0.5) / kFloorPxPerIn).
  const cv::Mat& floor_bgr() const { return floor_; }
  // Paints flat marks (printed floor markers, tape) into the floor texture,
  // in order, so robots drive over them. Cameras copy the floor on their
  // first capture: call this before any camera captures.
  // Throws std::invalid_argument for a polygon of fewer than 3 vertices.
  void paint_floor(const std::vector<Occluder>& marks);

  Lighting lighting;
  std::vector<Occluder> occluders;

 private:
  SceneRobot& find(const std::string& id);
  double width_in_, height_in_;
  std::vector<Polygon> obstacles_;
  cv::Mat floor_;
  std::vector<SceneRobot> robots_;
};

}  // namespace mint::tracker
