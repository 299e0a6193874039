# crossing.tcl — two robots whose straight paths cross.
#
# Node 0 rides r0 from the lower-left corner to the upper right; node 1
# rides r1 from the upper right to the lower left, both asked at the same
# instant: their straight lines cross in the middle of the arena (beside
# the box). The planner gives one of them a pause at a precomputed point
# (a "pause" event in mint.jsonl) and the other passes; both arrive. Node 0
# pings node 1 over DSDV throughout.
#
#   ./mint run examples/crossing.tcl        -> out/crossing/
#
# What it must show: both moves "arrived", one robot paused for the other,
# and the robots' centres never closer than a Roomba's diameter (13.4 in,
# 107.2 m in the simulation), in the trace and in mint.jsonl.

set val(x) 1152
set val(y) 960
set val(stop) 60.0
set testbed_file [expr {$argc > 0 ? [lindex $argv 0] : "testbed-four.yaml"}]

set ns [new Simulator]
if {[mint-testbed-needs-real-time $testbed_file]} { $ns use-scheduler RealTime }
set tracefd [open trace.tr w]
set namfd   [open trace.nam w]
$ns trace-all $tracefd
$ns namtrace-all-wireless $namfd $val(x) $val(y)
set topo [new Topography]
$topo load_flatgrid $val(x) $val(y)
create-god 2
$ns node-config -adhocRouting DSDV -llType LL -macType Mac/802_11 \
    -ifqType Queue/DropTail/PriQueue -ifqLen 50 -antType Antenna/OmniAntenna \
    -propType Propagation/TwoRayGround -phyType Phy/WirelessPhy \
    -channel [new Channel/WirelessChannel] -topoInstance $topo \
    -agentTrace ON -routerTrace OFF -macTrace OFF -movementTrace ON
for {set i 0} {$i < 2} {incr i} {
    set node_($i) [$ns node]
    $node_($i) random-motion 0
    $ns initial_node_pos $node_($i) 40
}

mint-testbed $testbed_file
$node_(0) mint-attach r0   ;# starts at (20, 20) in = (160, 160) m
$node_(1) mint-attach r1   ;# starts at (124, 100) in = (992, 800) m
proc report {node id result x y} {
    global ns
    puts [format "%6.2f s  node %d move %s: %s at (%.1f, %.1f) m" [$ns now] $node $id $result $x $y]
}
$node_(0) mint-on-arrival "report 0"
$node_(1) mint-on-arrival "report 1"
# The two diagonals of the same box, at the same instant.
$ns at 1.0 "$node_(0) mint-move 992 800 60; $node_(1) mint-move 160 160 60"

set udp [new Agent/UDP]
set sink [new Agent/Null]
$ns attach-agent $node_(0) $udp
$ns attach-agent $node_(1) $sink
$ns connect $udp $sink
set cbr [new Application/Traffic/CBR]
$cbr set packetSize_ 64
$cbr set interval_ 0.5
$cbr attach-agent $udp
$ns at 2.0 "$cbr start"

proc finish {} {
    global ns tracefd namfd
    $ns flush-trace
    close $tracefd
    close $namfd
    exit 0
}
$ns at $val(stop) finish
$ns run
