#pragma once
// Writes the `cameras:` section of a testbed file from calibrations.
#include <string>
#include <vector>

#include "tracker/calibrate/calibration.hpp"

namespace mint::calib {

// YAML text of the form
//   cameras:
//     - id: cam0
//       source: virtual
//       size: [640, 480]
//       homography: [h00, h01, ..., h22]   # undistorted px -> arena in, row-major
//       distortion: {camera_matrix: [...9], k1: .., k2: ..}   # only if fitted
//       reprojection_rms_px: 0.12
std::string cameras_yaml(const std::vector<CameraCalibration>& cameras);

// Writes cameras_yaml() to `path`; throws CalibrationError if it cannot.
void write_cameras_yaml(const std::vector<CameraCalibration>& cameras, const std::string& path);

}  // namespace mint::calib
