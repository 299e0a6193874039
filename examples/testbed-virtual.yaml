# The embedded virtual testbed: the thesis' 10 ft x 12 ft arena under a 3 x 2
# grid of overhead cameras, Roombas on virtual serial links.
arena:   {width_in: 144, height_in: 120}          # x: 12 ft, y: 10 ft
scale:   {sim_m_per_arena_in: 8.0, origin_sim_m: [0, 0]}   # 1152 m x 960 m in ns
cycle_ms: 50                                      # one tracking/control tick
default_speed_mm_s: 200
cameras:                                          # 6 cameras, 640x480 at 8.89 px/in, turned 90 deg
  - {id: cam0, source: virtual, size: [640, 480], center_in: [27, 36], yaw_deg: 90}    # each sees 54 x 72 in;
  - {id: cam1, source: virtual, size: [640, 480], center_in: [72, 36], yaw_deg: 90}    # neighbours overlap
  - {id: cam2, source: virtual, size: [640, 480], center_in: [117, 36], yaw_deg: 90}   # by 9 in (x) and
  - {id: cam3, source: virtual, size: [640, 480], center_in: [27, 84], yaw_deg: 90}    # 24 in (y)
  - {id: cam4, source: virtual, size: [640, 480], center_in: [72, 84], yaw_deg: 90}
  - {id: cam5, source: virtual, size: [640, 480], center_in: [117, 84], yaw_deg: 90}
robots:
  - {id: r0, tag: "builtin:0", tag_in: 8, link: virtual, protocol: sci, start: [11, 14, 0]}
  - {id: r1, tag: "builtin:1", tag_in: 8, link: virtual, protocol: oi,  start: [100, 60, 90]}
obstacles:
  - {polygon_in: [[62, 50], [82, 50], [82, 66], [62, 66]]}   # a box in the middle
seed: 1
