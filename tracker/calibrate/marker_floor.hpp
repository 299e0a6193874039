#pragma once
// A floor plan of the layout's markers: white floor, black ArUco markers at
// their surveyed corners. Print it to lay out the real floor, or use it as a
// virtual camera's floor texture to calibrate virtual cameras the same way
// as real ones.
#include <opencv2/core.hpp>

#include "tracker/calibrate/calibration.hpp"

namespace mint::tracker::calibrate {

// Grayscale image covering the arena at `px_per_in`; pixel (u, v) has its
// centre at arena ((u + 0.5) / px_per_in, height_in - (v + 0.5) / px_per_in).
cv::Mat draw_marker_floor(const MarkerLayout& layout, double arena_width_in, double arena_height_in, double px_per_in);

// The arena -> floor-image pixel transform draw_marker_floor() uses.
cv::Matx33d arena_to_floor_px(double arena_height_in, double px_per_in);

}  // namespace mint::tracker::calibrate
