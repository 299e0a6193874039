# obstacle-detour.tcl — a move whose straight line runs through an obstacle.
#
# Node 0 rides r0 from the left of the box in the middle of the arena to the
# point straight across it on the right. The planner drives around the box
# (its corners inflated by the robot's radius and a margin); the outcome
# says how far the robot really travelled, and the script prints the
# detour's excess over the straight line.
#
#   ./mint run examples/obstacle-detour.tcl        -> out/obstacle-detour/
#
# What it must show: the move "arrived", the tracked path never overlaps the
# box, and the path is longer than the straight line by the detour (printed
# as "detour: ... in travelled, ... in straight, excess ... %").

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
create-god 1
$ns node-config -adhocRouting DSDV -llType LL -macType Mac/802_11 \
    -ifqType Queue/DropTail/PriQueue -ifqLen 50 -antType Antenna/OmniAntenna \
    -propType Propagation/TwoRayGround -phyType Phy/WirelessPhy \
    -channel [new Channel/WirelessChannel] -topoInstance $topo \
    -agentTrace ON -routerTrace OFF -macTrace OFF -movementTrace ON
set node_(0) [$ns node]
$node_(0) random-motion 0
$ns initial_node_pos $node_(0) 40

mint-testbed $testbed_file
$node_(0) mint-attach r0
# The box spans x 62..82 in, y 50..66 in; go from its left to its right at
# its middle height: (40, 58) in -> (104, 58) in.
set from {320.0 464.0}
set to   {832.0 464.0}
proc leg {id result x y} {
    global ns node_ to stage
    puts [format "%6.2f s  move %s: %s at (%.1f, %.1f) m" [$ns now] $id $result $x $y]
    if {$result ne "arrived"} { return }
    if {[incr stage] == 1} { $node_(0) mint-move {*}$to 60 }
}
set stage 0
$node_(0) mint-on-arrival leg
$ns at 0.5 "$node_(0) mint-move $from 60"

proc finish {} {
    global ns tracefd namfd
    # The detour: the second move's distance travelled against the straight
    # line from where the first one ended to its target (arena inches).
    set f [open [mint-output mint.jsonl]]
    while {[gets $f line] >= 0} {
        if {[string match {*"type":"outcome"*} $line] && [regexp {"id":(\d+)} $line -> id]} {
            regexp {"x_in":([-0-9.eE+]+)} $line -> end_x($id)
            regexp {"y_in":([-0-9.eE+]+)} $line -> end_y($id)
            regexp {"path_in":([0-9.eE+-]+)} $line -> path($id)
        }
        if {[string match {*"type":"request"*} $line] && [string match {*"id":2,*} $line]} {
            regexp {"target_in":\[([-0-9.eE+]+),([-0-9.eE+]+)\]} $line -> tx ty
        }
    }
    close $f
    if {[info exists path(2)]} {
        set straight [expr {hypot($tx - $end_x(1), $ty - $end_y(1))}]
        puts [format "detour: %.1f in travelled, %.1f in straight, excess %.1f %%" $path(2) $straight \
                  [expr {100.0 * ($path(2) - $straight) / $straight}]]
    }
    $ns flush-trace
    close $tracefd
    close $namfd
    exit 0
}
$ns at $val(stop) finish
$ns run
