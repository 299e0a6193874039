# shuttle.tcl — the browser view's test run: robot r0 (node 0) shuttles
# between two points, asking for its next move 0.5 s after each move ends,
# whatever the outcome (so moves keep coming while an operator stop
# latches); r1 (node 1) is parked; node 0 sends CBR to static node 2 through
# AODV. Ends at val(stop).
set val(stop) [expr {[info exists env(SHUTTLE_STOP_S)] ? $env(SHUTTLE_STOP_S) : 20.0}]
Phy/WirelessPhy set RXThresh_ 2.283e-11
Phy/WirelessPhy set CSThresh_ 1.0e-11

set ns [new Simulator]
set tracefd [open trace.tr w]
set namfd [open trace.nam w]
$ns trace-all $tracefd
$ns namtrace-all-wireless $namfd 1152 960
set topo [new Topography]
$topo load_flatgrid 1152 960
create-god 3
set chan [new Channel/WirelessChannel]
$ns node-config -adhocRouting AODV -llType LL -macType Mac/802_11 -ifqType Queue/DropTail/PriQueue -ifqLen 50 \
    -antType Antenna/OmniAntenna -propType Propagation/TwoRayGround -phyType Phy/WirelessPhy -channel $chan \
    -topoInstance $topo -agentTrace ON -routerTrace ON -macTrace OFF -movementTrace ON
for {set i 0} {$i < 3} {incr i} {
    set node_($i) [$ns node]
    $node_($i) random-motion 0
}
mint-testbed [file join [file dirname [info script]] ../../tests/tcl/testbed-test.yaml]
$node_(0) mint-attach r0
$node_(1) mint-attach r1
$node_(2) set X_ 576.0
$node_(2) set Y_ 464.0
$node_(2) set Z_ 0.0

set ends {{480 160} {160 160}}
set leg 0
proc next-leg {id result x y} {
    global ns node_ ends leg
    puts [format "%7.3f  move %s: %s at (%.1f, %.1f) m" [$ns now] $id $result $x $y]
    lassign [lindex $ends [expr {$leg % 2}]] tx ty
    incr leg
    $ns at [expr {[$ns now] + 0.5}] "$node_(0) mint-move $tx $ty 60"
}
$node_(0) mint-on-arrival next-leg
$ns at 0.5 "next-leg 0 start 0 0"

set udp [new Agent/UDP]
set sink [new Agent/Null]
$ns attach-agent $node_(0) $udp
$ns attach-agent $node_(2) $sink
$ns connect $udp $sink
set cbr [new Application/Traffic/CBR]
$cbr set packetSize_ 512
$cbr set interval_ 0.25
$cbr attach-agent $udp
$ns at 1.0 "$cbr start"
for {set i 0} {$i < 3} {incr i} { $ns initial_node_pos $node_($i) 40 }
proc finish {} {
    global ns tracefd namfd
    $ns flush-trace
    close $tracefd
    close $namfd
    exit 0
}
$ns at $val(stop) "finish"
$ns run
