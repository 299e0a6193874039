# The virtual testbed's arena, cameras and obstacle with four robots on the
# kinematic model (pose_source: ground-truth): for examples where the
# tracker is not the point (crossing, obstacle-detour, aodv-break), so the
# suite stays quick. Poses say "source": "ground-truth" in mint.jsonl.
arena:   {width_in: 144, height_in: 120}
scale:   {sim_m_per_arena_in: 8.0, origin_sim_m: [0, 0]}
cycle_ms: 50
default_speed_mm_s: 200
pose_source: ground-truth
cameras:
  - {id: cam0, source: virtual, size: [640, 480], center_in: [27, 36], yaw_deg: 90}
  - {id: cam1, source: virtual, size: [640, 480], center_in: [72, 36], yaw_deg: 90}
  - {id: cam2, source: virtual, size: [640, 480], center_in: [117, 36], yaw_deg: 90}
  - {id: cam3, source: virtual, size: [640, 480], center_in: [27, 84], yaw_deg: 90}
  - {id: cam4, source: virtual, size: [640, 480], center_in: [72, 84], yaw_deg: 90}
  - {id: cam5, source: virtual, size: [640, 480], center_in: [117, 84], yaw_deg: 90}
robots:
  - {id: r0, tag: "builtin:0", tag_in: 8, link: virtual, protocol: sci, start: [20, 20, 0]}
  - {id: r1, tag: "builtin:1", tag_in: 8, link: virtual, protocol: oi,  start: [124, 100, 180]}
  - {id: r2, tag: "builtin:2", tag_in: 8, link: virtual, protocol: sci, start: [20, 100, 0]}
  - {id: r3, tag: "builtin:3", tag_in: 8, link: virtual, protocol: oi,  start: [124, 20, 180]}
obstacles:
  - {polygon_in: [[62, 50], [82, 50], [82, 66], [62, 66]]}   # a box in the middle
seed: 1
