#include "tracker/calibrate/testbed_writer.hpp"

#include <filesystem>
#include <fstream>

#include <yaml-cpp/yaml.h>

namespace mint::tracker::calibrate {
namespace {

void write_text(const std::string& path, const std::string& text) {
  std::ofstream f(path);
  if (!f) throw CalibrationError(path + ": cannot open for writing");
  f << text;
  if (!f) throw CalibrationError(path + ": write failed");
}

}  // namespace

std::string cameras_section_yaml(const std::vector<CameraCalibration>& cameras,
                                 const std::vector<std::string>& calibration_files) {
  if (calibration_files.size() != cameras.size())
    throw CalibrationError("cameras section: one calibration file per camera needed");
  YAML::Emitter out;
  out << YAML::BeginMap << YAML::Key << "cameras" << YAML::Value << YAML::BeginSeq;
  for (size_t i = 0; i < cameras.size(); ++i) {
    const auto& c = cameras[i];
    out << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "id" << YAML::Value << c.camera_id;
    out << YAML::Key << "source" << YAML::Value << (c.source.empty() ? std::string("virtual") : c.source);
    out << YAML::Key << "size" << YAML::Value << YAML::Flow << YAML::BeginSeq << c.image_size.width
        << c.image_size.height << YAML::EndSeq;
    out << YAML::Key << "calibration" << YAML::Value << calibration_files[i];
    out << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

std::string write_testbed_cameras(const std::vector<CameraCalibration>& cameras, const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw CalibrationError(dir + ": cannot create directory: " + ec.message());
  std::vector<std::string> names;
  for (const auto& c : cameras) {
    names.push_back(c.camera_id + ".calib.yml");
    write_text((fs::path(dir) / names.back()).string(), calibration_file_yaml(c));
  }
  const std::string section = (fs::path(dir) / "cameras.yml").string();
  write_text(section, "# cameras section for the testbed file, written by mint-calibrate\n" +
                          cameras_section_yaml(cameras, names));
  return section;
}

}  // namespace mint::tracker::calibrate
