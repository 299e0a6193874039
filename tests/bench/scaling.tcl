# scaling.tcl N [SECONDS] — the scaling case of ./mint bench experiment:
# N robots (1..12) shuttling back and forth at once, each in a lane of its
# own (no conflicts), full vision (rendered frames through the SIFT tracker)
# or pose_source: model, for SECONDS (default 60) of simulated time. The testbed is the virtual
# example's arena and six cameras without the box in the middle; lanes are
# 20 in apart in two columns (robots are 13.4 in across). What it measures:
# wall time per tracking cycle against the number of moving robots.
if {$argc < 1} { error "usage: ns scaling.tcl N ?SECONDS? ?sift|model?" }
set n [lindex $argv 0]
set stop [expr {$argc > 1 ? [lindex $argv 1] : 60.0}]
# The fidelity: sift (full vision, the default) or model (the tracker's
# error model instead of rendering and SIFT; drivers, controller, planner real).
set pose_source [expr {$argc > 2 ? [lindex $argv 2] : "sift"}]
if {$pose_source ni {sift model}} { error "scaling.tcl: the pose source must be sift or model, not '$pose_source'" }
if {![string is integer -strict $n] || $n < 1 || $n > 12} { error "scaling.tcl: N must be 1..12, not '$n'" }
if {![string is double -strict $stop] || $stop <= 1} { error "scaling.tcl: SECONDS must be a number > 1, not '$stop'" }

# Lane k: column k % 2 (x 14..58 in or 86..130 in), row k / 2 (y 10, 30, ... 110 in).
proc lane {k} {
    set x0 [expr {($k % 2) ? 86.0 : 14.0}]
    set y [expr {10.0 + 20.0 * ($k / 2)}]
    return [list $x0 [expr {$x0 + 44.0}] $y]
}

set testbed [open scaling-testbed.yaml w]
puts $testbed "arena: {width_in: 144, height_in: 120}
scale: {sim_m_per_arena_in: 8.0, origin_sim_m: \[0, 0\]}
cycle_ms: 50
default_speed_mm_s: 200
pose_source: $pose_source
cameras:"
set centres {{27 36} {72 36} {117 36} {27 84} {72 84} {117 84}}
for {set c 0} {$c < 6} {incr c} {
    lassign [lindex $centres $c] cx cy
    puts $testbed "  - {id: cam$c, source: virtual, size: \[640, 480\], center_in: \[$cx, $cy\], yaw_deg: 90}"
}
puts $testbed "robots:"
for {set k 0} {$k < $n} {incr k} {
    lassign [lane $k] x0 x1 y
    puts $testbed "  - {id: r$k, tag: \"builtin:$k\", tag_in: 8, link: virtual, protocol: sci, start: \[$x0, $y, 0\]}"
}
puts $testbed "seed: 1"
close $testbed

set ns [new Simulator]
set tracefd [open trace.tr w]
$ns trace-all $tracefd
set topo [new Topography]
$topo load_flatgrid 1152 960
create-god $n
$ns node-config -adhocRouting DSDV -llType LL -macType Mac/802_11 -ifqType Queue/DropTail/PriQueue -ifqLen 50 \
    -antType Antenna/OmniAntenna -propType Propagation/TwoRayGround -phyType Phy/WirelessPhy \
    -channel [new Channel/WirelessChannel] -topoInstance $topo -agentTrace OFF -routerTrace OFF -macTrace OFF \
    -movementTrace OFF
mint-testbed scaling-testbed.yaml
for {set k 0} {$k < $n} {incr k} {
    set node_($k) [$ns node]
    $node_($k) random-motion 0
    $node_($k) mint-attach r$k
    set end_($k) 1
}

# On each arrival the robot turns back to the other end of its lane.
proc shuttle {k id result x y} {
    global node_ end_
    if {$result ne "arrived"} { puts "scaling: r$k move $id ended: $result" }
    lassign [lane $k] x0 x1 y
    set to [expr {$end_($k) ? $x1 : $x0}]
    set end_($k) [expr {!$end_($k)}]
    $node_($k) mint-move [expr {$to * 8.0}] [expr {$y * 8.0}]
}
for {set k 0} {$k < $n} {incr k} {
    $node_($k) mint-on-arrival "shuttle $k"
    $ns at 0.5 "shuttle $k 0 arrived 0 0"
}
proc finish {} {
    global ns tracefd
    $ns flush-trace
    close $tracefd
    exit 0
}
$ns at $stop finish
$ns run
