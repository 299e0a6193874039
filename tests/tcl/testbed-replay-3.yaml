# Three robots on the kinematic model, for the BonnMotion replay test.
arena:   {width_in: 144, height_in: 120}
scale:   {sim_m_per_arena_in: 8.0, origin_sim_m: [0, 0]}
cycle_ms: 50
pose_source: ground-truth
robots:
  - {id: r0, tag: "builtin:0", link: virtual, protocol: sci, start: [20, 30, 0]}
  - {id: r1, tag: "builtin:1", link: virtual, protocol: sci, start: [41, 30, 0]}
  - {id: r2, tag: "builtin:2", link: virtual, protocol: sci, start: [62, 30, 0]}
seed: 3
