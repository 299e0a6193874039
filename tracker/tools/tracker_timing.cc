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
#include <optional>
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

constexpr double kPpi = 8.89, kTagIn = 8.0;
constexpr int kRobots = 6;
// Robots: one inside a camera, on a vertical seam, on a horizontal seam, at the 4-corner, two more.
const Pose2 kStarts[kRobots] = {{30, 25, 0.3}, {71, 30, 1.2}, {110, 54, -0.7}, {71, 54, 2.5}, {40, 85, -2.0}, {105, 88, 0.9}};

struct Options {
  unsigned seed = 1;
  bool clean = false, verbose = false, serial = false;
  double roi_scale = -1, margin = -1, contrast = -1;
  int max_features = -1, layers = 0;
  int cycles = 40;
  int threads = -1;
};

// nullopt: an argument it does not know (or one without its value).
std::optional<Options> parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--seed") && i + 1 < argc)
      o.seed = static_cast<unsigned>(std::stoul(argv[++i]));
    else if (!std::strcmp(argv[i], "--clean"))
      o.clean = true;
    else if (!std::strcmp(argv[i], "--verbose"))
      o.verbose = true;
    else if (!std::strcmp(argv[i], "--serial"))
      o.serial = true;
    else if (!std::strcmp(argv[i], "--roi-scale") && i + 1 < argc)
      o.roi_scale = std::stod(argv[++i]);
    else if (!std::strcmp(argv[i], "--margin") && i + 1 < argc)
      o.margin = std::stod(argv[++i]);
    else if (!std::strcmp(argv[i], "--max-features") && i + 1 < argc)
      o.max_features = std::stoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--octave-layers") && i + 1 < argc)
      o.layers = std::stoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--contrast") && i + 1 < argc)
      o.contrast = std::stod(argv[++i]);
    else if (!std::strcmp(argv[i], "--cycles") && i + 1 < argc)
      o.cycles = std::stoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--threads") && i + 1 < argc)
      o.threads = std::stoi(argv[++i]);
    else
      return std::nullopt;
  }
  return o;
}

TrackerOptions tracker_options(const Options& o) {
  TrackerOptions topts;
  topts.parallel = !o.serial;
  if (o.roi_scale > 0) topts.match.sift.roi_scale = o.roi_scale;
  if (o.max_features >= 0) topts.match.sift.max_features = o.max_features;
  if (o.margin >= 0) topts.roi_margin_in = o.margin;
  if (o.layers > 0) topts.match.sift.octave_layers = o.layers;
  if (o.contrast > 0) topts.match.sift.contrast_threshold = o.contrast;
  return topts;
}

double ms_between(std::chrono::steady_clock::time_point a, std::chrono::steady_clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

// The predictions' error (~0.5 in): one generator and one distribution for
// the whole run, so the figures depend on the seed only.
struct PredictionNoise {
  explicit PredictionNoise(unsigned seed) : rng(seed) {}
  std::mt19937 rng;
  std::normal_distribution<double> perr{0.0, 0.5};
  double operator()() { return perr(rng); }
};

// The thesis arena: 2x2 cameras overlapping by ~2 in; the corner of all four is at (71, 54).
void grid_cameras(Scene& scene, const Options& o, std::vector<std::shared_ptr<VirtualCamera>>& cams,
                  std::vector<TrackerCamera>& tcams) {
  const Point2 centres[4] = {{35, 27}, {107, 27}, {35, 81}, {107, 81}};
  for (int c = 0; c < 4; ++c) {
    CameraPose pose;
    pose.center_in = centres[c];
    pose.px_per_in = kPpi;
    VirtualCameraConfig cfg;
    cfg.id = "cam" + std::to_string(c);
    cfg.image_to_arena = homography_from_pose(pose);
    if (o.clean) cfg.render = clean_render_options();
    cams.push_back(std::make_shared<VirtualCamera>(cfg, scene, o.seed * 100 + c));
    tcams.push_back({CameraModel(cfg.id, cfg.size, cfg.image_to_arena), cams.back()});
  }
}

TagLibrary train(const std::vector<std::string>& specs) {
  auto t0 = std::chrono::steady_clock::now();
  TagLibrary lib(specs, kTagIn, training_for(kPpi, SiftOptions{}.roi_scale));
  const double train_ms = ms_between(t0, std::chrono::steady_clock::now());
  size_t desc = 0;
  for (const auto& t : lib.tags()) desc += t.descriptors.rows;
  std::printf("training: %d tags in %.0f ms, %.0f descriptors/tag\n", kRobots, train_ms, double(desc) / kRobots);
  return lib;
}

// Cost breakdown of one robot's ROI in one camera.
void roi_cost(const TrackerCamera& tcam, VirtualCamera& cam, const TagLibrary& lib, const std::string& spec) {
  const cv::Rect roi =
      tcam.model.roi_for_disc({kStarts[0].x, kStarts[0].y}, kTagIn * std::sqrt(0.5) + TrackerOptions{}.roi_margin_in);
  const Frame f = cam.capture(0.0, {roi});
  struct Cfg {
    double scale;
    int maxf;
    double contrast;
  };
  for (const Cfg& cfg : {Cfg{1.0, 80, 0.04}, Cfg{0.75, 80, 0.04}, Cfg{0.75, 60, 0.04}, Cfg{0.75, 40, 0.04}, Cfg{0.6, 60, 0.04}}) {
    SiftOptions so;
    so.roi_scale = cfg.scale;
    so.max_features = cfg.maxf;
    so.contrast_threshold = cfg.contrast;
    const int reps = 40;
    auto a = std::chrono::steady_clock::now();
    Features feats;
    for (int r = 0; r < reps; ++r) feats = detect_sift(f.images[0], roi.tl(), so);
    auto b = std::chrono::steady_clock::now();
    const double sift_ms = ms_between(a, b) / reps;
    std::vector<TagMatches> m;
    const TagLibrary scaled = lib.retrained(training_for(kPpi, cfg.scale));
    b = std::chrono::steady_clock::now();
    for (int r = 0; r < reps; ++r) m = match_features(feats, {spec}, scaled);
    auto c = std::chrono::steady_clock::now();
    std::printf("maxf %d contrast %.2f ", cfg.maxf, cfg.contrast);
    std::printf("ROI %dx%d scale %.2f: SIFT %.2f ms (%zu features), match %.2f ms (%zu pairs)\n", roi.width,
                roi.height, cfg.scale, sift_ms, feats.points.size(), ms_between(b, c) / reps, m[0].pairs.size());
  }
}

// Rendering cost by stage (full frame of the camera and one robot's ROI).
void render_cost(const TrackerCamera& tcam, VirtualCamera& cam) {
  const cv::Rect roi = tcam.model.roi_for_disc({kStarts[0].x, kStarts[0].y}, kTagIn * std::sqrt(0.5) + 2.5);
  const RenderOptions base = cam.options();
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
    cam.set_options(v.o);
    auto a = std::chrono::steady_clock::now();
    cam.capture(0.0, {});
    auto b = std::chrono::steady_clock::now();
    for (int r = 0; r < 5; ++r) cam.capture(0.0, {roi});
    auto c = std::chrono::steady_clock::now();
    std::printf("render %-26s full %.1f ms, ROI %.2f ms\n", v.name, ms_between(a, b), ms_between(b, c) / 5);
  }
  cam.set_options(base);
}

void full_scans(Tracker& tracker, const Scene& scene, bool verbose) {
  Errors e;
  double cap = 0, proc = 0, cpu = 0;
  const int scans = 3;
  for (int k = 0; k < scans; ++k) {
    tracker.reset();
    const auto tracks = tracker.track(k * 0.05, {});
    cap += tracker.last_cycle().capture_ms;
    proc += tracker.last_cycle().process_ms;
    cpu += tracker.last_cycle().process_cpu_ms;
    for (int i = 0; i < kRobots; ++i) {
      e.add(scene.robots()[i].pose, tracks[i]);
      if (tracks[i].lost && verbose) std::printf("  full scan r%d lost: %s\n", i, tracks[i].reason.c_str());
    }
  }
  std::printf("full scan (4 cameras): process %.1f ms (CPU %.1f ms), render %.1f ms per scan\n", proc / scans,
              cpu / scans, cap / scans);
  e.print("full scan poses");
}

constexpr double kSpeedInS = 500.0 / kMmPerInch;

// The predictions of one cycle: the first k robots drive back and forth
// around their starts (so each stays where its case is), the others stand.
std::vector<Prediction> move_robots(Scene& scene, int k, double t, PredictionNoise& noise) {
  std::vector<Prediction> preds;
  for (int i = 0; i < kRobots; ++i) {
    const std::string id = "r" + std::to_string(i);
    Pose2 p = scene.robot(id).pose;
    Point2 v{0, 0};
    double omega = 0;
    if (i < k) {
      const double phase = std::sin(2 * kPi * (t - 100.0 * k) / 4.0);
      const double heading = kStarts[i].theta;
      const double sp = kSpeedInS * phase;
      v = {sp * std::cos(heading), sp * std::sin(heading)};
      p.x += v.x * 0.05, p.y += v.y * 0.05;
      omega = 0.4 * phase;
      p.theta = wrap_angle(p.theta + omega * 0.05);
    }
    scene.set_robot_state(id, p, v, omega);
    Pose2 guess{p.x + noise(), p.y + noise(), p.theta + 0.02 * noise()};
    preds.push_back({id, guess, v, i < k});
  }
  return preds;
}

double median_of(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// Predictive: k moving robots at up to 500 mm/s, predictions off by ~0.5 in.
void predictive(Tracker& tracker, Scene& scene, int k, const Options& o, PredictionNoise& noise) {
  Errors e;
  double proc = 0, cap = 0;
  int n = 0;
  std::vector<double> cycle_ms, cycle_cpu;
  int fallbacks = 0;
  // Start every robot where it is, found by a full scan.
  for (int i = 0; i < kRobots; ++i) scene.set_robot_state("r" + std::to_string(i), kStarts[i]);
  tracker.reset();
  double t = 100.0 * k;
  tracker.track(t, {});
  for (int cyc = 0; cyc < o.cycles; ++cyc) {
    t += 0.05;
    const auto tracks = tracker.track(t, move_robots(scene, k, t, noise));
    proc += tracker.last_cycle().process_ms;
    cap += tracker.last_cycle().capture_ms;
    ++n;
    for (int i = 0; i < k; ++i) {
      e.add(scene.robots()[i].pose, tracks[i]);
      if (tracks[i].lost && o.verbose)
        std::printf("  t=%.2f r%d lost: %s (features %d)\n", t, i, tracks[i].reason.c_str(), tracks[i].features);
    }
    cycle_ms.push_back(tracker.last_cycle().process_ms);
    cycle_cpu.push_back(tracker.last_cycle().process_cpu_ms);
    fallbacks += tracker.last_cycle().fallbacks;
  }
  char name[64];
  std::snprintf(name, sizeof name, "predictive %d moving", k);
  const double median = median_of(cycle_ms), median_cpu = median_of(cycle_cpu);
  std::printf(
      "%-28s process mean %.2f median %.2f ms/cycle (median %.2f ms/robot; CPU %.2f ms/robot), render %.2f ms/cycle\n",
      name, proc / n, median, median / k, median_cpu / k, cap / n);
  e.print(name);
  std::printf("%-28s %d robot measurements retried at the fallback scale\n", name, fallbacks);
}

// 12 moving robots under 10 cameras (5 x 2 grid, 360 x 108 in covered).
void twelve_robots(const Options& o, const TrackerOptions& topts, PredictionNoise& noise) {
  Scene big(360, 108, {}, o.seed + 1);
  std::vector<std::shared_ptr<VirtualCamera>> bcams;
  std::vector<TrackerCamera> btcams;
  for (int r = 0; r < 2; ++r)
    for (int c = 0; c < 5; ++c) {
      CameraPose pose;
      pose.center_in = {35.0 + 72.0 * c, 27.0 + 54.0 * r};
      VirtualCameraConfig cfg;
      cfg.id = "cam" + std::to_string(r * 5 + c);
      cfg.image_to_arena = homography_from_pose(pose);
      if (o.clean) cfg.render = clean_render_options();
      bcams.push_back(std::make_shared<VirtualCamera>(cfg, big, o.seed * 1000 + r * 5 + c));
      btcams.push_back({CameraModel(cfg.id, cfg.size, cfg.image_to_arena), bcams.back()});
    }
  std::vector<std::string> bspecs;
  std::vector<TrackedRobot> brobots;
  std::vector<Pose2> bstarts;
  std::uniform_real_distribution<double> ua(-kPi, kPi);
  for (int i = 0; i < 12; ++i) {
    bspecs.push_back("builtin:" + std::to_string(i));
    Pose2 p{30.0 * i + 15, i % 2 ? 30.0 : 78.0, ua(noise.rng)};
    bstarts.push_back(p);
    big.add_robot("b" + std::to_string(i), load_tag_image(bspecs[i]), kTagIn, i, p);
    brobots.push_back({"b" + std::to_string(i), bspecs[i]});
  }
  Tracker bt(btcams, TagLibrary(bspecs, kTagIn, training_for(kPpi, topts.match.sift.roi_scale)), brobots, topts);
  std::vector<Prediction> preds;
  for (int i = 0; i < 12; ++i) preds.push_back({"b" + std::to_string(i), bstarts[i], {}, false});
  bt.track(0, preds);
  Errors e;
  std::vector<double> ms, cpu;
  double t = 0;
  for (int cyc = 0; cyc < o.cycles; ++cyc) {
    t += 0.05;
    preds.clear();
    for (int i = 0; i < 12; ++i) {
      const std::string id = "b" + std::to_string(i);
      Pose2 p = big.robot(id).pose;
      const double sp = kSpeedInS * std::sin(2 * kPi * t / 4.0);
      const Point2 v{sp * std::cos(bstarts[i].theta), sp * std::sin(bstarts[i].theta)};
      p.x += v.x * 0.05, p.y += v.y * 0.05;
      big.set_robot_state(id, p, v, 0);
      preds.push_back({id, {p.x + noise(), p.y + noise(), p.theta}, v, true});
    }
    const auto tracks = bt.track(t, preds);
    ms.push_back(bt.last_cycle().process_ms);
    cpu.push_back(bt.last_cycle().process_cpu_ms);
    for (int i = 0; i < 12; ++i) e.add(big.robots()[i].pose, tracks[i]);
  }
  std::printf("%-28s process median %.2f ms/cycle (CPU %.2f ms)\n", "12 moving, 10 cameras", median_of(ms),
              median_of(cpu));
  e.print("12 moving, 10 cameras");
}

}  // namespace

int main(int argc, char** argv) {
  const std::optional<Options> parsed = parse(argc, argv);
  if (!parsed) {
    std::fprintf(
        stderr,
        "usage: %s [--seed N] [--clean] [--cycles N] [--threads N] [--serial] [--verbose] [--roi-scale S] [--margin IN] [--max-features N] [--octave-layers N] [--contrast C]\n",
        argv[0]);
    return 2;
  }
  const Options& o = *parsed;
  if (o.threads >= 0) cv::setNumThreads(o.threads);
  std::printf("OpenCV threads: %d\n", cv::getNumThreads());
  if (FILE* f = std::fopen("/proc/loadavg", "r")) {
    char buf[64] = {0};
    if (std::fgets(buf, sizeof buf, f)) std::printf("load average at start: %s", buf);
    std::fclose(f);
  }
  Scene scene(144, 120, {}, o.seed);
  std::vector<std::string> specs;
  for (int i = 0; i < kRobots; ++i) specs.push_back("builtin:" + std::to_string(i));
  std::vector<std::shared_ptr<VirtualCamera>> cams;
  std::vector<TrackerCamera> tcams;
  grid_cameras(scene, o, cams, tcams);
  for (int i = 0; i < kRobots; ++i)
    scene.add_robot("r" + std::to_string(i), load_tag_image(specs[i]), kTagIn, i, kStarts[i]);
  const TagLibrary lib = train(specs);
  std::vector<TrackedRobot> robots;
  for (int i = 0; i < kRobots; ++i) robots.push_back({"r" + std::to_string(i), specs[i]});
  const TrackerOptions topts = tracker_options(o);
  Tracker tracker(tcams, lib, robots, topts);

  roi_cost(tcams[0], *cams[0], lib, specs[0]);
  render_cost(tcams[0], *cams[0]);
  full_scans(tracker, scene, o.verbose);
  PredictionNoise noise(o.seed);
  for (int k = 1; k <= 4; ++k) predictive(tracker, scene, k, o, noise);
  twelve_robots(o, topts, noise);
  return 0;
}
