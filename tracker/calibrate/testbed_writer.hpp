#pragma once
// The `cameras:` section of a testbed file. Each camera gets its own
// calibration file (calibration_file.hpp) and the section points at it (keys the testbed loader
// accepts: id, source, size, calibration):
//   cameras:
//     - {id: cam0, source: virtual, size: [640, 480], calibration: cam0.calib.yml}
#include <string>
#include <vector>

#include "tracker/calibrate/calibration.hpp"
#include "tracker/calibrate/calibration_file.hpp"  // a section refers to calibration files

namespace mint::tracker::calibrate {

// `calibration_files[i]` is how the section refers to camera i's file.
std::string cameras_section_yaml(const std::vector<CameraCalibration>& cameras,
                                 const std::vector<std::string>& calibration_files);

// Writes <dir>/<id>.calib.yml for every camera and <dir>/cameras.yml (the
// section, referring to them by relative name). Returns the section's path.
// Throws CalibrationError if a file cannot be written.
std::string write_testbed_cameras(const std::vector<CameraCalibration>& cameras, const std::string& dir);

}  // namespace mint::tracker::calibrate
