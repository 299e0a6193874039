# A hardware testbed: the thesis' 10 ft x 12 ft arena (the same arena and
# scale as testbed-virtual.yaml, so examples/diamond.tcl runs on it
# unchanged) under four USB cameras, two real Roombas on serial cables.
# A template: edit the devices, ports and starts to match your installation.
#
# Before the first run:
#   1. calibrate the cameras (ArUco markers on the floor at known places):
#        ./mint calibrate --markers markers.yml --camera cam0=cam0.png ... \
#            --source cam0=/dev/video0 ... --out calibration
#      writes calibration/<id>.calib.yml (named below) and reports the
#      reprojection error and any coverage gap;
#   2. start one driver process per Roomba, on the machine its cable is on:
#        ./mint noded --robot /dev/ttyUSB0 --protocol sci --bind tcp://127.0.0.1:5580
#        ./mint noded --robot /dev/ttyUSB1 --protocol oi --baud 115200 --bind tcp://127.0.0.1:5581
#   3. ./mint run examples/diamond.tcl examples/testbed-hardware.yaml
#      (real cameras: the script switches to ns-2's RealTime scheduler).
# A camera on another machine: make the agent's client identity once here
#   ./mint noded --gen-client-keys keys                    (keys/client.public/.secret)
# and add `client_keys: keys` to this file; serve the camera there with
#   ./mint camera-server --gen-curve-keys cam3-keys        (once: cam3-keys/camera-server.public/.secret)
#   ./mint camera-server --testbed testbed-hardware.yaml --cameras cam3 --bind tcp://0.0.0.0:5560 \
#       --curve-keys cam3-keys --allow-client-key client.public
# and add to its entry below: server: tcp://HOST:5560, server_public_key: cam3-keys/camera-server.public
# Emergency (software) stop of both robots without the agent: ./mint stop examples/testbed-hardware.yaml
arena:   {width_in: 144, height_in: 120}          # x: 12 ft, y: 10 ft
scale:   {sim_m_per_arena_in: 8.0, origin_sim_m: [0, 0]}   # 1152 m x 960 m in ns
cycle_ms: 50                                      # one tracking/control tick
default_speed_mm_s: 200
cameras:                                          # calibration files written by ./mint calibrate
  - {id: cam0, source: /dev/video0, calibration: calibration/cam0.calib.yml}
  - {id: cam1, source: /dev/video1, calibration: calibration/cam1.calib.yml}
  - {id: cam2, source: /dev/video2, calibration: calibration/cam2.calib.yml}
  - {id: cam3, source: /dev/video3, calibration: calibration/cam3.calib.yml}
robots:                                           # tag: the image printed on the robot's top
  - {id: r0, tag: "builtin:0", tag_in: 8, protocol: sci, start: [11, 14, 0], noded: tcp://127.0.0.1:5580}
  - {id: r1, tag: "builtin:1", tag_in: 8, protocol: oi,  start: [100, 60, 90], noded: tcp://127.0.0.1:5581}
obstacles:
  - {polygon_in: [[62, 50], [82, 50], [82, 66], [62, 66]]}   # measure yours
seed: 1
