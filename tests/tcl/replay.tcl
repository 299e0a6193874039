# mint-replay: a setdest file and a BonnMotion file drive two robots with
# setdest's semantics; a bad file is rejected before the run with its line.
source [file join [file dirname [info script]] testlib.tcl]
set here [file dirname [info script]]
wireless-scenario 3
mint-testbed [file join $here testbed-test.yaml]
$node_(0) mint-attach r0
$node_(1) mint-attach r1

proc bad-file {name text} {
    set f [open $name w]
    puts -nonewline $f $text
    close $f
    return $name
}
# Movement that cannot be parsed, impossible numbers, nodes that do not exist.
check-error {mint-replay [bad-file bad.movements "0.0 900.0 800.0 5.0 1e6 800.0\n"] -format bonnmotion} \
    {mint-replay: bad.movements:1: mint-move: x 1e6 is outside the arena*}
check-error {mint-replay nothing-here.txt} {mint-replay: cannot read movement file "nothing-here.txt"}
check-error {mint-replay [bad-file a.setdest "# x\n\$node_(0) set X_ 200\n\$node_(0) set Y_ 160\n\$ns_ at 2.0 \"\$node_(0) setdest 300 160\"\n"]} \
    {mint-replay: a.setdest:4: cannot parse this movement line*}
check-error {mint-replay [bad-file b.setdest "\$ns_ at -1.0 \"\$node_(0) setdest 300 160 5\"\n"]} \
    {mint-replay: b.setdest:1: time -1.0 is negative}
check-error {mint-replay [bad-file c.setdest "\$ns_ at Inf \"\$node_(0) setdest 300 160 5\"\n"]} \
    {mint-replay: c.setdest:1: time "Inf" is not a finite number}
check-error {mint-replay [bad-file d.setdest "\$node_(0) set X_ nan\n"]} {mint-replay: d.setdest:1: X_ "nan" is not a finite number}
check-error {mint-replay [bad-file e.setdest "\$ns_ at 1.0 \"\$node_(0) setdest 300 160 -5\"\n"]} \
    {mint-replay: e.setdest:1: speed -5 is negative}
check-error {mint-replay [bad-file f.setdest "\$ns_ at 1.0 \"\$node_(7) setdest 300 160 5\"\n"]} \
    {mint-replay: f.setdest:1: there is no node node_(7)}
check-error {mint-replay [bad-file g.movements "0 100 100 1 200\n"] -format bonnmotion} \
    {mint-replay: g.movements:1: expected triples "t x y", got 5 numbers}
check-error {mint-replay [bad-file h.movements "5 100 100 1 200 200\n"] -format bonnmotion} \
    {mint-replay: h.movements:1: time 1 goes back (after 5)}
check-error {mint-replay [bad-file i.setdest "\$ns_ at 1.0 \"\$node_(0) setdest 300 160 900\"\n"]} \
    {mint-replay: i.setdest:1: mint-move: speed 900 m/s exceeds robot r0's limit*}
check-error {mint-replay replay.setdest -stage fly} {mint-replay: unknown staging "fly": use place, drive or none}
check-error {mint-replay [bad-file j.movements "0 1 1\n"] -format bonnmotion -params [bad-file j.params "x=5\ndim=4\n"]} \
    {mint-replay: j.params:2: dim 4 is not 2 or 3}
# The parser behind mint-replay: the scenario dict it runs (a leg from the
# previous waypoint's time at the speed that reaches the next one).
set parsed [mint-replay-parse bonnmotion w.movements "0 1 1 2 4 5\n" 2]
check {$parsed eq {field {} nodes {0 {initial {X 1 Y 1 where w.movements:1} legs {{0 4 5 2.5 w.movements:1}}}}}} \
    "mint-replay-parse returns the scenario: $parsed"
check-error {mint-replay-parse setdest a.setdest} {mint-replay-parse: wrong # args*}

# The setdest file (GOD lines and comments among its lines): node 0 starts
# at its initial position, two legs and a rest.
check {[mint-replay [file join $here replay.setdest]] == 3} "three legs from the setdest file"
lassign [$node_(0) mint-position] x y
check {hypot($x - 200, $y - 160) < 2} "staged: node 0 starts at the file's initial position (tracked within 0.25 in): $x $y"
# BonnMotion for node 1 (array index 0 of a one-node array); a leg at 0.5
# m/s is slower than the robot drives (20 mm/s = 6.3 m/s here).
set bm(0) $node_(1)
check {[mint-replay [file join $here replay.movements] -format bonnmotion -nodes bm -stage none] == 2} "two legs from the BonnMotion file"

set results {}
proc done {node args} { global results ns; lappend results [list [$ns now] $node {*}$args] }
$node_(0) mint-on-arrival "done 0"
$node_(1) mint-on-arrival "done 1"
$ns at 60 {
    set n0 [lsearch -all -inline -index 1 $results 0]
    set n1 [lsearch -all -inline -index 1 $results 1]
    check {[llength $n0] == 2} "node 0 completed its two moves: $n0"
    lassign [lindex $n0 0] t node id result x y
    check {$result eq "arrived" && hypot($x - 400, $y - 160) < 8} "node 0 reaches the first waypoint: $x $y"
    check {$t > 1.0} "the first leg started at its time, 1 s: arrived at $t"
    lassign [lindex $n0 end] t node id result x y
    check {$result eq "arrived" && hypot($x - 400, $y - 300) < 8} "node 0 ends at the last setdest waypoint: $x $y"
    check {$t > 8.0} "the second leg started at its time, 8 s: arrived at $t"
    lassign [lindex $n1 end] t node id result x y
    check {$result eq "arrived" && hypot($x - 700, $y - 750) < 8} "node 1 ends at the last BonnMotion waypoint: $x $y"
    # The slow leg: driven at the minimum speed, the robot then waits; the
    # fidelity record counts it, the outcome says when it was due.
    set slow [lsearch -all -inline -index 1 [lmap r [jsonl-records fidelity] {list [dict get $r node] [dict get $r slow_legs]}] 1]
    set requests [lmap r [jsonl-records request] { expr {[dict get $r node] == 1 ? [dict get $r speed_mm_s] : [continue]} }]
    check {abs([lindex $requests end] - 20) < 1e-3} "the slow leg is driven at the minimum 20 mm/s: $requests"
    puts [mint-fidelity]
    set fid [jsonl-records fidelity]
    check {[llength $fid] == 2} "fidelity for both replayed nodes: $fid"
    foreach r $fid {
        if {[dict get $r node] == 1} { check {[dict get $r slow_legs] == 1} "node 1's slow leg counted: $r" }
        check {[dict get $r max_m] < 400} "tracked near the intended trajectory: $r"
    }
    set late [lmap o [jsonl-records outcome] { expr {[dict exists $o late_s] ? [dict get $o late_s] : [continue]} }]
    check {[llength $late] == 4} "lateness of every replayed waypoint: $late"
    puts "replay: ok"
    exit 0
}
$ns run
