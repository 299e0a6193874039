# Testbed for the Tcl end-to-end tests.
arena:   {width_in: 144, height_in: 120}
scale:   {sim_m_per_arena_in: 8.0, origin_sim_m: [0, 0]}
cycle_ms: 50
cameras:
  - {id: cam0, source: virtual, size: [640, 480], center_in: [36, 30]}
  - {id: cam1, source: virtual, size: [640, 480], center_in: [108, 30]}
  - {id: cam2, source: virtual, size: [640, 480], center_in: [36, 90]}
  - {id: cam3, source: virtual, size: [640, 480], center_in: [108, 90]}
robots:
  - {id: r0, tag: "builtin:0", link: virtual, protocol: sci, start: [20, 20, 0]}
  - {id: r1, tag: "builtin:1", link: virtual, protocol: oi, start: [124, 100, 180]}
obstacles:
  - {polygon_in: [[60, 50], [84, 50], [84, 70], [60, 70]]}
seed: 7
