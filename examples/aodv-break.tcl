# aodv-break.tcl — a two-hop AODV flow whose relay drives out of range and
# back.
#
# Nodes 0 and 2 are ordinary static ns nodes 400 m apart, out of each
# other's 250 m radio range (ns-2's default two-ray ground threshold); node
# 1 rides robot r0, parked halfway between them, and relays a CBR flow from
# node 0 to node 2. At 20 s the robot drives 380 m away (out of range of
# both), at 40 s it drives back. The radio model sees the robot where the
# testbed tracked it, so the route breaks when the tracked position really
# leaves range and heals after it really re-enters.
#
#   ./mint run examples/aodv-break.tcl        -> out/aodv-break/
#
# What it must show (and prints): the break in the trace (AODV drops the
# flow's packets) within a fraction of a second of the tracked position
# leaving range — AODV learns of it from 802.11's link-layer feedback on the
# first packet sent after the link is gone: one CBR interval (0.1 s) plus
# the MAC's retries; and the first packet delivered again within AODV's
# route-request back-off of the re-entry — after RREQ_RETRIES network-wide
# requests go unanswered the source waits MAX_RREQ_TIMEOUT (10 s in ns-2.35's
# aodv.h) before asking again, so healing takes up to 10 s plus a request's
# round trip.

set val(x) 1152
set val(y) 960
set val(stop) 70.0
set val(range) 250.0          ;# m, ns-2's default RXThresh_ for two-ray ground
set val(interval) 0.1         ;# s between CBR packets
set testbed_file [expr {$argc > 0 ? [lindex $argv 0] : "testbed-four.yaml"}]

set ns [new Simulator]
if {[mint-testbed-needs-real-time $testbed_file]} { $ns use-scheduler RealTime }
set tracefd [open trace.tr w]
set namfd   [open trace.nam w]
$ns trace-all $tracefd
$ns namtrace-all-wireless $namfd $val(x) $val(y)
set topo [new Topography]
$topo load_flatgrid $val(x) $val(y)
create-god 3
$ns node-config -adhocRouting AODV -llType LL -macType Mac/802_11 \
    -ifqType Queue/DropTail/PriQueue -ifqLen 50 -antType Antenna/OmniAntenna \
    -propType Propagation/TwoRayGround -phyType Phy/WirelessPhy \
    -channel [new Channel/WirelessChannel] -topoInstance $topo \
    -agentTrace ON -routerTrace ON -macTrace OFF -movementTrace ON
for {set i 0} {$i < 3} {incr i} {
    set node_($i) [$ns node]
    $node_($i) random-motion 0
    $ns initial_node_pos $node_($i) 30
}
$node_(0) set X_ 200.0; $node_(0) set Y_ 480.0; $node_(0) set Z_ 0.0
$node_(2) set X_ 600.0; $node_(2) set Y_ 480.0; $node_(2) set Z_ 0.0

mint-testbed $testbed_file
$node_(1) mint-attach r0
proc report {id result x y} {
    global ns
    puts [format "%6.2f s  relay move %s: %s at (%.1f, %.1f) m" [$ns now] $id $result $x $y]
}
$node_(1) mint-on-arrival report
$ns at 0.5  "$node_(1) mint-move 400 480 60"   ;# park halfway
$ns at 20.0 "$node_(1) mint-move 400 860 60"   ;# out of range of both
$ns at 40.0 "$node_(1) mint-move 400 480 60"   ;# back

set udp [new Agent/UDP]
set sink [new Agent/Null]
$ns attach-agent $node_(0) $udp
$ns attach-agent $node_(2) $sink
$ns connect $udp $sink
set cbr [new Application/Traffic/CBR]
$cbr set packetSize_ 256
$cbr set interval_ $val(interval)
$cbr attach-agent $udp
$ns at 10.0 "$cbr start"
$ns at [expr {$val(stop) - 1}] "$cbr stop"

# When the relay's tracked position left and re-entered the range of both
# ends (from mint.jsonl), and when the trace shows the route break (the
# flow's first drop after leaving) and heal (its first delivery after
# re-entry).
proc analyse {} {
    global val
    set out_since ""; set left ""; set entered ""
    set f [open [mint-output mint.jsonl]]
    while {[gets $f line] >= 0} {
        # (mint.jsonl's keys come in alphabetical order)
        if {![string match {*"type":"pose"*} $line] || ![string match {*"node":1,*} $line]} continue
        regexp {"t":([0-9.eE+-]+)} $line -> t
        regexp {"x_m":([-0-9.eE+]+)} $line -> x
        regexp {"y_m":([-0-9.eE+]+)} $line -> y
        set reach [expr {max(hypot($x - 200, $y - 480), hypot($x - 600, $y - 480)) <= $val(range)}]
        if {!$reach && $left eq "" && $t > 15} { set left $t }
        if {$reach && $left ne "" && $entered eq ""} { set entered $t }
    }
    close $f
    set broke ""; set healed ""
    set f [open trace.tr]
    while {[gets $f line] >= 0} {
        if {![regexp {^([srDf]) ([0-9.]+) _(\d+)_ (\S+) .* cbr } $line -> ev t node layer]} continue
        if {$ev eq "D" && $left ne "" && $broke eq "" && $t >= $left - 0.05} { set broke $t }
        if {$ev eq "r" && $node == 2 && $layer eq "AGT" && $entered ne "" && $healed eq "" && $t >= $entered} { set healed $t }
    }
    close $f
    return [list $left $broke $entered $healed]
}

proc finish {} {
    global ns tracefd namfd
    $ns flush-trace
    close $tracefd
    close $namfd
    lassign [analyse] left broke entered healed
    puts [format "tracked position left range at %s s; route broke (first drop) at %s s" $left $broke]
    puts [format "tracked position re-entered range at %s s; route healed (first delivery) at %s s" $entered $healed]
    if {$left ne "" && $broke ne "" && $entered ne "" && $healed ne ""} {
        puts [format "aodv-break: break %.3f s after leaving, heal %.3f s after re-entering" \
                  [expr {$broke - $left}] [expr {$healed - $entered}]]
    }
    exit 0
}
$ns at $val(stop) finish
$ns run
