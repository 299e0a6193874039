# The SIFT tracker's error model, read by pose_source: model (tracker/error_model.hpp).
# Measured, not tuned: regenerate with ./mint bench tracking --write-error-model FILE.
measured:
  by: "mint-bench-tracking --write-error-model tracker/error_model.yaml --json /tmp/cameras-bench.json"
  at: "2026-12-16T19:44:04Z"
  on: "virtual cameras (tracker/virtual_camera.hpp), calibrated from their own marker frames: the benchmark's six cases (one camera, seams, a 4-camera corner, rotated and tilted cameras, changing light, blur and noise), every degradation at once, 6 robots shuttling or circling at up to 500 mm/s"
  samples: 1440  # robot-cycles
cycle_s: 0.05  # the correlations and the detection chain are per cycle
along_in: {bias: 0.00178369, sigma: 0.00714127, correlation: 0.633483}  # position error along the robot's heading, in
across_in: {bias: 0.00274139, sigma: 0.0075943, correlation: 0.610317}  # position error across it (left +), in
heading_deg: {bias: -0.0181435, sigma: 0.103849, correlation: 0.247054}  # heading error (CCW +), deg
detection:
  rate: 1  # robot-cycles with a pose
  lose_per_cycle: 0  # P(no pose next cycle | a pose now)
  regain_per_cycle: 1  # P(a pose next cycle | none now); 1 when no loss seen
  losses_seen: 0
reported:  # what the tracker says of its own poses
  error_in: 0.00811117  # mean 1-sigma estimate (err_in in mint.jsonl)
  inliers: 34.9201
latency_ms: 16.9897  # capture to pose in real time (CPU of a predictive cycle, 4 moving robots); 0 in lockstep
