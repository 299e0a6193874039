#pragma once
// A camera's calibration file (everything the fit found), written by
// mint-calibrate and read by whoever builds the camera model (the closed-loop
// testbed, the camera server, the tracking bench):
//   camera: cam0
//   size: [640, 480]
//   homography: [h00, ..., h22]          # undistorted px -> arena in, row-major
//   distortion: {camera_matrix: [9 numbers], k1: .., k2: ..}   # only if fitted
//   reprojection_rms_px: 0.12
//   ...
#include <string>

#include "tracker/calibrate/calibration.hpp"
#include "tracker/camera_model.hpp"

namespace mint::tracker::calibrate {

std::string calibration_file_yaml(const CameraCalibration& camera);

// Reads a calibration file written by calibration_file_yaml(). Throws
// CalibrationError naming the file and field of a problem.
CameraCalibration load_calibration_file(const std::string& path);

// The tracker's camera model of a calibration.
tracker::CameraModel to_camera_model(const CameraCalibration& camera);

}  // namespace mint::tracker::calibrate
