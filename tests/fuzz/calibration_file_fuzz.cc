// The calibration loaders of tracker/calibrate: a camera's calibration file
// and the floor-marker layout. Input: [which][file bytes].
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "fuzz_support.hpp"
#include "tracker/calibrate/calibration.hpp"
#include "tracker/calibrate/calibration_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const mint::fuzz::ScratchFile file(".yml");
  if (size == 0) return 0;
  const std::string& path = file.write(data + 1, size - 1);
  try {
    if (data[0] & 1) {
      (void)mint::tracker::calibrate::load_marker_layout(path);
    } else {
      const mint::tracker::calibrate::CameraCalibration c = mint::tracker::calibrate::load_calibration_file(path);
      (void)mint::tracker::calibrate::to_camera_model(c);
    }
  } catch (const std::exception& e) {
    if (std::string(e.what()).find(path) == std::string::npos) {
      std::fprintf(stderr, "%s error that does not name the file: %s\n", "calibration", e.what());
      __builtin_trap();
    }
  }
  return 0;
}
