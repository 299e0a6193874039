#include "tracker/bench/tracking_cases.hpp"

namespace mint::bench {
namespace {

constexpr double kInPerMm = 1.0 / kMmPerInch;

double mm_s(double v) { return v * kInPerMm; }

}  // namespace

Rig grid4() {
  Rig r{"grid4", 144, 120, {}};
  const Point2 centres[4] = {{35, 27}, {107, 27}, {35, 81}, {107, 81}};
  for (const auto& c : centres) {
    RigCamera cam;
    cam.pose.center_in = c;
    cam.pose.px_per_in = kPxPerIn;
    cam.lens = tracker::LensDistortion{cv::Matx33d(600, 0, 319.5, 0, 600, 239.5, 0, 0, 1), {-0.06, 0.01, 0, 0}};
    r.cameras.push_back(cam);
  }
  return r;
}

Rig rotated4() {
  Rig r{"rotated4", 144, 120, {}};
  struct P {
    Point2 c;
    double yaw, tilt;
  };
  const P poses[4] = {{{36, 30}, 30, 6}, {{106, 28}, -25, 8}, {{38, 84}, 90, 0}, {{104, 86}, 180, 5}};
  for (const auto& p : poses) {
    RigCamera cam;
    cam.pose.center_in = p.c;
    cam.pose.px_per_in = kPxPerIn;
    cam.pose.yaw_deg = p.yaw;
    cam.pose.tilt_deg = p.tilt;
    cam.lens = tracker::LensDistortion{cv::Matx33d(600, 0, 319.5, 0, 600, 239.5, 0, 0, 1), {-0.05, 0.008, 0, 0}};
    r.cameras.push_back(cam);
  }
  return r;
}

Rig grid10() {
  Rig r{"grid10", 350, 108, {}};
  for (int row = 0; row < 2; ++row)
    for (int col = 0; col < 5; ++col) {
      RigCamera cam;
      cam.pose.center_in = {35.0 + 70.0 * col, 27.0 + 54.0 * row};
      cam.pose.px_per_in = kPxPerIn;
      cam.lens = tracker::LensDistortion{cv::Matx33d(600, 0, 319.5, 0, 600, 239.5, 0, 0, 1), {-0.06, 0.01, 0, 0}};
      r.cameras.push_back(cam);
    }
  return r;
}

std::vector<Case> accuracy_cases(const CalibratedRig& grid, const CalibratedRig& rotated,
                                 const tracker::RenderOptions& render, const tracker::Lighting& lighting) {
  // Robot peak speeds up to 500 mm/s.
  const double v500 = mm_s(500), v450 = mm_s(450), v400 = mm_s(400), v350 = mm_s(350), v300 = mm_s(300),
               v250 = mm_s(250);
  std::vector<Case> cases;
  cases.push_back({"one_camera",
                   &grid,
                   {shuttle({24, 22}, 0.3, 6, v500, 0.0), circle({48, 34}, 6, v250, 1.0),
                    shuttle({96, 20}, 2.0, 6, v450, 2.0), circle({120, 36}, 6, v300, 0.5),
                    shuttle({30, 80}, -1.0, 6, v400, 1.5), shuttle({112, 86}, 1.2, 6, v350, 2.5)},
                   render,
                   lighting});
  cases.push_back({"seam_2_cameras",
                   &grid,
                   {shuttle({71, 22}, 0.0, 7, v500, 0.0), circle({71, 86}, 6, v300, 1.0),
                    shuttle({24, 54}, kPi / 2, 7, v450, 2.0), circle({118, 54}, 5, v250, 0.5),
                    shuttle({45, 28}, 1.0, 5, v400, 1.5), shuttle({100, 82}, 2.5, 5, v350, 2.5)},
                   render,
                   lighting});
  cases.push_back({"corner_4_cameras",
                   &grid,
                   {circle({71, 54}, 4, v300, 0.0), shuttle({50, 54}, kPi / 2, 5, v450, 1.0),
                    shuttle({92, 54}, kPi / 2, 5, v500, 2.0), shuttle({71, 33}, 0.0, 5, v400, 0.5),
                    shuttle({71, 76}, 0.0, 5, v350, 1.5), circle({30, 25}, 6, v250, 2.5)},
                   render,
                   lighting});
  cases.push_back({"rotated_cameras",
                   &rotated,
                   {shuttle({36, 30}, 0.5, 6, v500, 0.0), shuttle({72, 30}, 0.0, 5, v450, 1.0),
                    circle({106, 28}, 5, v250, 2.0), shuttle({38, 84}, kPi / 2, 6, v400, 0.5),
                    circle({104, 86}, 6, v300, 1.5), shuttle({22, 100}, 0.0, 4, v350, 2.5)},
                   render,
                   lighting});
  tracker::Lighting changing = lighting;
  changing.gain = 0.85;
  changing.flicker_amplitude = 0.35;
  changing.flicker_period_s = 1.2;
  changing.spot_gain = 0.5;
  changing.spot_in = {100, 40};
  cases.push_back({"lighting_change",
                   &grid,
                   {shuttle({24, 22}, 1.3, 6, v450, 0.7), circle({48, 34}, 6, v300, 2.0),
                    shuttle({96, 20}, 0.4, 6, v500, 1.1), circle({120, 36}, 6, v250, 0.2),
                    shuttle({30, 80}, 0.2, 6, v350, 2.2), shuttle({112, 86}, -0.6, 6, v400, 0.9)},
                   render,
                   changing});
  tracker::RenderOptions rough = render;
  rough.noise_sigma = 7.0;
  rough.blur_sigma = 1.4;
  cases.push_back({"blur_noise",
                   &grid,
                   {shuttle({71, 22}, 0.2, 7, v450, 0.3), circle({71, 86}, 6, v250, 1.3),
                    shuttle({24, 54}, 1.4, 7, v500, 2.3), circle({118, 54}, 5, v300, 0.8),
                    shuttle({45, 28}, 2.2, 5, v350, 1.8), shuttle({100, 82}, -2.0, 5, v400, 2.8)},
                   rough,
                   lighting});
  return cases;
}

std::vector<Path> twelve_paths() {
  const double v500 = mm_s(500), v300 = mm_s(300);
  std::vector<Path> twelve;
  for (int i = 0; i < 12; ++i) {
    const Point2 centre{35.0 + 70.0 * (i % 5) + (i >= 10 ? 20.0 : 0.0), i < 5 ? 24.0 : (i < 10 ? 84.0 : 54.0)};
    twelve.push_back(i % 3 == 1 ? circle(centre, 5, v300, 0.4 * i) : shuttle(centre, 0.5 * i, 6, v500 - 10.0 * i, 0.3 * i));
  }
  return twelve;
}

}  // namespace mint::bench
