#pragma once
// The tracking benchmark's set-up: the thesis' camera rigs (4 cameras 640x480
// at 8.89 px/in over a 12 x 10 ft arena, the same rotated and tilted, and a
// 5 x 2 grid for the 12-robot timing) and the cases the accuracy table
// reports, each with its robots' paths, rendering and lighting.
#include <string>
#include <vector>

#include "tracker/bench/bench_world.hpp"

namespace mint::bench {

inline constexpr double kPxPerIn = 8.89;
inline constexpr double kTagIn = 8.0;
inline constexpr double kCycleS = 0.05;

struct Case {
  std::string name;
  const CalibratedRig* rig;
  std::vector<Path> paths;
  tracker::RenderOptions render;
  tracker::Lighting lighting;
};

Rig grid4();     // 2 x 2 cameras looking straight down, the thesis' arena
Rig rotated4();  // the same arena, cameras yawed and tilted
Rig grid10();    // 5 x 2 cameras over a 350 x 108 in arena

// The accuracy cases, 6 robots each at up to 500 mm/s: inside one camera,
// across a seam, at the 4-camera corner (on `grid`), under rotated cameras
// (`rotated`), with changing light, and with heavy blur and noise.
std::vector<Case> accuracy_cases(const CalibratedRig& grid, const CalibratedRig& rotated,
                                 const tracker::RenderOptions& render, const tracker::Lighting& lighting);

// 12 moving robots spread over grid10's arena.
std::vector<Path> twelve_paths();

}  // namespace mint::bench
