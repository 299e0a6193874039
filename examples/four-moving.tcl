# four-moving.tcl — four robots moving at once, across the camera seams.
#
# Four nodes ride the four robots of the virtual testbed, tracked by SIFT on
# the six virtual cameras' frames (each sees 54 x 72 in; neighbours overlap
# by 9 in in x and 24 in in y). All four moves start at the same instant and
# each one's path crosses at least one seam, where a robot is seen by two
# cameras and their features are pooled. DSDV runs between the four nodes.
#
#   ./mint run examples/four-moving.tcl        -> out/four-moving/
#
# What it must show: all four moves "arrived" within the tracker's
# tolerance, every robot tracked while two cameras saw it (pose records
# with "cameras": 2 or more), and no two robots closer than a diameter.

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
create-god 4
$ns node-config -adhocRouting DSDV -llType LL -macType Mac/802_11 \
    -ifqType Queue/DropTail/PriQueue -ifqLen 50 -antType Antenna/OmniAntenna \
    -propType Propagation/TwoRayGround -phyType Phy/WirelessPhy \
    -channel [new Channel/WirelessChannel] -topoInstance $topo \
    -agentTrace ON -routerTrace OFF -macTrace OFF -movementTrace ON
for {set i 0} {$i < 4} {incr i} {
    set node_($i) [$ns node]
    $node_($i) random-motion 0
    $ns initial_node_pos $node_($i) 40
}

mint-testbed $testbed_file
proc report {node id result x y} {
    global ns
    puts [format "%6.2f s  node %d move %s: %s at (%.1f, %.1f) m" [$ns now] $node $id $result $x $y]
}
# Robot starts (in): r0 (20, 20), r1 (124, 100), r2 (20, 100), r3 (124, 20).
# Targets (m, 8 m per in): r0 along the bottom across both x seams, r1
# along the top, r2 and r3 up and down across the y seam.
set targets {{800 280} {320 760} {240 320} {880 680}}
for {set i 0} {$i < 4} {incr i} {
    $node_($i) mint-attach r$i
    $node_($i) mint-on-arrival "report $i"
    $ns at 1.0 "$node_($i) mint-move [lindex $targets $i] 60"
}

proc finish {} {
    global ns tracefd namfd
    $ns flush-trace
    close $tracefd
    close $namfd
    exit 0
}
$ns at $val(stop) finish
$ns run
