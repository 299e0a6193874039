// Timing and accuracy probe of the SIFT tracker on the virtual testbed
// (4 cameras 640x480 at 8.89 px/in over a 12 x 10 ft arena, 6 robots, every
// degradation on). A measurement tool, not a test: prints figures only.
//   mint-tracker-timing [--seed N] [--clean] [--cycles N] [--threads N]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <opencv2/core/utility.hpp>

#include "tracker/robot_top.hpp"
#include "tracker/tracker.hpp"
#include "tracker/virtual_camera.hpp"

using namespace mint;
using namespace mint::tracker;

namespace {

struct Errors {
  std::vector<double> pos, ori, est;
  int lost = 0, wrong = 0;  // wrong: reported (not lost) but > 0.5 in off -- a false pose or an identity swap
  void add(const Pose2& truth, const RobotTrack& t) {
    if (t.lost) {
      ++lost;
      return;
    }
    if (distance(truth, t.pose) > 0.5) ++wrong;
    pos.push_back(distance(truth, t.pose));
    est.push_back(t.error_in);
    ori.push_back(std::abs(wrap_angle(truth.theta - t.pose.theta)) * 180 / kPi);
  }
  static double mean(const std::vector<double>& v) {
    double s = 0;
    for (double x : v) s += x;
    return v.empty() ? NAN : s / v.size();
  }
  static double p95(std::vector<double> v) {
    if (v.empty()) return NAN;
    std::sort(v.begin(), v.end());
    return v[std::min(v.size() - 1, static_cast<size_t>(0.95 * v.size()))];
  }
  void print(const char* name) const {
    std::printf(
        "%-28s n=%4zu lost=%3d wrong=%d  pos mean %.4f p95 %.4f in   ori mean %.3f p95 %.3f deg   (estimated 1-sigma %.4f in)\n",
        name, pos.size(), lost, wrong, mean(pos), p95(pos), mean(ori), p95(ori), mean(est));
  }
};

}  // namespace

int main(int argc, char** argv) {
  unsigned seed = 1;
  bool clean = false;
  bool verbose = false;
  bool serial = false;
  double roi_scale = -1, margin = -1, contrast = -1;
  int max_features = -1, layers = 0;
  int cycles = 40;
  int threads = -1;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--seed") && i + 1 < argc)
      seed = static_cast<unsigned>(std::stoul(argv[++i]));
    else if (!std::strcmp(argv[i], "--clean"))
      clean = true;
    else if (!std::strcmp(argv[i], "--verbose"))
      verbose = true;
    else if (!std::strcmp(argv[i], "--serial"))
      serial = true;
    else if (!std::strcmp(argv[i], "--roi-scale") && i + 1 < argc)
      roi_scale = std::stod(argv[++i]);
    else if (!std::strcmp(argv[i], "--margin") && i + 1 < argc)
      margin = std::stod(argv[++i]);
    else if (!std::strcmp(argv[i], "--max-features") && i + 1 < argc)
      max_features = std::stoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--octave-layers") && i + 1 < argc)
      layers = std::stoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--contrast") && i + 1 < argc)
      contrast = std::stod(argv[++i]);
    else if (!std::strcmp(argv[i], "--cycles") && i + 1 < argc)
      cycles = std::stoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--threads") && i + 1 < argc)
      threads = std::stoi(argv[++i]);
    else {
      std::fprintf(
          stderr,
          "usage: %s [--seed N] [--clean] [--cycles N] [--threads N] [--serial] [--verbose] [--roi-scale S] [--margin IN] [--max-features N] [--octave-layers N] [--contrast C]\n",
          argv[0]);
      return 2;
    }
  }
  if (threads >= 0) cv::setNumThreads(threads);
  std::printf("OpenCV threads: %d\n", cv::getNumThreads());
  if (FILE* f = std::fopen("/proc/loadavg", "r")) {
    char buf[64] = {0};
    if (std::fgets(buf, sizeof buf, f)) std::printf("load average at start: %s", buf);
    std::fclose(f);
  }

  const double ppi = 8.89, tag_in = 8.0;
  Scene scene(144, 120, {}, seed);
  const int n_robots = 6;
  std::vector<std::string> specs;
  for (int i = 0; i < n_robots; ++i) specs.push_back("builtin:" + std::to_string(i));
  // 2x2 cameras overlapping by ~2 in; the corner of all four is at (71, 54).
  const Point2 centres[4] = {{35, 27}, {107, 27}, {35, 81}, {107, 81}};
  std::vector<std::shared_ptr<VirtualCamera>> cams;
  std::vector<TrackerCamera> tcams;
  for (int c = 0; c < 4; ++c) {
    CameraPose pose;
    pose.center_in = centres[c];
    pose.px_per_in = ppi;
    VirtualCameraConfig cfg;
    cfg.id = "cam" + std::to_string(c);
    cfg.image_to_arena = homography_from_pose(pose);
    if (clean) cfg.render = clean_render_options();
    cams.push_back(std::make_shared<VirtualCamera>(cfg, scene, seed * 100 + c));
    tcams.push_back({CameraModel(cfg.id, cfg.size, cfg.image_to_arena), cams.back()});
  }
  // Robots: one inside a camera, on a vertical seam, on a horizontal seam, at the 4-corner, two more.
  const Pose2 starts[n_robots] = {{30, 25, 0.3}, {71, 30, 1.2},  {110, 54, -0.7},
                                  {71, 54, 2.5}, {40, 85, -2.0}, {105, 88, 0.9}};
  for (int i = 0; i < n_robots; ++i)
    scene.add_robot("r" + std::to_string(i), load_tag_image(specs[i]), tag_in, i, starts[i]);

  auto t0 = std::chrono::steady_clock::now();
  TagLibrary lib(specs, tag_in, training_for(ppi, SiftOptions{}.roi_scale));
  const double train_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  size_t desc = 0;
  for (const auto& t : lib.tags()) desc += t.descriptors.rows;
  std::printf("training: %d tags in %.0f ms, %.0f descriptors/tag\n", n_robots, train_ms, double(desc) / n_robots);

  std::vector<TrackedRobot> robots;
  for (int i = 0; i < n_robots; ++i) robots.push_back({"r" + std::to_string(i), specs[i]});
  TrackerOptions topts;
  topts.parallel = !serial;
  if (roi_scale > 0) topts.match.sift.roi_scale = roi_scale;
  if (max_features >= 0) topts.match.sift.max_features = max_features;
  if (margin >= 0) topts.roi_margin_in = margin;
  if (layers > 0) topts.match.sift.octave_layers = layers;
  if (contrast > 0) topts.match.sift.contrast_threshold = contrast;
  Tracker tracker(tcams, lib, robots, topts);

  // Cost breakdown of one robot's ROI in one camera.
  {
    const cv::Rect roi = tcams[0].model.roi_for_disc({starts[0].x, starts[0].y},
                                                     tag_in * std::sqrt(0.5) + TrackerOptions{}.roi_margin_in);
    const Frame f = cams[0]->capture(0.0, {roi});
    struct Cfg {
      double scale;
      int maxf;
      double contrast;
    };
    for (const Cfg& cfg :
         {Cfg{1.0, 80, 0.04}, Cfg{0.75, 80, 0.04}, Cfg{0.75, 60, 0.04}, Cfg{0.75, 40, 0.04}, Cfg{0.6, 60, 0.04}}) {
      SiftOptions so;
      so.roi_scale = cfg.scale;
      so.max_features = cfg.maxf;
      so.contrast_threshold = cfg.contrast;
      const double scale = cfg.scale;
      const int reps = 40;
      auto a = std::chrono::steady_clock::now();
      Features feats;
      for (int r = 0; r < reps; ++r) feats = detect_sift(f.images[0], roi.tl(), so);
      auto b = std::chrono::steady_clock::now();
      const double sift_ms = std::chrono::duration<double, std::milli>(b - a).count() / reps;
      std::vector<TagMatches> m;
      const TagLibrary scaled = lib.retrained(training_for(ppi, scale));
      b = std::chrono::steady_clock::now();
      for (int r = 0; r < reps; ++r) m = match_features(feats, {specs[0]}, scaled);
      auto c = std::chrono::steady_clock::now();
      std::printf("maxf %d contrast %.2f ", cfg.maxf, cfg.contrast);
      std::printf("ROI %dx%d scale %.2f: SIFT %.2f ms (%zu features), match %.2f ms (%zu pairs)\n", roi.width,
                  roi.height, scale, sift_ms, feats.points.size(),
                  std::chrono::duration<double, std::milli>(c - b).count() / reps, m[0].pairs.size());
    }
  }

  // Rendering cost by stage (full frame of cam0 and one robot's ROI).
  {
    const cv::Rect roi = tcams[0].model.roi_for_disc({starts[0].x, starts[0].y}, tag_in * std::sqrt(0.5) + 2.5);
    const RenderOptions base = cams[0]->options();
    struct Variant {
      const char* name;
      RenderOptions o;
    };
    std::vector<Variant> variants;
    variants.push_back({"all degradations", base});
    RenderOptions o = base;
    o.noise_sigma = 0;
    variants.push_back({"- noise", o});
    o.jpeg_quality = 0;
    variants.push_back({"- noise - jpeg", o});
    o.lighting = false;
    o.vignetting = 0;
    variants.push_back({"- noise - jpeg - light", o});
    o.blur_sigma = 0;
    o.exposure_s = 0;
    variants.push_back({"- all but supersampling", o});
    o.supersample = 1;
    variants.push_back({"bare, no supersampling", o});
    for (const auto& v : variants) {
      cams[0]->set_options(v.o);
      auto a = std::chrono::steady_clock::now();
      cams[0]->capture(0.0, {});
      auto b = std::chrono::steady_clock::now();
      for (int r = 0; r < 5; ++r) cams[0]->capture(0.0, {roi});
      auto c = std::chrono::steady_clock::now();
      std::printf("render %-26s full %.1f ms, ROI %.2f ms\n", v.name,
                  std::chrono::duration<double, std::milli>(b - a).count(),
                  std::chrono::duration<double, std::milli>(c - b).count() / 5);
    }
    cams[0]->set_options(base);
  }

  // Full scans.
  {
    Errors e;
    double cap = 0, proc = 0, cpu = 0;
    const int scans = 3;
    for (int k = 0; k < scans; ++k) {
      tracker.reset();
      const auto tracks = tracker.track(k * 0.05, {});
      cap += tracker.last_cycle().capture_ms;
      proc += tracker.last_cycle().process_ms;
      cpu += tracker.last_cycle().process_cpu_ms;
      for (int i = 0; i < n_robots; ++i) {
        e.add(scene.robots()[i].pose, tracks[i]);
        if (tracks[i].lost && verbose) std::printf("  full scan r%d lost: %s\n", i, tracks[i].reason.c_str());
      }
    }
    std::printf("full scan (4 cameras): process %.1f ms (CPU %.1f ms), render %.1f ms per scan\n", proc / scans,
                cpu / scans, cap / scans);
    e.print("full scan poses");
  }

  // Predictive: k moving robots at up to 500 mm/s, predictions off by ~0.5 in.
  std::mt19937 rng(seed);
  std::normal_distribution<double> perr(0.0, 0.5);
  const double speed = 500.0 / kMmPerInch;  // in/s
  for (int k = 1; k <= 4; ++k) {
    Errors e;
    double proc = 0, cap = 0;
    int n = 0;
    std::vector<double> cycle_ms, cycle_cpu;
    int fallbacks = 0;
    // Start every robot where it is, found by a full scan.
    for (int i = 0; i < n_robots; ++i) scene.set_robot_state("r" + std::to_string(i), starts[i]);
    tracker.reset();
    double t = 100.0 * k;
    tracker.track(t, {});
    for (int cyc = 0; cyc < cycles; ++cyc) {
      t += 0.05;
      std::vector<Prediction> preds;
      for (int i = 0; i < n_robots; ++i) {
        const std::string id = "r" + std::to_string(i);
        Pose2 p = scene.robot(id).pose;
        Point2 v{0, 0};
        double omega = 0;
        if (i < k) {
          // Back and forth around the start so the robot stays where its case is.
          const double phase = std::sin(2 * kPi * (t - 100.0 * k) / 4.0);
          const double heading = starts[i].theta;
          const double sp = speed * phase;
          v = {sp * std::cos(heading), sp * std::sin(heading)};
          p.x += v.x * 0.05, p.y += v.y * 0.05;
          omega = 0.4 * phase;
          p.theta = wrap_angle(p.theta + omega * 0.05);
        }
        scene.set_robot_state(id, p, v, omega);
        Pose2 guess{p.x + perr(rng), p.y + perr(rng), p.theta + 0.02 * perr(rng)};
        preds.push_back({id, guess, v, i < k});
      }
      const auto tracks = tracker.track(t, preds);
      proc += tracker.last_cycle().process_ms;
      cap += tracker.last_cycle().capture_ms;
      ++n;
      for (int i = 0; i < k; ++i) {
        e.add(scene.robots()[i].pose, tracks[i]);
        if (tracks[i].lost && verbose)
          std::printf("  t=%.2f r%d lost: %s (features %d)\n", t, i, tracks[i].reason.c_str(), tracks[i].features);
      }
      cycle_ms.push_back(tracker.last_cycle().process_ms);
      cycle_cpu.push_back(tracker.last_cycle().process_cpu_ms);
      fallbacks += tracker.last_cycle().fallbacks;
    }
    char name[64];
    std::snprintf(name, sizeof name, "predictive %d moving", k);
    std::sort(cycle_ms.begin(), cycle_ms.end());
    const double median = cycle_ms[cycle_ms.size() / 2];
    std::sort(cycle_cpu.begin(), cycle_cpu.end());
    const double median_cpu = cycle_cpu[cycle_cpu.size() / 2];
    std::printf(
        "%-28s process mean %.2f median %.2f ms/cycle (median %.2f ms/robot; CPU %.2f ms/robot), render %.2f ms/cycle\n",
        name, proc / n, median, median / k, median_cpu / k, cap / n);
    e.print(name);
    std::printf("%-28s %d robot measurements retried at the fallback scale\n", name, fallbacks);
  }
  // 12 moving robots under 10 cameras (5 x 2 grid, 360 x 108 in covered).
  {
    Scene big(360, 108, {}, seed + 1);
    std::vector<std::shared_ptr<VirtualCamera>> bcams;
    std::vector<TrackerCamera> btcams;
    for (int r = 0; r < 2; ++r)
      for (int c = 0; c < 5; ++c) {
        CameraPose pose;
        pose.center_in = {35.0 + 72.0 * c, 27.0 + 54.0 * r};
        VirtualCameraConfig cfg;
        cfg.id = "cam" + std::to_string(r * 5 + c);
        cfg.image_to_arena = homography_from_pose(pose);
        if (clean) cfg.render = clean_render_options();
        bcams.push_back(std::make_shared<VirtualCamera>(cfg, big, seed * 1000 + r * 5 + c));
        btcams.push_back({CameraModel(cfg.id, cfg.size, cfg.image_to_arena), bcams.back()});
      }
    std::vector<std::string> bspecs;
    std::vector<TrackedRobot> brobots;
    std::vector<Pose2> bstarts;
    std::uniform_real_distribution<double> ux(12, 348), uy(12, 96), ua(-kPi, kPi);
    for (int i = 0; i < 12; ++i) {
      bspecs.push_back("builtin:" + std::to_string(i));
      Pose2 p{30.0 * i + 15, i % 2 ? 30.0 : 78.0, ua(rng)};
      bstarts.push_back(p);
      big.add_robot("b" + std::to_string(i), load_tag_image(bspecs[i]), tag_in, i, p);
      brobots.push_back({"b" + std::to_string(i), bspecs[i]});
    }
    Tracker bt(btcams, TagLibrary(bspecs, tag_in, training_for(ppi, topts.match.sift.roi_scale)), brobots, topts);
    std::vector<Prediction> preds;
    for (int i = 0; i < 12; ++i) preds.push_back({"b" + std::to_string(i), bstarts[i], {}, false});
    bt.track(0, preds);
    Errors e;
    std::vector<double> ms, cpu;
    double t = 0;
    for (int cyc = 0; cyc < cycles; ++cyc) {
      t += 0.05;
      preds.clear();
      for (int i = 0; i < 12; ++i) {
        const std::string id = "b" + std::to_string(i);
        Pose2 p = big.robot(id).pose;
        const double sp = speed * std::sin(2 * kPi * t / 4.0);
        const Point2 v{sp * std::cos(bstarts[i].theta), sp * std::sin(bstarts[i].theta)};
        p.x += v.x * 0.05, p.y += v.y * 0.05;
        big.set_robot_state(id, p, v, 0);
        preds.push_back({id, {p.x + perr(rng), p.y + perr(rng), p.theta}, v, true});
      }
      const auto tracks = bt.track(t, preds);
      ms.push_back(bt.last_cycle().process_ms);
      cpu.push_back(bt.last_cycle().process_cpu_ms);
      for (int i = 0; i < 12; ++i) e.add(big.robots()[i].pose, tracks[i]);
    }
    std::sort(ms.begin(), ms.end());
    std::sort(cpu.begin(), cpu.end());
    std::printf("%-28s process median %.2f ms/cycle (CPU %.2f ms)\n", "12 moving, 10 cameras", ms[ms.size() / 2],
                cpu[cpu.size() / 2]);
    e.print("12 moving, 10 cameras");
  }
  return 0;
}
