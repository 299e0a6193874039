# lanes.tcl ?POSE_SOURCE? ?ROBOTS? ?SECONDS? — the scaling run: ROBOTS robots
# (default 12) of testbed-lanes.yaml shuttle in their own lanes (no
# conflicts) between x = 16 and 128 in for SECONDS simulated seconds
# (default 60), with pose_source POSE_SOURCE (sift, model or ground-truth;
# default model). Measure it with
#   cd $(mktemp -d) && time MINT_OUT_DIR=. /path/to/build/bin/ns /path/to/tests/bench/lanes.tcl model 12 60
set pose_source [expr {$argc > 0 ? [lindex $argv 0] : "model"}]
set robots      [expr {$argc > 1 ? [lindex $argv 1] : 12}]
set seconds     [expr {$argc > 2 ? [lindex $argv 2] : 60.0}]
if {$robots < 1 || $robots > 12} { error "lanes.tcl: ROBOTS must be 1..12, not $robots" }

set here [file dirname [info script]]
# The lanes' testbed with the chosen pose source (written beside the outputs).
set in [open [file join $here testbed-lanes.yaml]]
set text [read $in]
close $in
set testbed_file [file normalize testbed-lanes-$pose_source.yaml]
set out [open $testbed_file w]
puts -nonewline $out "$text\npose_source: $pose_source\n"
close $out

set ns [new Simulator]
set tracefd [open trace.tr w]
$ns trace-all $tracefd
set topo [new Topography]
$topo load_flatgrid 1152 1728
create-god 12
set chan [new Channel/WirelessChannel]
$ns node-config -adhocRouting DumbAgent -llType LL -macType Mac/802_11 \
    -ifqType Queue/DropTail/PriQueue -ifqLen 50 -antType Antenna/OmniAntenna \
    -propType Propagation/TwoRayGround -phyType Phy/WirelessPhy -channel $chan \
    -topoInstance $topo -agentTrace OFF -routerTrace OFF -macTrace OFF -movementTrace ON
mint-testbed $testbed_file
for {set i 0} {$i < 12} {incr i} {
    set node_($i) [$ns node]
    $node_($i) random-motion 0
    $node_($i) mint-attach r$i
}
# Each moving robot turns back at either end: 112 in (896 m) at 60 m/s.
proc shuttle {i id result x y} {
    global node_ ns seconds
    if {[$ns now] >= $seconds - 1} return
    set to [expr {$x < 576 ? 1024.0 : 128.0}]
    $node_($i) mint-move $to [expr {$y}] 60.0
}
for {set i 0} {$i < $robots} {incr i} {
    $node_($i) mint-on-arrival [list shuttle $i]
    $ns at 0.5 "shuttle $i 0 arrived [lrange [$node_($i) mint-position] 0 1]"
}
proc finish {} {
    global ns tracefd
    $ns flush-trace
    close $tracefd
    exit 0
}
$ns at $seconds finish
$ns run
