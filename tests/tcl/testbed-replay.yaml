# Twelve robots on the kinematic model (pose_source: ground-truth): the
# replay tests check the replay, not the tracker, and must stay quick.
arena:   {width_in: 144, height_in: 120}
scale:   {sim_m_per_arena_in: 8.0, origin_sim_m: [0, 0]}
cycle_ms: 50
pose_source: ground-truth
robots:
  - {id: r0, tag: "builtin:0", link: virtual, protocol: sci, start: [20, 30, 0]}
  - {id: r1, tag: "builtin:1", link: virtual, protocol: sci, start: [41, 30, 0]}
  - {id: r2, tag: "builtin:2", link: virtual, protocol: sci, start: [62, 30, 0]}
  - {id: r3, tag: "builtin:3", link: virtual, protocol: sci, start: [83, 30, 0]}
  - {id: r4, tag: "builtin:4", link: virtual, protocol: sci, start: [104, 30, 0]}
  - {id: r5, tag: "builtin:5", link: virtual, protocol: sci, start: [125, 30, 0]}
  - {id: r6, tag: "builtin:6", link: virtual, protocol: sci, start: [20, 90, 0]}
  - {id: r7, tag: "builtin:7", link: virtual, protocol: sci, start: [41, 90, 0]}
  - {id: r8, tag: "builtin:8", link: virtual, protocol: sci, start: [62, 90, 0]}
  - {id: r9, tag: "builtin:9", link: virtual, protocol: sci, start: [83, 90, 0]}
  - {id: r10, tag: "builtin:10", link: virtual, protocol: sci, start: [104, 90, 0]}
  - {id: r11, tag: "builtin:11", link: virtual, protocol: sci, start: [125, 90, 0]}
seed: 3
