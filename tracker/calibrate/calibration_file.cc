#include "tracker/calibrate/calibration_file.hpp"

#include <cmath>

#include <yaml-cpp/yaml.h>

namespace mint::tracker::calibrate {
namespace {

void emit_matrix(YAML::Emitter& out, const cv::Matx33d& m) {
  out << YAML::Flow << YAML::BeginSeq;
  for (int i = 0; i < 9; ++i) out << m(i / 3, i % 3);
  out << YAML::EndSeq;
}

cv::Matx33d read_matrix(const std::string& path, const YAML::Node& n, const char* field) {
  if (!n || !n.IsSequence() || n.size() != 9)
    throw CalibrationError(path + ": " + field + " must list 9 numbers (row-major 3x3)");
  cv::Matx33d m;
  try {
    for (int i = 0; i < 9; ++i) m(i / 3, i % 3) = n[i].as<double>();
  } catch (const YAML::Exception&) {
    throw CalibrationError(path + ":" + std::to_string(n.Mark().line + 1) + ": " + field + " must hold numbers");
  }
  return m;
}

}  // namespace

std::string calibration_file_yaml(const CameraCalibration& c) {
  YAML::Emitter out;
  out.SetDoublePrecision(15);
  out << YAML::Comment("written by mint-calibrate: homography maps undistorted image px to arena inches");
  out << YAML::BeginMap;
  out << YAML::Key << "camera" << YAML::Value << c.camera_id;
  out << YAML::Key << "size" << YAML::Value << YAML::Flow << YAML::BeginSeq << c.image_size.width << c.image_size.height
      << YAML::EndSeq;
  out << YAML::Key << "homography" << YAML::Value;
  emit_matrix(out, c.image_to_arena);
  if (c.distortion) {
    out << YAML::Key << "distortion" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "camera_matrix" << YAML::Value;
    emit_matrix(out, c.distortion->camera_matrix);
    out << YAML::Key << "k1" << YAML::Value << c.distortion->k1;
    out << YAML::Key << "k2" << YAML::Value << c.distortion->k2;
    out << YAML::EndMap;
  }
  out << YAML::Key << "reprojection_rms_px" << YAML::Value << c.rms_reprojection_px;
  out << YAML::Key << "reprojection_max_px" << YAML::Value << c.max_reprojection_px;
  out << YAML::Key << "floor_rms_in" << YAML::Value << c.rms_error_in;
  out << YAML::Key << "markers_seen" << YAML::Value << c.markers_seen;
  out << YAML::Key << "corners_used" << YAML::Value << c.corners_used;
  out << YAML::Key << "corners_rejected" << YAML::Value << c.corners_rejected;
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

CameraCalibration load_calibration_file(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw CalibrationError(path + ": cannot read calibration file");
  } catch (const YAML::Exception& e) {
    throw CalibrationError(path + ":" + std::to_string(e.mark.line + 1) + ": not valid YAML: " + e.msg);
  }
  if (!root.IsMap()) throw CalibrationError(path + ": a calibration file is a YAML mapping");
  CameraCalibration c;
  try {
    c.camera_id = root["camera"] ? root["camera"].as<std::string>() : std::string();
    const YAML::Node size = root["size"];
    if (!size || !size.IsSequence() || size.size() != 2)
      throw CalibrationError(path + ": size must be [width, height]");
    c.image_size = {size[0].as<int>(), size[1].as<int>()};
    if (c.image_size.width <= 0 || c.image_size.height <= 0) throw CalibrationError(path + ": size must be positive");
    c.image_to_arena = read_matrix(path, root["homography"], "homography");
    if (const YAML::Node d = root["distortion"]) {
      LensDistortion lens;
      lens.camera_matrix = read_matrix(path, d["camera_matrix"], "distortion.camera_matrix");
      if (!d["k1"] || !d["k2"]) throw CalibrationError(path + ": distortion needs k1 and k2");
      lens.k1 = d["k1"].as<double>();
      lens.k2 = d["k2"].as<double>();
      c.distortion = lens;
    }
    if (root["reprojection_rms_px"]) c.rms_reprojection_px = root["reprojection_rms_px"].as<double>();
    if (root["reprojection_max_px"]) c.max_reprojection_px = root["reprojection_max_px"].as<double>();
    if (root["floor_rms_in"]) c.rms_error_in = root["floor_rms_in"].as<double>();
    if (root["markers_seen"]) c.markers_seen = root["markers_seen"].as<int>();
  } catch (const YAML::Exception& e) {
    throw CalibrationError(path + ":" + std::to_string(e.mark.line + 1) + ": bad value: " + e.msg);
  }
  // What the tracker's camera model refuses (an implausible size, a singular
  // or non-finite homography or lens), refused here naming the file: the
  // model's own checks, the one place they are written.
  try {
    (void)to_camera_model(c);
  } catch (const tracker::CameraModelError& e) {
    throw CalibrationError(path + ": " + e.what());
  }
  return c;
}

tracker::CameraModel to_camera_model(const CameraCalibration& c) {
  std::optional<tracker::LensDistortion> lens;
  if (c.distortion)
    lens = tracker::LensDistortion{c.distortion->camera_matrix, {c.distortion->k1, c.distortion->k2, 0.0, 0.0}};
  return tracker::CameraModel(c.camera_id, c.image_size, c.image_to_arena, lens);
}

}  // namespace mint::tracker::calibrate
