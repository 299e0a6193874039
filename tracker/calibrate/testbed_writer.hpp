#pragma once
// Calibration files and the `cameras:` section of a testbed file.
//
// Each camera gets its own calibration file (everything the fit found):
//   camera: cam0
//   size: [640, 480]
//   homography: [h00, ..., h22]          # undistorted px -> arena in, row-major
//   distortion: {camera_matrix: [9 numbers], k1: .., k2: ..}   # only if fitted
//   reprojection_rms_px: 0.12
//   ...
// and the testbed's cameras section points at it (keys the testbed loader
// accepts: id, source, size, calibration):
//   cameras:
//     - {id: cam0, source: virtual, size: [640, 480], calibration: cam0.calib.yml}
#include <string>
#include <vector>

#include "tracker/calibrate/calibration.hpp"
#include "tracker/camera_model.hpp"

namespace mint::calib {

std::string calibration_file_yaml(const CameraCalibration& camera);

// Reads a calibration file written by calibration_file_yaml(). Throws
// CalibrationError naming the file and field of a problem.
CameraCalibration load_calibration_file(const std::string& path);

// `calibration_files[i]` is how the section refers to camera i's file.
std::string cameras_section_yaml(const std::vector<CameraCalibration>& cameras,
                                 const std::vector<std::string>& calibration_files);

// Writes <dir>/<id>.calib.yml for every camera and <dir>/cameras.yml (the
// section, referring to them by relative name). Returns the section's path.
// Throws CalibrationError if a file cannot be written.
std::string write_testbed_cameras(const std::vector<CameraCalibration>& cameras, const std::string& dir);

// The tracker's camera model of a calibration.
tracker::CameraModel to_camera_model(const CameraCalibration& camera);

}  // namespace mint::calib
