# 12 lanes for the scaling runs (tests/bench/lanes.tcl): a 144 x 216 in arena,
# robots 17 in apart shuttling along x, 8 cameras (2 x 4) seeing 72 x 54 in each.
arena:   {width_in: 144, height_in: 216}
scale:   {sim_m_per_arena_in: 8.0, origin_sim_m: [0, 0]}
cycle_ms: 50
default_speed_mm_s: 200
cameras:
  - {id: cam0, source: virtual, size: [640, 480], center_in: [36, 27]}
  - {id: cam1, source: virtual, size: [640, 480], center_in: [108, 27]}
  - {id: cam2, source: virtual, size: [640, 480], center_in: [36, 81]}
  - {id: cam3, source: virtual, size: [640, 480], center_in: [108, 81]}
  - {id: cam4, source: virtual, size: [640, 480], center_in: [36, 135]}
  - {id: cam5, source: virtual, size: [640, 480], center_in: [108, 135]}
  - {id: cam6, source: virtual, size: [640, 480], center_in: [36, 189]}
  - {id: cam7, source: virtual, size: [640, 480], center_in: [108, 189]}
robots:
  - {id: r0, tag: "builtin:0", tag_in: 8, link: virtual, protocol: sci, start: [16, 14, 0]}
  - {id: r1, tag: "builtin:1", tag_in: 8, link: virtual, protocol: oi, start: [16, 31, 0]}
  - {id: r2, tag: "builtin:2", tag_in: 8, link: virtual, protocol: sci, start: [16, 48, 0]}
  - {id: r3, tag: "builtin:3", tag_in: 8, link: virtual, protocol: oi, start: [16, 65, 0]}
  - {id: r4, tag: "builtin:4", tag_in: 8, link: virtual, protocol: sci, start: [16, 82, 0]}
  - {id: r5, tag: "builtin:5", tag_in: 8, link: virtual, protocol: oi, start: [16, 99, 0]}
  - {id: r6, tag: "builtin:6", tag_in: 8, link: virtual, protocol: sci, start: [16, 116, 0]}
  - {id: r7, tag: "builtin:7", tag_in: 8, link: virtual, protocol: oi, start: [16, 133, 0]}
  - {id: r8, tag: "builtin:8", tag_in: 8, link: virtual, protocol: sci, start: [16, 150, 0]}
  - {id: r9, tag: "builtin:9", tag_in: 8, link: virtual, protocol: oi, start: [16, 167, 0]}
  - {id: r10, tag: "builtin:10", tag_in: 8, link: virtual, protocol: sci, start: [16, 184, 0]}
  - {id: r11, tag: "builtin:11", tag_in: 8, link: virtual, protocol: oi, start: [16, 201, 0]}
seed: 1
