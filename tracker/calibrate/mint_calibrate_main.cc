// mint-calibrate: camera homographies from floor-marker images, reprojection
// error, footprint drawing, coverage gaps, and the testbed cameras section.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "mint/cli_args.hpp"
#include "testbed/testbed_config.hpp"
#include "tracker/calibrate/calibration.hpp"
#include "tracker/calibrate/coverage.hpp"
#include "tracker/calibrate/marker_floor.hpp"
#include "tracker/calibrate/calibration_file.hpp"
#include "tracker/calibrate/testbed_writer.hpp"
#include "tracker/calibrate/virtual_markers.hpp"

namespace {

constexpr const char* kUsage =
    R"(usage: mint-calibrate --markers LAYOUT.yml --camera ID=IMAGE [--camera ID=IMAGE ...] [options]

Fits each camera's mapping image pixels -> arena inches from images of ArUco
markers lying on the floor at known positions, reports the reprojection
error, draws every footprint over the arena, finds coverage gaps and writes
the cameras section of the testbed file.

  --markers FILE       marker layout (YAML): dictionary + id -> arena corners
  --camera ID=IMAGE    a calibration image of camera ID (repeat for more images
                       of the same camera, or for other cameras)
  --source ID=SOURCE   what the testbed file names as ID's source (default virtual)
  --arena WxH          arena size in inches (default 144x120)
  --distortion         also fit radial lens distortion (k1, k2)
  --ransac-px PX       outlier threshold in pixels (default 3)
  --grid IN            coverage sampling step in inches (default 1)
  --margin IN          count a point covered only this far inside a footprint (default 0)
  --out DIR            write DIR/<id>.calib.yml per camera and DIR/cameras.yml,
                       the testbed's cameras section referring to them
                       (default: print the calibration files to stdout)
  --png FILE           draw footprints and gaps into this PNG
  --fail-on-gap        exit with status 4 when the coverage check finds a gap
  --print-floor FILE   instead: draw the layout's markers as a floor image (PNG)
  --floor-ppi N        resolution of --print-floor (default 20 px/in)
  --render-testbed TB  instead: photograph the layout with every virtual camera
                       of testbed file TB (renderer with its usual degradations)
                       into --images-out DIR/<id>.png, and print the
                       mint-calibrate command that calibrates from them
  --images-out DIR     where --render-testbed writes (default .)
  --help               this text

Exit status: 0 ok, 1 calibration failed, 2 bad arguments, 4 gap found (--fail-on-gap).
)";

struct Args {
  std::string markers, out, png, print_floor, render_testbed, images_out = ".";
  std::vector<std::pair<std::string, std::string>> images;  // camera id, file
  std::map<std::string, std::string> sources;
  double width_in = 144, height_in = 120, floor_ppi = 20;
  mint::tracker::calibrate::CalibrationOptions calibration;
  mint::tracker::calibrate::CoverageOptions coverage;
  bool fail_on_gap = false;
};

using mint::cli::UsageError;

std::pair<std::string, std::string> parse_pair(const std::string& flag, const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == text.size())
    throw UsageError(flag + ": expected ID=VALUE, got '" + text + "'");
  return {text.substr(0, eq), text.substr(eq + 1)};
}

Args parse_args(int argc, char** argv) {
  Args a;
  mint::cli::FlagReader args(argc, argv);
  while (args.next()) {
    if (args.take("--markers", a.markers) || args.take("--out", a.out) || args.take("--png", a.png) ||
        args.take("--print-floor", a.print_floor) || args.take("--render-testbed", a.render_testbed) ||
        args.take("--images-out", a.images_out))
      continue;
    const std::string& flag = args.flag();
    if (args.help()) {
      std::cout << kUsage;
      std::exit(0);
    } else if (flag == "--camera") {
      a.images.push_back(parse_pair(flag, args.value()));
    } else if (flag == "--source") {
      a.sources.insert(parse_pair(flag, args.value()));
    } else if (flag == "--arena") {
      const std::string v = args.value();
      const auto x = v.find('x');
      if (x == std::string::npos) throw UsageError("--arena: expected WxH in inches, got '" + v + "'");
      a.width_in = mint::cli::parse_number(v.substr(0, x), flag);
      a.height_in = mint::cli::parse_number(v.substr(x + 1), flag);
      if (!(a.width_in > 0) || !(a.height_in > 0)) throw UsageError("--arena: sizes must be positive");
    } else if (flag == "--distortion") {
      a.calibration.fit_distortion = true;
    } else if (flag == "--ransac-px") {
      a.calibration.ransac_threshold_px = args.number();
      if (!(a.calibration.ransac_threshold_px > 0)) throw UsageError("--ransac-px must be positive");
    } else if (flag == "--grid") {
      a.coverage.grid_in = args.number();
      if (!(a.coverage.grid_in > 0)) throw UsageError("--grid must be positive");
    } else if (flag == "--margin") {
      a.coverage.margin_in = args.number();
      if (a.coverage.margin_in < 0) throw UsageError("--margin must be >= 0");
    } else if (flag == "--fail-on-gap") {
      a.fail_on_gap = true;
    } else if (flag == "--floor-ppi") {
      a.floor_ppi = args.number();
      if (!(a.floor_ppi > 0)) throw UsageError("--floor-ppi must be positive");
    } else {
      throw UsageError(args.unknown().what() + std::string(" (see --help)"));
    }
  }
  if (a.markers.empty()) throw UsageError("--markers is required");
  if (a.print_floor.empty() && a.render_testbed.empty() && a.images.empty())
    throw UsageError("at least one --camera ID=IMAGE is required");
  for (const auto& [id, src] : a.sources) {
    bool known = false;
    for (const auto& img : a.images) known = known || img.first == id;
    if (!known) throw UsageError("--source names camera '" + id + "' that has no --camera image");
  }
  return a;
}

namespace calib = mint::tracker::calibrate;

// --print-floor: the layout's markers as a floor image.
int print_floor(const Args& args, const calib::MarkerLayout& layout) {
  const cv::Mat floor = calib::draw_marker_floor(layout, args.width_in, args.height_in, args.floor_ppi);
  if (!cv::imwrite(args.print_floor, floor)) throw calib::CalibrationError(args.print_floor + ": cannot write image");
  std::cerr << "mint-calibrate: wrote floor plan " << args.print_floor << " (" << floor.cols << "x" << floor.rows
            << " px, " << args.floor_ppi << " px/in)\n";
  return 0;
}

// One virtual camera's photograph of the marker floor, written to `file`.
void photograph_floor(const mint::testbed::TestbedConfig& testbed, const mint::testbed::CameraConfig& cam,
                      const calib::MarkerLayout& layout, const std::string& file) {
  mint::tracker::CameraPose pose;
  pose.center_in = cam.center_in;
  pose.px_per_in = cam.px_per_in;
  pose.yaw_deg = cam.yaw_deg;
  pose.tilt_deg = cam.tilt_deg;
  pose.size = {cam.width_px, cam.height_px};
  mint::tracker::VirtualCameraConfig cfg;
  cfg.id = cam.id;
  cfg.size = pose.size;
  cfg.image_to_arena = mint::tracker::homography_from_pose(pose);
  mint::tracker::Scene floor(testbed.width_in, testbed.height_in, testbed.obstacles, testbed.seed);
  floor.occluders = calib::marker_polygons(layout);
  mint::tracker::VirtualCamera camera(cfg, floor, testbed.seed);
  if (!cv::imwrite(file, camera.capture(0.0, {}).images.at(0))) throw calib::CalibrationError(file + ": cannot write image");
}

// --render-testbed: every virtual camera's view of the layout, and the
// command that calibrates from them.
int render_testbed(const Args& args, const calib::MarkerLayout& layout) {
  const auto testbed = mint::testbed::load_testbed(args.render_testbed);
  std::filesystem::create_directories(args.images_out);
  std::string command = "mint-calibrate --markers " + args.markers + " --distortion";
  int rendered = 0;
  for (const auto& cam : testbed.cameras) {
    if (cam.source != "virtual") continue;
    const std::string file = (std::filesystem::path(args.images_out) / (cam.id + ".png")).string();
    photograph_floor(testbed, cam, layout, file);
    command += " --camera " + cam.id + "=" + file;
    ++rendered;
  }
  if (rendered == 0) throw calib::CalibrationError(args.render_testbed + ": no virtual cameras");
  std::printf("rendered %d camera view(s); calibrate with:\n  %s --arena %gx%g\n", rendered, command.c_str(),
              testbed.width_in, testbed.height_in);
  return 0;
}

// The images grouped by camera, in the order the cameras are first named.
std::vector<std::pair<std::string, std::vector<cv::Mat>>> read_images(const Args& args) {
  std::vector<std::pair<std::string, std::vector<cv::Mat>>> images;
  for (const auto& [id, file] : args.images) {
    cv::Mat img = cv::imread(file, cv::IMREAD_GRAYSCALE);
    if (img.empty()) throw calib::CalibrationError(file + ": cannot read image (camera " + id + ")");
    auto it = std::find_if(images.begin(), images.end(), [&id = id](const auto& e) { return e.first == id; });
    if (it == images.end()) it = images.insert(images.end(), {id, {}});
    it->second.push_back(img);
  }
  return images;
}

// Each camera's fit, printed as a table row; nullopt if one failed (said on stderr).
std::optional<std::vector<calib::CameraCalibration>> calibrate_cameras(const Args& args,
                                                                       const calib::MarkerLayout& layout) {
  const auto by_camera = read_images(args);  // all readable before the table starts
  std::vector<calib::CameraCalibration> cameras;
  int failures = 0;
  std::printf("%-10s %8s %8s %10s %10s %10s\n", "camera", "markers", "corners", "rms_px", "max_px", "rms_in");
  for (const auto& [id, images] : by_camera) {
    try {
      auto cal = calib::calibrate_camera(id, images, layout, args.calibration);
      const auto src = args.sources.find(id);
      cal.source = src == args.sources.end() ? "virtual" : src->second;
      std::printf("%-10s %8d %8d %10.3f %10.3f %10.4f\n", id.c_str(), cal.markers_seen, cal.corners_used,
                  cal.rms_reprojection_px, cal.max_reprojection_px, cal.rms_error_in);
      if (cal.corners_rejected > 0) std::printf("           (%d corner(s) rejected as outliers)\n", cal.corners_rejected);
      cameras.push_back(std::move(cal));
    } catch (const calib::CalibrationError& e) {
      std::fprintf(stderr, "mint-calibrate: %s\n", e.what());
      ++failures;
    }
  }
  if (failures > 0) return std::nullopt;
  return cameras;
}

// The calibrations, their coverage check, and the files (or stdout).
int calibrate(const Args& args, const calib::MarkerLayout& layout) {
  const auto cameras = calibrate_cameras(args, layout);
  if (!cameras) return 1;
  const auto report = calib::check_coverage(*cameras, args.width_in, args.height_in, args.coverage);
  std::printf("coverage: %.1f%% of the arena, %.1f%% seen by 2+ cameras\n", 100 * report.covered_fraction,
              100 * report.overlap_fraction);
  std::fputs(calib::describe_gaps(report).c_str(), stdout);
  if (!args.png.empty()) {
    if (!cv::imwrite(args.png, calib::draw_coverage(report))) throw calib::CalibrationError(args.png + ": cannot write image");
  }
  if (args.out.empty()) {
    for (const auto& cam : *cameras) std::printf("---\n%s", calib::calibration_file_yaml(cam).c_str());
  } else {
    const std::string section = calib::write_testbed_cameras(*cameras, args.out);
    std::printf("wrote %s and %zu calibration file(s)\n", section.c_str(), cameras->size());
  }
  return args.fail_on_gap && !report.gaps.empty() ? 4 : 0;
}

}  // namespace

int main(int argc, char** argv) {
  Args args;
  try {
    args = parse_args(argc, argv);
  } catch (const UsageError& e) {
    std::cerr << "mint-calibrate: " << e.what() << "\n";
    return 2;
  }
  try {
    const auto layout = calib::load_marker_layout(args.markers);
    if (!args.print_floor.empty()) return print_floor(args, layout);
    if (!args.render_testbed.empty()) return render_testbed(args, layout);
    return calibrate(args, layout);
  } catch (const std::exception& e) {
    std::cerr << "mint-calibrate: " << e.what() << "\n";
    return 1;
  }
}
