// mint-bench-tracking: SIFT tag tracking against the MiNT-m colour-patch and
// ArUco fiducial baselines on the same rendered frames of the thesis set-up
// (4 cameras 640x480 at 8.89 px/in over a 12 x 10 ft arena, 6 robots), with
// every degradation at once; cameras calibrated from rendered floor-marker
// frames. Prints a table and writes the figures as JSON. A benchmark, not a
// test: it measures, it asserts nothing.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <sys/resource.h>

#include <nlohmann/json.hpp>
#include <opencv2/core/utility.hpp>

#include "tracker/baselines/baselines.hpp"
#include "tracker/bench/bench_world.hpp"
#include "tracker/bench/measured_error_model.hpp"
#include "tracker/bench/tracking_cases.hpp"
#include "tracker/tags.hpp"
#include "tracker/tracker.hpp"

using namespace mint;
using namespace mint::bench;
using nlohmann::json;

namespace {

constexpr const char* kUsage =
    R"(usage: mint-bench-tracking [--json FILE] [--tags DIR] [--seed N] [--exposure-ms MS] [--cycles N] [--roi-scale S]
                           [--write-error-model FILE]

  --json FILE       write the figures here (JSON)
  --tags DIR        use the image files of DIR (sorted by name) as the robots'
                    tags instead of the generated ones (at least 6 images;
                    the 12-robot timing fills up with generated tags)
  --seed N          scene, noise and prediction seed (default 1)
  --exposure-ms MS  exposure for motion blur (default 10)
  --cycles N        tracking cycles per case (default 40; 50 ms each)
  --roi-scale S     SIFT resampling of the predictive ROIs (default: the
                    tracker's, 0.6): trades cost per robot against accuracy
  --write-error-model FILE
                    write the SIFT tracker's error model measured here
                    (pose_source: model; the default is tracker/error_model.yaml)
)";

double mean(const std::vector<double>& v) {
  if (v.empty()) return NAN;
  double s = 0;
  for (double x : v) s += x;
  return s / v.size();
}

double p95(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const size_t k = static_cast<size_t>(std::ceil(0.95 * v.size())) - 1;
  return v[std::min(k, v.size() - 1)];
}

// The machine's 1-minute load average (timings are wall clock on shared cores).
double load_average() {
  double one = NAN;
  if (FILE* f = std::fopen("/proc/loadavg", "r")) {
    if (std::fscanf(f, "%lf", &one) != 1) one = NAN;
    std::fclose(f);
  }
  return one;
}

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

// CPU time of this process (all threads), ms: robust to other processes
// competing for the cores, unlike wall-clock figures.
double process_cpu_ms() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return (u.ru_utime.tv_sec + u.ru_stime.tv_sec) * 1e3 + (u.ru_utime.tv_usec + u.ru_stime.tv_usec) * 1e-3;
}

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// Accuracy of one method: every (robot, cycle) is a sample; errors only of
// the samples it reported a pose for.
struct Stats {
  std::vector<double> pos_in, ori_deg;
  long samples = 0, detected = 0, id_swaps = 0;

  void add(bool found, const Pose2& reported, size_t robot, const std::vector<Pose2>& truth) {
    ++samples;
    if (!found) return;
    ++detected;
    pos_in.push_back(distance(reported, truth[robot]));
    ori_deg.push_back(std::abs(wrap_angle(reported.theta - truth[robot].theta)) * 180.0 / kPi);
    // An identity swap: reported where another robot is, not where this one is.
    const double own = distance(reported, truth[robot]);
    for (size_t j = 0; j < truth.size(); ++j)
      if (j != robot && distance(reported, truth[j]) < 4.0 && own > 4.0) {
        ++id_swaps;
        break;
      }
  }
  void merge(const Stats& o) {
    pos_in.insert(pos_in.end(), o.pos_in.begin(), o.pos_in.end());
    ori_deg.insert(ori_deg.end(), o.ori_deg.begin(), o.ori_deg.end());
    samples += o.samples, detected += o.detected, id_swaps += o.id_swaps;
  }
  json to_json() const {
    return {{"mean_pos_err_in", mean(pos_in)},
            {"p95_pos_err_in", p95(pos_in)},
            {"mean_ori_err_deg", mean(ori_deg)},
            {"p95_ori_err_deg", p95(ori_deg)},
            {"detect_rate", samples ? double(detected) / samples : NAN},
            {"id_swaps", id_swaps},
            {"samples", samples}};
  }
};

const char* kMethods[3] = {"sift", "color_blob", "fiducial"};

struct CaseResult {
  std::string name;
  Stats methods[3];
  std::vector<double> sift_process_ms, sift_capture_ms;
  std::vector<double> colour_ms, fiducial_ms;
};

std::vector<std::string> tag_specs_from(const std::string& dir) {
  namespace fs = std::filesystem;
  if (!fs::is_directory(dir)) throw std::runtime_error("--tags " + dir + ": not a directory");
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(dir)) {
    std::string ext = e.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
    if (e.is_regular_file() && (ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".bmp" || ext == ".pgm" ||
                                ext == ".ppm" || ext == ".tif" || ext == ".tiff"))
      files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());
  if (files.size() < 6)
    throw std::runtime_error("--tags " + dir + ": " + std::to_string(files.size()) +
                             " image file(s), the benchmark needs one per robot (6)");
  for (const auto& f : files) tracker::load_tag_image(f);  // fail early, naming an unreadable file
  return files;
}

struct Bench {
  unsigned seed = 1;
  int cycles = 40;
  std::vector<std::string> specs;   // at least 12
  tracker::TagLibrary library;      // all specs, trained at the cameras' scale
  tracker::TrackerOptions options;  // the tracker's defaults unless --roi-scale
  std::mt19937 rng;
  tracker::ErrorModelEstimator sift_samples;  // every SIFT sample of the cases, for --write-error-model

  // Runs one case: SIFT (predictive, after a first full scan) and both
  // baselines on the same frames of every cycle.
  CaseResult run_case(const Case& c, double t0) {
    CaseResult result;
    result.name = c.name;
    tracker::Scene scene(c.rig->rig.width_in, c.rig->rig.height_in, {}, seed);
    scene.lighting = c.lighting;
    std::vector<std::shared_ptr<FullFrameCamera>> cams;
    std::vector<tracker::TrackerCamera> tcams;
    for (size_t k = 0; k < c.rig->truth.size(); ++k) {
      tracker::VirtualCameraConfig cfg = c.rig->truth[k];
      cfg.render = c.render;
      cams.push_back(
          std::make_shared<FullFrameCamera>(std::make_shared<tracker::VirtualCamera>(cfg, scene, seed * 1000 + k)));
      tcams.push_back({c.rig->models[k], cams.back()});
    }
    std::vector<tracker::TrackedRobot> robots;
    std::vector<baselines::BaselineRobot> brobots;
    for (size_t i = 0; i < c.paths.size(); ++i) {
      const std::string id = "r" + std::to_string(i);
      scene.add_robot(id, library.at(specs[i]).image, kTagIn, static_cast<int>(i), c.paths[i](t0).pose);
      robots.push_back({id, specs[i]});
      brobots.push_back({id, static_cast<int>(i)});
    }
    tracker::Tracker sift(tcams, library, robots, options);
    baselines::ColorBlobTracker colour(brobots);
    baselines::FiducialTracker fiducial(brobots);
    std::normal_distribution<double> plan_err(0.0, 0.5);  // the agent's prediction: plan/odometry, off by ~0.5 in

    for (int cycle = 0; cycle <= cycles; ++cycle) {
      const double t = t0 + cycle * kCycleS;
      std::vector<Pose2> truth;
      std::vector<tracker::Prediction> predictions;
      for (size_t i = 0; i < c.paths.size(); ++i) {
        const PathState s = c.paths[i](t);
        scene.set_robot_state(robots[i].id, s.pose, s.velocity_in_s, s.omega_rad_s);
        truth.push_back(s.pose);
        const Pose2 guess{s.pose.x + plan_err(rng), s.pose.y + plan_err(rng),
                          wrap_angle(s.pose.theta + 0.02 * plan_err(rng))};
        predictions.push_back({robots[i].id, guess, s.velocity_in_s, true});
      }
      for (auto& cam : cams) cam->prepare(t);  // the cameras' frames of this instant
      // Cycle 0: the start-up full scan (timed separately), then predictive.
      const auto tracks = sift.track(t, cycle == 0 ? std::vector<tracker::Prediction>{} : predictions);
      if (cycle == 0) continue;
      result.sift_process_ms.push_back(sift.last_cycle().process_ms);
      result.sift_capture_ms.push_back(sift.last_cycle().capture_ms);
      for (size_t i = 0; i < tracks.size(); ++i) {
        result.methods[0].add(!tracks[i].lost, tracks[i].pose, i, truth);
        sift_samples.add(c.name + "/" + robots[i].id, !tracks[i].lost, tracks[i].pose, truth[i], tracks[i].error_in,
                         tracks[i].inliers);
      }

      // The baselines see the very same frames, whole.
      std::vector<baselines::CameraView> views;
      for (size_t k = 0; k < cams.size(); ++k) views.push_back({&c.rig->models[k], cams[k]->prepare(t)});
      auto a = std::chrono::steady_clock::now();
      const auto cb = colour.track(views);
      result.colour_ms.push_back(ms_since(a));
      a = std::chrono::steady_clock::now();
      const auto fd = fiducial.track(views);
      result.fiducial_ms.push_back(ms_since(a));
      for (size_t i = 0; i < cb.size(); ++i) result.methods[1].add(cb[i].found, cb[i].pose, i, truth);
      for (size_t i = 0; i < fd.size(); ++i) result.methods[2].add(fd[i].found, fd[i].pose, i, truth);
    }
    return result;
  }

  // Per-cycle cost of predictive tracking of `paths.size()` moving robots.
  struct Timing {
    double process_ms = NAN, median_ms = NAN, cpu_ms = NAN, render_ms = NAN, detect_rate = NAN;
  };
  Timing time_predictive(const CalibratedRig& rig, const std::vector<Path>& paths, double t0) {
    tracker::Scene scene(rig.rig.width_in, rig.rig.height_in, {}, seed + 7);
    std::vector<std::shared_ptr<FullFrameCamera>> cams;
    std::vector<tracker::TrackerCamera> tcams;
    for (size_t k = 0; k < rig.truth.size(); ++k) {
      cams.push_back(std::make_shared<FullFrameCamera>(
          std::make_shared<tracker::VirtualCamera>(rig.truth[k], scene, seed * 1000 + 500 + k)));
      tcams.push_back({rig.models[k], cams.back()});
    }
    std::vector<tracker::TrackedRobot> robots;
    for (size_t i = 0; i < paths.size(); ++i) {
      robots.push_back({"r" + std::to_string(i), specs[i]});
      scene.add_robot(robots.back().id, library.at(specs[i]).image, kTagIn, static_cast<int>(i % 8), paths[i](t0).pose);
    }
    tracker::Tracker sift(tcams, library, robots, options);
    std::normal_distribution<double> plan_err(0.0, 0.5);
    std::vector<double> proc, cpu, render;
    long seen = 0, samples = 0;
    for (int cycle = 0; cycle <= cycles; ++cycle) {
      const double t = t0 + cycle * kCycleS;
      std::vector<tracker::Prediction> predictions;
      for (size_t i = 0; i < paths.size(); ++i) {
        const PathState s = paths[i](t);
        scene.set_robot_state(robots[i].id, s.pose, s.velocity_in_s, s.omega_rad_s);
        predictions.push_back(
            {robots[i].id, {s.pose.x + plan_err(rng), s.pose.y + plan_err(rng), s.pose.theta}, s.velocity_in_s, true});
      }
      const auto r0 = std::chrono::steady_clock::now();
      for (auto& cam : cams) cam->prepare(t);
      const double render_ms = ms_since(r0);
      const double cpu0 = process_cpu_ms();
      const auto tracks = sift.track(t, cycle == 0 ? std::vector<tracker::Prediction>{} : predictions);
      const double cpu_ms = process_cpu_ms() - cpu0;
      if (cycle == 0) continue;
      proc.push_back(sift.last_cycle().process_ms);
      cpu.push_back(cpu_ms);
      render.push_back(render_ms);
      for (const auto& tr : tracks) seen += !tr.lost, ++samples;
    }
    return {mean(proc), median(proc), mean(cpu), mean(render), samples ? double(seen) / samples : NAN};
  }

  // Full scan of every camera with 6 robots standing (start-up / after a loss).
  Timing time_full_scan(const CalibratedRig& rig, const std::vector<Path>& paths, double t0) {
    tracker::Scene scene(rig.rig.width_in, rig.rig.height_in, {}, seed + 9);
    std::vector<std::shared_ptr<FullFrameCamera>> cams;
    std::vector<tracker::TrackerCamera> tcams;
    for (size_t k = 0; k < rig.truth.size(); ++k) {
      cams.push_back(std::make_shared<FullFrameCamera>(
          std::make_shared<tracker::VirtualCamera>(rig.truth[k], scene, seed * 1000 + 900 + k)));
      tcams.push_back({rig.models[k], cams.back()});
    }
    std::vector<tracker::TrackedRobot> robots;
    for (size_t i = 0; i < paths.size(); ++i) {
      robots.push_back({"r" + std::to_string(i), specs[i]});
      scene.add_robot(robots.back().id, library.at(specs[i]).image, kTagIn, static_cast<int>(i), paths[i](t0).pose);
    }
    tracker::Tracker sift(tcams, library, robots, options);
    std::vector<double> proc, cpu, render;
    long seen = 0, samples = 0;
    for (int k = 0; k < 5; ++k) {
      const double t = t0 + k * kCycleS;
      const auto r0 = std::chrono::steady_clock::now();
      for (auto& cam : cams) cam->prepare(t);
      const double render_ms = ms_since(r0);
      sift.reset();
      const double cpu0 = process_cpu_ms();
      const auto tracks = sift.track(t, {});
      const double cpu_ms = process_cpu_ms() - cpu0;
      if (k == 0) continue;  // warm-up
      proc.push_back(sift.last_cycle().process_ms);
      cpu.push_back(cpu_ms);
      render.push_back(render_ms);
      for (const auto& tr : tracks) seen += !tr.lost, ++samples;
    }
    return {mean(proc), median(proc), mean(cpu), mean(render), samples ? double(seen) / samples : NAN};
  }
};

void print_stats_row(const std::string& label, const Stats& s) {
  std::printf("  %-12s %9.4f %9.4f %9.3f %8.1f%% %6ld %7ld\n", label.c_str(), mean(s.pos_in), p95(s.pos_in),
              mean(s.ori_deg), s.samples ? 100.0 * s.detected / s.samples : NAN, s.id_swaps, s.samples);
}

struct Args {
  std::string json_path, tags_dir, error_model_path;
  double exposure_ms = 10.0;
};

// The exit status when the command line says to stop (--help, a mistake).
std::optional<int> parse_args(int argc, char** argv, Args& args, Bench& bench) {
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string flag = argv[i];
      const auto value = [&]() -> std::string {
        if (i + 1 >= argc) throw std::invalid_argument(flag + " needs a value");
        return argv[++i];
      };
      const auto number = [&](const std::string& v) {
        size_t used = 0;
        const double x = std::stod(v, &used);
        if (used != v.size()) throw std::invalid_argument(flag + ": '" + v + "' is not a number");
        return x;
      };
      if (flag == "--help" || flag == "-h") {
        std::cout << kUsage;
        return 0;
      } else if (flag == "--json") {
        args.json_path = value();
      } else if (flag == "--write-error-model") {
        args.error_model_path = value();
      } else if (flag == "--tags") {
        args.tags_dir = value();
      } else if (flag == "--seed") {
        const double s = number(value());
        if (s < 0 || s != std::floor(s)) throw std::invalid_argument("--seed must be a non-negative integer");
        bench.seed = static_cast<unsigned>(s);
      } else if (flag == "--exposure-ms") {
        args.exposure_ms = number(value());
        if (args.exposure_ms < 0 || args.exposure_ms > 100) throw std::invalid_argument("--exposure-ms must be in 0..100");
      } else if (flag == "--cycles") {
        const double n = number(value());
        if (n < 1 || n > 10000 || n != std::floor(n)) throw std::invalid_argument("--cycles must be an integer 1..10000");
        bench.cycles = static_cast<int>(n);
      } else if (flag == "--roi-scale") {
        const double r = number(value());
        if (!(r >= 0.3 && r <= 1.0)) throw std::invalid_argument("--roi-scale must be in 0.3..1");
        bench.options.match.sift.roi_scale = r;
      } else {
        throw std::invalid_argument("unknown option '" + flag + "' (see --help)");
      }
    }
  } catch (const std::exception& e) {
    std::cerr << "mint-bench-tracking: " << e.what() << "\n";
    return 2;
  }
  return std::nullopt;
}

// The robots' tags (the user's first, then generated ones up to 12), said
// with the set-up, and trained at the cameras' scale.
void prepare_tags(Bench& bench, const Args& args) {
  std::vector<std::string> user_tags;
  if (!args.tags_dir.empty()) user_tags = tag_specs_from(args.tags_dir);
  for (const auto& t : user_tags) bench.specs.push_back(t);
  for (int n = 0; bench.specs.size() < 12 && n < tracker::kBuiltinTagCount; ++n) {
    const std::string s = "builtin:" + std::to_string(n);
    if (std::find(bench.specs.begin(), bench.specs.end(), s) == bench.specs.end()) bench.specs.push_back(s);
  }
  std::printf("mint-bench-tracking: seed %u, %d cycles per case, exposure %.1f ms, ROI SIFT scale %.2f, tags: %s\n",
              bench.seed, bench.cycles, args.exposure_ms, bench.options.match.sift.roi_scale,
              args.tags_dir.empty() ? "generated (builtin:0..)" : args.tags_dir.c_str());
  std::printf("OpenCV threads: %d", cv::getNumThreads());
  if (FILE* f = std::fopen("/proc/loadavg", "r")) {
    char buf[64] = {0};
    if (std::fgets(buf, sizeof buf, f)) std::printf(", load average at start: %s", buf);
    std::fclose(f);
  } else {
    std::printf("\n");
  }
  const auto a = std::chrono::steady_clock::now();
  bench.library =
      tracker::TagLibrary(bench.specs, kTagIn, tracker::training_for(kPxPerIn, bench.options.match.sift.roi_scale));
  std::printf("training: %zu tags in %.0f ms\n", bench.specs.size(), ms_since(a));
}

// Each rig's calibration against its hidden truth and its coverage, as a
// table and as JSON.
json report_calibration(const std::vector<const CalibratedRig*>& rigs) {
  json calibration_json = json::object();
  std::printf("\n%-10s %-6s %8s %8s %8s %12s %12s\n", "rig", "camera", "markers", "rms_px", "max_px", "vs_truth_in",
              "max_vs_truth");
  for (const CalibratedRig* rig : rigs) {
    json cams = json::array();
    for (size_t k = 0; k < rig->calibration.size(); ++k) {
      const auto& cal = rig->calibration[k];
      std::printf("%-10s %-6s %8d %8.3f %8.3f %12.4f %12.4f\n", rig->rig.name.c_str(), cal.camera_id.c_str(),
                  cal.markers_seen, cal.rms_reprojection_px, cal.max_reprojection_px, rig->mean_error_in[k],
                  rig->max_error_in[k]);
      cams.push_back({{"camera", cal.camera_id},
                      {"markers", cal.markers_seen},
                      {"rms_reprojection_px", cal.rms_reprojection_px},
                      {"mean_error_vs_truth_in", rig->mean_error_in[k]},
                      {"max_error_vs_truth_in", rig->max_error_in[k]}});
    }
    json gaps = json::array();
    for (const auto& g : rig->coverage.gaps)
      gaps.push_back({{"min_x_in", g.min_x_in},
                      {"max_x_in", g.max_x_in},
                      {"min_y_in", g.min_y_in},
                      {"max_y_in", g.max_y_in},
                      {"area_in2", g.area_in2}});
    std::printf("%-10s coverage %.1f%%, seams %.1f%%; %s", rig->rig.name.c_str(), 100 * rig->coverage.covered_fraction,
                100 * rig->coverage.overlap_fraction, tracker::calibrate::describe_gaps(rig->coverage).c_str());
    calibration_json[rig->rig.name] = {
        {"cameras", cams}, {"covered_fraction", rig->coverage.covered_fraction}, {"gaps", gaps}};
  }
  return calibration_json;
}

// The accuracy cases: per case and over all of them, per method.
struct Accuracy {
  std::vector<CaseResult> results;
  Stats totals[3];
  std::vector<double> colour_ms, fiducial_ms;
};

Accuracy run_cases(Bench& bench, const std::vector<Case>& cases) {
  Accuracy acc;
  for (size_t k = 0; k < cases.size(); ++k) {
    const auto a = std::chrono::steady_clock::now();
    acc.results.push_back(bench.run_case(cases[k], 100.0 * (k + 1)));
    const CaseResult& r = acc.results.back();
    for (int m = 0; m < 3; ++m) acc.totals[m].merge(r.methods[m]);
    acc.colour_ms.insert(acc.colour_ms.end(), r.colour_ms.begin(), r.colour_ms.end());
    acc.fiducial_ms.insert(acc.fiducial_ms.end(), r.fiducial_ms.begin(), r.fiducial_ms.end());
    std::fprintf(stderr, "case %s: %.1f s\n", cases[k].name.c_str(), ms_since(a) / 1000);
  }
  return acc;
}

void print_accuracy(const Accuracy& acc) {
  std::printf("\naccuracy on the same frames (every degradation at once, robots at up to 500 mm/s)\n");
  std::printf("  %-12s %9s %9s %9s %9s %6s %7s\n", "method", "mean_in", "p95_in", "mean_deg", "detect", "swaps",
              "samples");
  for (const auto& r : acc.results) {
    std::printf(" case %s\n", r.name.c_str());
    for (int m = 0; m < 3; ++m) print_stats_row(kMethods[m], r.methods[m]);
  }
  std::printf(" all cases\n");
  for (int m = 0; m < 3; ++m) print_stats_row(kMethods[m], acc.totals[m]);
}

// The tracker's own per-cycle cost (rendering excluded; real cameras
// deliver frames without CPU cost to the tracker).
struct Timings {
  Bench::Timing full_scan, twelve;
  std::map<int, Bench::Timing> predictive;  // by moving robots, 1..4
  double load_before = NAN, load_after = NAN;
};

Timings run_timings(Bench& bench, const CalibratedRig& grid, const CalibratedRig& wide, const std::vector<Path>& six) {
  Timings t;
  const auto a = std::chrono::steady_clock::now();
  t.load_before = load_average();
  t.full_scan = bench.time_full_scan(grid, six, 900.0);
  for (int k = 1; k <= 4; ++k)
    t.predictive[k] = bench.time_predictive(grid, std::vector<Path>(six.begin(), six.begin() + k), 1000.0 + 100 * k);
  t.twelve = bench.time_predictive(wide, twelve_paths(), 2000.0);
  t.load_after = load_average();
  std::fprintf(stderr, "timing: %.1f s\n", ms_since(a) / 1000);
  return t;
}

void print_timings(const Timings& t, const Accuracy& acc) {
  std::printf(
      "\ntiming (tracker process time per cycle, wall clock; rendering reported apart; load average %.2f -> %.2f on %u cores)\n",
      t.load_before, t.load_after, std::thread::hardware_concurrency());
  std::printf("  %-34s %9s %9s %9s %10s %9s %9s\n", "", "mean_ms", "median_ms", "cpu_ms", "render_ms", "detect",
              "goal_ms");
  const auto row = [](const char* label, const Bench::Timing& tm, const char* goal) {
    std::printf("  %-34s %9.2f %9.2f %9.2f %10.1f %8.1f%% %9s\n", label, tm.process_ms, tm.median_ms, tm.cpu_ms,
                tm.render_ms, 100 * tm.detect_rate, goal);
  };
  row("full scan, 4 cameras, 6 robots", t.full_scan, "<= 100");
  for (int k = 1; k <= 4; ++k) {
    char label[64];
    std::snprintf(label, sizeof label, "predictive, %d moving robot(s)", k);
    row(label, t.predictive.at(k), k == 4 ? "<= 12" : "");
  }
  row("predictive, 12 robots, 10 cameras", t.twelve, "<= 40");
  std::printf(
      "  (mean/median: wall clock of the tracker's processing; cpu: CPU time of the whole cycle on all\n"
      "   threads, cropping the cameras' frames included, rendering excluded)\n");
  std::printf("  %-34s %9.1f\n", "colour-blob baseline (4 full frames)", mean(acc.colour_ms));
  std::printf("  %-34s %9.1f\n", "fiducial baseline (4 full frames)", mean(acc.fiducial_ms));
}

void print_goals(const Accuracy& acc, const Timings& t) {
  const Stats& s = acc.totals[0];
  const Bench::Timing& four = t.predictive.at(4);
  std::printf("\nSIFT against the goals\n");
  std::printf(
      "  mean position error %.4f in (goal <= 0.03), p95 %.4f in (<= 0.08), mean heading error %.3f deg (<= 0.2)\n",
      mean(s.pos_in), p95(s.pos_in), mean(s.ori_deg));
  std::printf(
      "  detection %.2f%% (>= 99%%), identity swaps %ld (0); baselines' mean error: colour %.4f in, fiducial %.4f in\n",
      s.samples ? 100.0 * s.detected / s.samples : NAN, s.id_swaps, mean(acc.totals[1].pos_in),
      mean(acc.totals[2].pos_in));
  std::printf(
      "  predictive 4 robots %.2f ms (<= 12, <= 3 per robot: %.2f), full scan %.1f ms (<= 100), 12 robots/10 cameras %.2f ms (<= 40)\n",
      four.process_ms, four.process_ms / 4, t.full_scan.process_ms, t.twelve.process_ms);
}

void write_json(const Args& args, const Bench& bench, const Accuracy& acc, const Timings& t,
                const json& calibration_json, double wall_s) {
  json out;
  for (int m = 0; m < 3; ++m) out["methods"][kMethods[m]] = acc.totals[m].to_json();
  out["full_scan_ms"] = t.full_scan.process_ms;
  for (int k = 1; k <= 4; ++k) {
    out["predictive_ms"][std::to_string(k)] = t.predictive.at(k).process_ms;
    out["tracking_inputs_per_s"][std::to_string(k)] = 1000.0 / t.predictive.at(k).process_ms;
  }
  out["predictive_12_nodes_10_cams_ms"] = t.twelve.process_ms;
  for (const auto& r : acc.results)
    for (int m = 0; m < 3; ++m) out["cases"][r.name][kMethods[m]] = r.methods[m].to_json();
  for (int k = 1; k <= 4; ++k) {
    out["predictive_median_ms"][std::to_string(k)] = t.predictive.at(k).median_ms;
    out["predictive_cpu_ms"][std::to_string(k)] = t.predictive.at(k).cpu_ms;
  }
  out["predictive_12_nodes_10_cams_median_ms"] = t.twelve.median_ms;
  out["predictive_12_nodes_10_cams_cpu_ms"] = t.twelve.cpu_ms;
  out["full_scan_cpu_ms"] = t.full_scan.cpu_ms;
  out["load_average_during_timing"] = {t.load_before, t.load_after};
  out["render_ms_per_cycle"] = {{"4_cameras", t.full_scan.render_ms}, {"10_cameras", t.twelve.render_ms}};
  out["baseline_ms_per_cycle"] = {{"color_blob", mean(acc.colour_ms)}, {"fiducial", mean(acc.fiducial_ms)}};
  out["calibration"] = calibration_json;
  out["setup"] = {{"seed", bench.seed},
                  {"cycles_per_case", bench.cycles},
                  {"cycle_ms", kCycleS * 1000},
                  {"exposure_ms", args.exposure_ms},
                  {"px_per_in", kPxPerIn},
                  {"tag_in", kTagIn},
                  {"tags", std::vector<std::string>(bench.specs.begin(), bench.specs.begin() + 6)},
                  {"opencv_threads", cv::getNumThreads()},
                  {"roi_scale", bench.options.match.sift.roi_scale},
                  {"tracking_inputs_per_s_is", "1000 / predictive_ms: pose updates per robot per second"},
                  {"wall_s", wall_s}};
  std::ofstream f(args.json_path);
  if (!f) throw std::runtime_error(args.json_path + ": cannot write");
  f << out.dump(2) << "\n";
  std::printf("\nwrote %s\n", args.json_path.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  Args args;
  Bench bench;
  if (const std::optional<int> status = parse_args(argc, argv, args, bench)) return *status;
  try {
    const auto wall0 = std::chrono::steady_clock::now();
    bench.rng.seed(bench.seed);
    prepare_tags(bench, args);

    // Every degradation at once.
    tracker::RenderOptions render;  // supersampled, noise, optical blur, vignetting, lighting, MJPEG
    render.exposure_s = args.exposure_ms / 1000.0;
    tracker::Lighting lighting;  // uneven (a pool of light) and changing (flicker)
    lighting.flicker_amplitude = 0.1;
    lighting.flicker_period_s = 3.0;

    const auto a = std::chrono::steady_clock::now();
    const CalibratedRig rig_a = calibrate_rig(grid4(), render, bench.seed, 3, 4);
    const CalibratedRig rig_b = calibrate_rig(rotated4(), render, bench.seed + 1, 3, 4);
    const CalibratedRig rig_c = calibrate_rig(grid10(), render, bench.seed + 2, 2, 2);
    std::printf("calibration from rendered marker frames: %.1f s\n", ms_since(a) / 1000);
    const json calibration_json = report_calibration({&rig_a, &rig_b, &rig_c});

    const std::vector<Case> cases = accuracy_cases(rig_a, rig_b, render, lighting);
    const Accuracy acc = run_cases(bench, cases);
    print_accuracy(acc);
    const Timings timings = run_timings(bench, rig_a, rig_c, cases[0].paths);
    print_timings(timings, acc);
    print_goals(acc, timings);

    if (!args.error_model_path.empty()) {
      std::string command = "mint-bench-tracking";
      for (int i = 1; i < argc; ++i) command += std::string(" ") + argv[i];
      const auto m = write_measured_error_model(bench.sift_samples, command, kCycleS, timings.predictive.at(4).cpu_ms,
                                                args.error_model_path);
      std::printf("\nwrote the error model (%ld samples, along %.4f in, across %.4f in, heading %.3f deg) to %s\n",
                  m.samples, m.along_in.sigma, m.across_in.sigma, m.heading_deg.sigma, args.error_model_path.c_str());
    }
    if (!args.json_path.empty()) write_json(args, bench, acc, timings, calibration_json, ms_since(wall0) / 1000);
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "mint-bench-tracking: " << e.what() << "\n";
    return 1;
  }
}
