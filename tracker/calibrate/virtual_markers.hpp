#pragma once
// Floor markers for virtual cameras: the layout's ArUco markers as flat
// polygons on the floor of a tracker::Scene (white quiet zone, black square,
// white data cells), so a virtual camera photographs them through its own
// (hidden) geometry, lens and degradations, and calibration proceeds from
// those pixels exactly as for a real camera.
#include <vector>

#include "tracker/calibrate/calibration.hpp"
#include "tracker/scene.hpp"
#include "tracker/virtual_camera.hpp"

namespace mint::tracker::calibrate {

// Polygons for every marker of `layout` (edges subdivided every
// `max_edge_in` so lens distortion bends them like real edges). With
// `near`, only markers within `radius_in` of it.
std::vector<tracker::Occluder> marker_polygons(const MarkerLayout& layout, double max_edge_in = 0.5,
                                               const Point2* near = nullptr, double radius_in = 0);

struct VirtualCalibrationOptions {
  CalibrationOptions fit;
  int frames_per_layout = 4;  // frames of the still floor averaged into one image (cuts sensor noise)
  double first_time_s = 0.0;  // capture times: first_time_s + k * 0.05
  // Only markers within this radius of the camera's nominal aim are laid
  // (rendering cost); <= 0 lays all.
  double marker_radius_in = 0;
  Point2 nominal_center_in;
};

// Lays each layout on an empty floor in turn, photographs it with a virtual
// camera built from `camera` (its true geometry stays inside the renderer),
// detects the markers and fits the camera from all layouts' corners.
// Throws CalibrationError like calibrate_camera().
CameraCalibration calibrate_virtual_camera(const tracker::VirtualCameraConfig& camera,
                                           const std::vector<MarkerLayout>& layouts, double arena_width_in,
                                           double arena_height_in, unsigned seed,
                                           const VirtualCalibrationOptions& options = {});

}  // namespace mint::tracker::calibrate
