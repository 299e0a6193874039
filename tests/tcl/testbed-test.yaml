# Testbed for the Tcl end-to-end tests.
arena:   {width_in: 144, height_in: 120}
scale:   {sim_m_per_arena_in: 8.0, origin_sim_m: [0, 0]}
cycle_ms: 50
cameras:                                          # 6 cameras, 640x480 at 8.89 px/in, turned 90 deg
  - {id: cam0, source: virtual, size: [640, 480], center_in: [27, 36], yaw_deg: 90}    # each sees 54 x 72 in;
  - {id: cam1, source: virtual, size: [640, 480], center_in: [72, 36], yaw_deg: 90}    # neighbours overlap
  - {id: cam2, source: virtual, size: [640, 480], center_in: [117, 36], yaw_deg: 90}   # by 9 in (x) and
  - {id: cam3, source: virtual, size: [640, 480], center_in: [27, 84], yaw_deg: 90}    # 24 in (y)
  - {id: cam4, source: virtual, size: [640, 480], center_in: [72, 84], yaw_deg: 90}
  - {id: cam5, source: virtual, size: [640, 480], center_in: [117, 84], yaw_deg: 90}
robots:
  - {id: r0, tag: "builtin:0", link: virtual, protocol: sci, start: [20, 20, 0]}
  - {id: r1, tag: "builtin:1", link: virtual, protocol: oi, start: [124, 100, 180]}
obstacles:
  - {polygon_in: [[60, 50], [84, 50], [84, 70], [60, 70]]}
seed: 7
