# One robot and a box in the middle of the arena, on the kinematic model,
# for the fitted replay whose waypoint maps into the box (replay_obstacle.tcl).
arena:   {width_in: 144, height_in: 120}
scale:   {sim_m_per_arena_in: 8.0, origin_sim_m: [0, 0]}
cycle_ms: 50
pose_source: ground-truth
robots:
  - {id: r0, tag: "builtin:0", link: virtual, protocol: sci, start: [20, 30, 0]}
obstacles:
  - {polygon_in: [[60, 50], [84, 50], [84, 70], [60, 70]]}
seed: 3
