# An AODV relay experiment for the hybrid rig: node 0 sends CBR to node 2
# through node 1. Nodes 0 and 2 stand 90 in apart (out of each other's
# range); in mode "relay" node 1's robot drives away until it reaches
# neither, then comes back; in mode "static" the three stand close together
# and nobody moves. An ordinary ns-2 script: whether the nodes' MAC and PHY
# are ns-2's or the robots' real radios is the testbed file's business.
#
#   ns relay.tcl TESTBED MODE
set testbed_file [lindex $argv 0]
set mode [lindex $argv 1]

set ns [new Simulator]
if {[mint-testbed-needs-real-time $testbed_file]} { $ns use-scheduler RealTime }
set tracefd [open trace.tr w]
$ns trace-all $tracefd
set topo [new Topography]
$topo load_flatgrid 1152 960
create-god 3
$ns node-config -adhocRouting AODV -llType LL -macType Mac/802_11 \
    -ifqType Queue/DropTail/PriQueue -ifqLen 50 -antType Antenna/OmniAntenna \
    -propType Propagation/TwoRayGround -phyType Phy/WirelessPhy \
    -channel [new Channel/WirelessChannel] -topoInstance $topo \
    -agentTrace ON -routerTrace ON -macTrace OFF -movementTrace OFF
for {set i 0} {$i < 3} {incr i} {
    set node_($i) [$ns node]
    $node_($i) random-motion 0
}
mint-testbed $testbed_file
for {set i 0} {$i < 3} {incr i} { $node_($i) mint-attach r$i }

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
if {$mode eq "relay"} {
    # Arena (65, 60) in -> (65, 108) in and back: at 8 m per inch.
    $ns at 4.0 "$node_(1) mint-move 520 864"
    $ns at 15.0 "$node_(1) mint-move 520 480"
    set stop 27.0
} else {
    set stop 12.0
}
$ns at $stop "$cbr stop"
proc finish {} {
    global ns tracefd
    $ns flush-trace
    close $tracefd
    exit 0
}
$ns at [expr {$stop + 1.0}] "finish"
$ns run
