# replay-setdest.tcl — an ordinary ns-2 mobility scenario, written by ns-2's
# own setdest, replayed on twelve robots.
#
# scen-12-1150x950.setdest is setdest's output for 12 nodes on its usual
# 1150 m x 950 m field (setdest -v 1 -n 12 -p 2 -M 20 -t 120 -x 1150 -y 950):
# nodes use the field to its edges and start a few metres apart. Each node
# rides a robot; "mint-replay FILE -fit" maps the field onto the part of the
# arena a robot's centre reaches (one scale, centred), places the robots at
# the file's initial positions (kept a robot's width apart), and drives every
# leg at its time. Legs slower than a robot drives (setdest draws speeds
# from (0, 20] m/s; at the fitted scale 1 m/s is about 3 mm/s) are driven at
# the minimum speed and the robot waits. AODV carries a CBR flow from node 0
# to the last node over whatever the real positions allow. testbed-replay.yaml
# runs the real closed loop (drivers, virtual Roombas, controller, planner)
# with poses from the tracker's measured error model (pose_source: model);
# a move still under way when the experiment ends is ended by it.
#
#   ./mint run examples/replay-setdest.tcl        -> out/replay-setdest/
#   ./mint run examples/replay-setdest.tcl TESTBED.yaml YOUR.setdest
#       your own setdest file (its header gives the node count and field)
#
# What it must show: the replay runs to the end, staged, with every move
# arrived, blocked or superseded (none failed), and the fidelity summary
# (per node: mean and max distance from the intended trajectory in
# simulation metres, lateness per waypoint, share of time late or blocked)
# on the terminal and in mint.jsonl.

set testbed_file [expr {$argc > 0 ? [lindex $argv 0] : "testbed-replay.yaml"}]
set scenario     [expr {$argc > 1 ? [lindex $argv 1] : "scen-12-1150x950.setdest"}]
set val(robots)  12     ;# r0 .. r11 in the testbed file
set val(stop)    130.0
# The node count and field from setdest's header ("# nodes: 12, ... max x:
# 1150.00, max y: 950.00").
set f [open [mint-resolve-path $scenario]]
set header [read $f 400]
close $f
if {![regexp {nodes: (\d+),.*max x: ([0-9.]+), max y: ([0-9.]+)} $header -> val(nn) val(x) val(y)]} {
    error "$scenario has no setdest header (# nodes: N, ..., max x: X, max y: Y)"
}

# A 250 m radio range, ns-2's default two-ray ground figures.
set ns [new Simulator]
if {[mint-testbed-needs-real-time $testbed_file]} { $ns use-scheduler RealTime }
set tracefd [open trace.tr w]
set namfd   [open trace.nam w]
$ns trace-all $tracefd
$ns namtrace-all-wireless $namfd $val(x) $val(y)
set topo [new Topography]
$topo load_flatgrid $val(x) $val(y)
create-god $val(nn)
$ns node-config -adhocRouting AODV -llType LL -macType Mac/802_11 \
    -ifqType Queue/DropTail/PriQueue -ifqLen 50 -antType Antenna/OmniAntenna \
    -propType Propagation/TwoRayGround -phyType Phy/WirelessPhy \
    -channel [new Channel/WirelessChannel] -topoInstance $topo \
    -agentTrace ON -routerTrace ON -macTrace OFF -movementTrace ON
for {set i 0} {$i < $val(nn)} {incr i} {
    set node_($i) [$ns node]
    $node_($i) random-motion 0
}

mint-testbed $testbed_file
# Each node rides a robot while there are robots; the rest stay on ns-2's setdest.
for {set i 0} {$i < min($val(nn), $val(robots))} {incr i} { $node_($i) mint-attach r$i }
# The scenario, fitted and staged; it says the mapping and which nodes ride robots.
mint-replay $scenario -fit
for {set i 0} {$i < $val(nn)} {incr i} { $ns initial_node_pos $node_($i) 30 }

set udp [new Agent/UDP]
set sink [new Agent/Null]
$ns attach-agent $node_(0) $udp
$ns attach-agent $node_([expr {$val(nn) - 1}]) $sink
$ns connect $udp $sink
set cbr [new Application/Traffic/CBR]
$cbr set packetSize_ 512
$cbr set interval_ 0.5
$cbr attach-agent $udp
$ns at 1.0 "$cbr start"
$ns at [expr {$val(stop) - 1}] "$cbr stop"

proc finish {} {
    global ns tracefd namfd
    $ns flush-trace
    close $tracefd
    close $namfd
    puts [mint-fidelity]
    exit 0
}
$ns at $val(stop) finish
$ns run
