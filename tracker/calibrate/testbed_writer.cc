#include "tracker/calibrate/testbed_writer.hpp"

#include <fstream>

#include <yaml-cpp/yaml.h>

namespace mint::calib {

std::string cameras_yaml(const std::vector<CameraCalibration>& cameras) {
  YAML::Emitter out;
  out.SetDoublePrecision(12);
  out << YAML::BeginMap << YAML::Key << "cameras" << YAML::Value << YAML::BeginSeq;
  for (const auto& c : cameras) {
    out << YAML::BeginMap;
    out << YAML::Key << "id" << YAML::Value << c.camera_id;
    out << YAML::Key << "source" << YAML::Value << (c.source.empty() ? std::string("virtual") : c.source);
    out << YAML::Key << "size" << YAML::Value << YAML::Flow << YAML::BeginSeq << c.image_size.width
        << c.image_size.height << YAML::EndSeq;
    out << YAML::Key << "homography" << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (int i = 0; i < 9; ++i) out << c.image_to_arena(i / 3, i % 3);
    out << YAML::EndSeq;
    if (c.distortion) {
      out << YAML::Key << "distortion" << YAML::Value << YAML::BeginMap;
      out << YAML::Key << "camera_matrix" << YAML::Value << YAML::Flow << YAML::BeginSeq;
      for (int i = 0; i < 9; ++i) out << c.distortion->camera_matrix(i / 3, i % 3);
      out << YAML::EndSeq;
      out << YAML::Key << "k1" << YAML::Value << c.distortion->k1;
      out << YAML::Key << "k2" << YAML::Value << c.distortion->k2;
      out << YAML::EndMap;
    }
    out << YAML::Key << "reprojection_rms_px" << YAML::Value << c.rms_reprojection_px;
    out << YAML::Key << "markers_used" << YAML::Value << c.markers_seen;
    out << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

void write_cameras_yaml(const std::vector<CameraCalibration>& cameras, const std::string& path) {
  std::ofstream f(path);
  if (!f) throw CalibrationError(path + ": cannot open for writing");
  f << "# written by mint-calibrate: homography maps (undistorted) image pixels to arena inches\n";
  f << cameras_yaml(cameras);
  if (!f) throw CalibrationError(path + ": write failed");
}

}  // namespace mint::calib
