#pragma once
// Coverage check: where on the arena can some camera see? Each camera's
// footprint is its image border mapped onto the floor; the arena is sampled
// on a grid, and uncovered cells are grouped into gap regions reported in
// arena inches.
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "tracker/calibrate/calibration.hpp"
#include "mint/geometry.hpp"

namespace mint::tracker::calibrate {

struct Footprint {
  std::string camera_id;
  Polygon polygon_in;  // image border on the floor, CCW not guaranteed
};

// Image border (sampled along the edges so distortion bends it correctly)
// mapped to arena inches.
Footprint camera_footprint(const CameraCalibration& camera, int samples_per_edge = 16);

struct CoverageOptions {
  double grid_in = 1.0;    // sampling step
  double margin_in = 0.0;  // a point counts as covered only this far inside a footprint
};

struct GapRegion {
  double min_x_in = 0, min_y_in = 0, max_x_in = 0, max_y_in = 0;  // bounding rectangle
  double area_in2 = 0;                                            // sampled area
  Polygon outline_in;  // outer boundary of the sampled cells (holes not listed)
};

struct CoverageReport {
  double arena_width_in = 0, arena_height_in = 0;
  std::vector<Footprint> footprints;
  std::vector<GapRegion> gaps;  // largest first
  double covered_fraction = 0;  // of sampled cells
  // Cells covered by >= 2 cameras (seams), as a fraction of all cells.
  double overlap_fraction = 0;
  // The sampling grid: 255 = uncovered; row 0 samples y = grid_in / 2.
  cv::Mat1b uncovered;
  double grid_in = 1.0;
};

CoverageReport check_coverage(const std::vector<CameraCalibration>& cameras, double arena_width_in,
                              double arena_height_in, const CoverageOptions& options = {});

// Arena drawing: footprints (one colour each, labelled), seams, gaps hatched
// red. `px_per_in` sets the image scale; arena y points up in the drawing.
cv::Mat draw_coverage(const CoverageReport& report, double px_per_in = 4.0);

// One-line human summary per gap ("gap 1: x 60.0-72.0 in, y 0.0-10.0 in, 95 in^2").
std::string describe_gaps(const CoverageReport& report);

}  // namespace mint::tracker::calibrate
