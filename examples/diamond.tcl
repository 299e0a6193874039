# diamond.tcl — the thesis' diamond (chapter 7, Table 2) inside an ordinary
# ns-2 wireless experiment.
#
# Three 802.11 nodes run AODV; node 0 sends CBR/UDP to node 2. Node 0 rides
# robot r0, which drives a diamond of four 93.7 in edges (750 m in the
# simulation at 8 m per arena inch); node 1 rides robot r1, parked as a relay;
# node 2 is an ordinary static ns node. Each edge starts when the previous
# one has arrived (mint-on-arrival). The trace's M lines and node 0's
# positions are where the robot really was, report by report.
#
#   ./mint run examples/diamond.tcl        -> out/diamond/
#   ./mint run examples/diamond.tcl my-testbed.yaml
#       the same experiment on another testbed; one with real cameras (the
#       hardware: see examples/testbed-hardware.yaml) runs in real time.
#
# What it must show: all four edges "arrived", node 0 back at its start
# within the tracker's tolerance, AODV routing through node 1 at the far
# corner, and trajectories.png with the planned and tracked diamond.

set val(chan)   Channel/WirelessChannel
set val(prop)   Propagation/TwoRayGround
set val(netif)  Phy/WirelessPhy
set val(mac)    Mac/802_11
set val(ifq)    Queue/DropTail/PriQueue
set val(ll)     LL
set val(ant)    Antenna/OmniAntenna
set val(ifqlen) 50
set val(nn)     3
set val(rp)     AODV
set val(x)      1152   ;# 144 in x 8 m
set val(y)      960    ;# 120 in x 8 m
set val(stop)   90.0
set val(speed)  60.0   ;# m/s in the simulation = 190 mm/s on the arena

# A 500 m radio range (two-ray ground, 1.5 m antennas) on the 1152 m x 960 m field.
Phy/WirelessPhy set RXThresh_ 2.283e-11
Phy/WirelessPhy set CSThresh_ 1.0e-11

# The testbed file: the virtual one beside this script unless named.
set testbed_file [expr {$argc > 0 ? [lindex $argv 0] : "testbed-virtual.yaml"}]

set ns [new Simulator]
# Real cameras see only the present: the experiment then runs on the wall clock.
# (examples/realtime.tcl sets mint_real_time to run it so on the virtual testbed.)
if {[info exists mint_real_time] || [mint-testbed-needs-real-time $testbed_file]} { $ns use-scheduler RealTime }
set tracefd [open trace.tr w]
set namfd   [open trace.nam w]
$ns trace-all $tracefd
$ns namtrace-all-wireless $namfd $val(x) $val(y)

set topo [new Topography]
$topo load_flatgrid $val(x) $val(y)
create-god $val(nn)
set chan [new $val(chan)]
$ns node-config -adhocRouting $val(rp) -llType $val(ll) -macType $val(mac) \
    -ifqType $val(ifq) -ifqLen $val(ifqlen) -antType $val(ant) \
    -propType $val(prop) -phyType $val(netif) -channel $chan \
    -topoInstance $topo -agentTrace ON -routerTrace ON -macTrace OFF -movementTrace ON

for {set i 0} {$i < $val(nn)} {incr i} {
    set node_($i) [$ns node]
    $node_($i) random-motion 0
}

# The testbed: robots, cameras, arena and scale (relative to this script).
mint-testbed $testbed_file
$node_(0) mint-attach r0
$node_(1) mint-attach r1
$node_(2) set X_ 576.0
$node_(2) set Y_ 464.0
$node_(2) set Z_ 0.0

# The diamond, in simulation metres; r0 starts at its first corner.
set corners {{837.6 112.0} {1077.6 822.4} {328.0 822.4} {88.0 112.0}}
set leg 0
proc next-leg {id result x y} {
    global ns node_ corners leg val
    puts [format "%7.3f  move %s: %s at (%.1f, %.1f) m" [$ns now] $id $result $x $y]
    if {$result ne "arrived" || $leg >= [llength $corners]} { return }
    lassign [lindex $corners $leg] cx cy
    incr leg
    $node_(0) mint-move $cx $cy $val(speed)
}
$node_(0) mint-on-arrival next-leg
$ns at 1.0 "next-leg 0 arrived [lrange [$node_(0) mint-position] 0 1]"

# Traffic: CBR over UDP from node 0 to node 2.
set udp [new Agent/UDP]
set sink [new Agent/Null]
$ns attach-agent $node_(0) $udp
$ns attach-agent $node_(2) $sink
$ns connect $udp $sink
set cbr [new Application/Traffic/CBR]
$cbr set packetSize_ 512
$cbr set interval_ 0.25
$cbr attach-agent $udp
$ns at 2.0 "$cbr start"
$ns at [expr {$val(stop) - 1}] "$cbr stop"

for {set i 0} {$i < $val(nn)} {incr i} {
    $ns initial_node_pos $node_($i) 40
}

proc finish {} {
    global ns tracefd namfd node_
    puts "node 0 ends at [$node_(0) mint-position] (x y heading)"
    $ns flush-trace
    close $tracefd
    close $namfd
    exit 0
}
$ns at $val(stop) "finish"
$ns run
