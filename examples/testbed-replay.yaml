# The virtual twin of a 12-robot arena for replays (examples/replay-setdest.tcl):
# pose_source: model — the drivers, virtual Roombas (real SCI bytes),
# controller and planner run for real; the tracker is replaced by its
# measured error model over these six cameras' views (nothing is rendered),
# so the suite stays quick and the closed loop is the real one.
arena:   {width_in: 144, height_in: 120}
scale:   {sim_m_per_arena_in: 8.0, origin_sim_m: [0, 0]}
cycle_ms: 50
pose_source: model
cameras:
  - {id: cam0, source: virtual, size: [640, 480], center_in: [27, 36], yaw_deg: 90}
  - {id: cam1, source: virtual, size: [640, 480], center_in: [72, 36], yaw_deg: 90}
  - {id: cam2, source: virtual, size: [640, 480], center_in: [117, 36], yaw_deg: 90}
  - {id: cam3, source: virtual, size: [640, 480], center_in: [27, 84], yaw_deg: 90}
  - {id: cam4, source: virtual, size: [640, 480], center_in: [72, 84], yaw_deg: 90}
  - {id: cam5, source: virtual, size: [640, 480], center_in: [117, 84], yaw_deg: 90}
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
