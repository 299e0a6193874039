# The virtual testbed of testbed-virtual.yaml (same arena, cameras, robots and
# obstacle), split into processes as on a real installation: the six cameras
# are served by two mint-camera-server processes (cam0-2 and cam3-5), each
# robot's driver and virtual Roomba runs in its own mint-noded (lockstep:
# virtual time, moved only by the agent), and ns talks to a mint-agent.
# Start them first (README.md, "A distributed set-up"):
#   ./mint camera-server --testbed examples/testbed-distributed.yaml --cameras cam0,cam1,cam2
#   ./mint camera-server --testbed examples/testbed-distributed.yaml --cameras cam3,cam4,cam5
#   ./mint noded --robot virtual --protocol sci --start 11,14,0 --bind tcp://127.0.0.1:5580
#   ./mint noded --robot virtual --protocol oi --start 100,60,90 --bind tcp://127.0.0.1:5581
#   ./mint agent --testbed examples/testbed-distributed.yaml --bind tcp://127.0.0.1:5570
arena:   {width_in: 144, height_in: 120}          # x: 12 ft, y: 10 ft
scale:   {sim_m_per_arena_in: 8.0, origin_sim_m: [0, 0]}   # 1152 m x 960 m in ns
cycle_ms: 50                                      # one tracking/control tick
default_speed_mm_s: 200
agent: tcp://127.0.0.1:5570                       # ns drives this mint-agent
cameras:                                          # 6 cameras, 640x480 at 8.89 px/in, turned 90 deg
  - {id: cam0, source: virtual, size: [640, 480], center_in: [27, 36], yaw_deg: 90, server: tcp://127.0.0.1:5560}
  - {id: cam1, source: virtual, size: [640, 480], center_in: [72, 36], yaw_deg: 90, server: tcp://127.0.0.1:5560}
  - {id: cam2, source: virtual, size: [640, 480], center_in: [117, 36], yaw_deg: 90, server: tcp://127.0.0.1:5560}
  - {id: cam3, source: virtual, size: [640, 480], center_in: [27, 84], yaw_deg: 90, server: tcp://127.0.0.1:5561}
  - {id: cam4, source: virtual, size: [640, 480], center_in: [72, 84], yaw_deg: 90, server: tcp://127.0.0.1:5561}
  - {id: cam5, source: virtual, size: [640, 480], center_in: [117, 84], yaw_deg: 90, server: tcp://127.0.0.1:5561}
robots:                                           # start: must be where each noded's --start put it
  - {id: r0, tag: "builtin:0", tag_in: 8, protocol: sci, start: [11, 14, 0], noded: tcp://127.0.0.1:5580}
  - {id: r1, tag: "builtin:1", tag_in: 8, protocol: oi,  start: [100, 60, 90], noded: tcp://127.0.0.1:5581}
obstacles:
  - {polygon_in: [[62, 50], [82, 50], [82, 66], [62, 66]]}   # a box in the middle
seed: 1
