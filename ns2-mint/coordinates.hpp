#pragma once
// Simulation metres <-> arena inches (miniaturization), by the testbed file's
// scale and offset. Time is not scaled: a robot moving at v mm/s on the arena
// moves at v / 25.4 * scale m/s in the simulation.
#include "mint/geometry.hpp"
#include "testbed/testbed_config.hpp"

namespace mint::ns2 {

class CoordinateMap {
 public:
  explicit CoordinateMap(const agent::ScaleConfig& scale) : scale_(scale) {}

  Point2 to_arena(const Point2& sim_m) const {
    return {(sim_m.x - scale_.origin_sim_m.x) / scale_.sim_m_per_arena_in,
            (sim_m.y - scale_.origin_sim_m.y) / scale_.sim_m_per_arena_in};
  }
  Point2 to_sim(const Point2& arena_in) const {
    return {scale_.origin_sim_m.x + arena_in.x * scale_.sim_m_per_arena_in,
            scale_.origin_sim_m.y + arena_in.y * scale_.sim_m_per_arena_in};
  }
  double length_to_sim(double arena_in) const { return arena_in * scale_.sim_m_per_arena_in; }
  double speed_to_arena_mm_s(double sim_m_s) const { return sim_m_s / scale_.sim_m_per_arena_in * kMmPerInch; }
  double speed_to_sim_m_s(double arena_mm_s) const { return arena_mm_s / kMmPerInch * scale_.sim_m_per_arena_in; }

 private:
  agent::ScaleConfig scale_;
};

}  // namespace mint::ns2
