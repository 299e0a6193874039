#pragma once
// The one definition of what a robot looks like from above, shared by the
// virtual camera renderer and every tracker (SIFT, colour blobs, fiducials),
// so all of them run on the very same frames.
//
// Robot frame: inches from the disc centre, +x forward (the heading of the
// robot's Pose2), +y to the robot's left. The SIFT tag is centred with its
// +x axis forward, so the tag pose IS the robot pose.
//
//            +y (left)
//      .-----------------.
//     /    [fiducial]     \        fiducial: ArUco DICT_4X4_50, id = palette
//    |   +-------------+   |                 index, centre (0, +5.3), edge 2.0 in,
//    |(B)|  SIFT tag   |(F)|  -> +x          its marker "up" towards +y
//    |   +-------------+   |       (F) front colour patch, per-robot hue
//     \                   /        (B) back colour patch, the shared back hue
//      '-----------------'
#include <string>

#include <opencv2/core.hpp>

#include "mint/geometry.hpp"

namespace mint::tracker::robot_top {

constexpr double kDiscRadiusIn = 6.7;  // Roomba: 13.4 in diameter
constexpr int kDiscGray = 62;          // body colour (gray level, BGR equal)
constexpr double kMaxTagEdgeIn = 8.4;  // larger tags would cover the patches

// Colour patches (MiNT-m style): discs at the front and the back.
constexpr double kFrontPatchX = 5.3, kFrontPatchY = 0.0, kFrontPatchRadiusIn = 0.95;
constexpr double kBackPatchX = -5.3, kBackPatchY = 0.0, kBackPatchRadiusIn = 0.95;
constexpr int kPaletteSize = 8;  // distinct front hues
constexpr double kPatchSaturation = 1.0, kPatchValue = 0.92;
// Hue of the front patch of palette index i (degrees, 0..360), and the one
// back hue all robots share (kept away from every front hue).
double front_patch_hue_deg(int palette_index);
constexpr double kBackPatchHueDeg = 300.0;  // magenta

// Fiducial (ArUco from OpenCV contrib).
constexpr int kFiducialDictionary = 0;                                       // cv::aruco::DICT_4X4_50
constexpr double kFiducialX = 0.0, kFiducialY = 5.3, kFiducialEdgeIn = 2.0;  // edge of the black square
inline int fiducial_id(int palette_index) { return palette_index % 50; }

// Robot-frame point -> arena point for a robot at `pose`.
inline Point2 to_arena(const Pose2& pose, double x, double y) {
  const double c = std::cos(pose.theta), s = std::sin(pose.theta);
  return {pose.x + c * x - s * y, pose.y + s * x + c * y};
}

// Renders the robot top (BGRA, alpha = disc coverage) at `px_per_in`, square,
// centred on the disc centre: pixel (i, j) centre is robot-frame
// ((i - c) / px_per_in, (c - j) / px_per_in) with c = (size - 1) / 2.
// Throws std::invalid_argument when the tag is too large for the layout.
cv::Mat render(const cv::Mat& tag_gray, double tag_edge_in, int palette_index, double px_per_in);

}  // namespace mint::tracker::robot_top
