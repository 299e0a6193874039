#!/usr/bin/env python3
"""Writes the seed corpus of the protobuf harnesses (corpus/NAME/seed-*):
valid requests encoded by protoc from text form. The other corpora are
hand-written files. Run from anywhere: python3 tests/fuzz/make-corpus.py"""
import os
import subprocess
import sys

here = os.path.dirname(os.path.abspath(__file__))
proto_dir = os.path.join(here, "..", "..", "proto")


def encode(message, text):
    return subprocess.run(["protoc", "-I", proto_dir, "--encode=mint.v1." + message, "mint.proto"],
                          input=text.encode(), stdout=subprocess.PIPE, check=True, cwd=proto_dir).stdout


def framed(messages):
    # [length lo][length hi][bytes]: the request sequences of noded/agent harnesses.
    out = b""
    for m in messages:
        out += bytes([len(m) & 0xff, len(m) >> 8]) + m
    return out


def write(harness, name, data):
    d = os.path.join(here, "corpus", harness)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(data)


V = "schema_version: 1 "
noded = lambda body: encode("NodedRequest", V + "request_id: 7 " + body)
write("noded_service", "seed-hello-advance", framed([noded("hello {}"), noded("advance { t_s: 0.5 }")]))
write("noded_service", "seed-translate", framed([noded("hello {}"), noded("translate { amount: 12 speed_mm_s: 200 }"),
                                                 noded("advance { t_s: 2 }"), noded("status {}")]))
write("noded_service", "seed-rotate-stop", framed([noded("rotate { amount: 1.5 speed_mm_s: 150 }"),
                                                   noded("advance { t_s: 0.3 }"), noded("command { kind: STOP_NOW }")]))
write("noded_service", "seed-limit-reset", framed([noded("set_speed_limit { mm_s: 100 }"),
                                                   noded("reset_pose { x_in: 10 y_in: 20 theta_rad: 0.5 }")]))

agent = lambda body: encode("AgentRequest", V + "request_id: 3 " + body)
write("agent_service", "seed-hello-submit", framed([agent("hello {}"),
    agent('submit { id: 1 robot: "r0" target_x_in: 60 target_y_in: 20 speed_mm_s: 200 }'),
    agent("advance { t_s: 1.0 }"), agent("busy {}")]))
write("agent_service", "seed-pose-stop", framed([agent('last_pose { robot: "r1" }'),
    agent('stop { action: STOP source: "fuzz" }'), agent("stop { action: QUERY }"), agent("stop { action: RESUME }")]))

cam = lambda body: encode("CameraRequest", V + "request_id: 5 " + body)
write("camera_service", "seed-describe", cam("describe {}"))
write("camera_service", "seed-track", cam('track { frame_id: 1 frame_time_s: 0.1 rois { roi_id: 1 camera_id: "cam0" '
                                          'x: 280 y: 200 width: 96 height: 96 tag_ids: "builtin:0" } }'))

radio = lambda body: encode("RadioRequest", V + body)
write("radio_request", "seed-hello", radio("hello { experiment_id: 42 mac_address: 3 }"))
write("radio_request", "seed-transmit", radio('transmit { frame_id: 9 dst_mac: -1 ns_packet: "abcdef" }'))
write("radio_request", "seed-clock", radio("clock_probe { client_send_s: 1.5 }"))
